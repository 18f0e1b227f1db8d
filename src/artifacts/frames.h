#pragma once
/// The frame-set artifact: the frames of a relighting, one image per env-map rotation, written
/// by `relight`, `background` and `frames`, read by `background`, `evaluate`, `frames`, the
/// report and the benches.
///
/// On disk: a folder holding NNNN.exr per frame (frame_file_name: the frame index, 4 digits,
/// from 0; linear RGB radiance, top row first) and frames.json
///   {"angles_deg": [K numbers], "scale": [K numbers] (optional)}
/// with frame k's env-map rotation about +y in degrees (DESIGN "Conventions") and, from
/// `relight`, the factor its weights were multiplied by (2^exposure_stops / alpha_k: finite,
/// > 0, unitless) so anything composited beside the object can be scaled the same way.
#include <filesystem>
#include <string>
#include <vector>

namespace relight::artifacts {

/// The index file of a frame set (angles and scales, above), inside its folder.
inline constexpr const char* kFrameIndexFile = "frames.json";
/// The contact sheet the `frames` stage writes beside the frames (8-bit sRGB PNG).
inline constexpr const char* kContactSheetFile = "contact_sheet.png";

/// A frame set as found on disk: one EXR per frame, in frame order.
struct FrameSet {
  std::vector<std::filesystem::path> files;
  std::vector<double> angles_deg;
};

/// The file name of frame k: "0007.exr" (the extension is given).
std::string frame_file_name(int k, const std::string& extension);

/// Reads dir/frames.json and checks that dir holds frame_file_name(k, ".exr") for each angle.
/// Throws UserError naming the folder or file that is missing or malformed.
FrameSet read_frame_set(const std::filesystem::path& dir);

/// Writes dir/frames.json for `angles_deg` (atomic, indent 1), with "scale" when `scale` is not
/// empty (one entry per angle, asserted). Throws UserError naming the file on an I/O failure.
void write_frame_set_index(const std::filesystem::path& dir, const std::vector<double>& angles_deg,
                           const std::vector<double>& scale = {});

/// The per-frame scale of a frame set's frames.json ("scale": one positive number per frame,
/// what relight multiplied its weights by: 2^exposure_stops / alpha_k), or all 1 when the
/// set has none (frames not made by relight). Throws UserError naming the file when "scale"
/// is not `count` finite positive numbers.
std::vector<double> read_frame_scales(const std::filesystem::path& dir, std::size_t count);

}  // namespace relight::artifacts
