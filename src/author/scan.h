#pragma once
/// `relight-pipeline init`, step 1: what a folder of photographs holds. Every image file of the
/// folder (not its sub-folders) with its size and the exposure data of its EXIF block (or a
/// RAW file's metadata), in name order. Nothing is decoded beyond headers and metadata.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "io/exif.h"

namespace relight::author {

/// One picture of the folder.
struct Picture {
  std::filesystem::path path;  ///< as found (DIR/name)
  std::string name;            ///< file name
  int width = 0, height = 0, channels = 0;
  std::string format;          ///< io::format_name: "jpeg", "raw", "exr", ...
  bool hdr = false;            ///< float pixels (EXR, HDR, PFM): no exposure needed
  io::ExifExposure exif;       ///< empty when the file has no readable metadata
  /// Capture time (seconds): EXIF DateTimeOriginal, else the file's modification time.
  double time = 0;
  std::string time_source;     ///< "EXIF" or "file time"
  /// The exposure time a list file of the folder gives (see scan_folder), and its line.
  std::optional<double> listed_shutter;
  std::string listed_source;  ///< "shutter_times.txt line 3"
};

/// True when `name`'s extension is one init reads (JPEG, PNG, TIFF, EXR, HDR, PFM, TGA, RAW).
bool is_picture_name(const std::filesystem::path& name);

/// The pictures of `dir` in name order. A list file `shutter_times.txt` (or `exposures.txt`)
/// with one shutter time per line ("1/60", "2", as the manifest writes them) and as many lines
/// as the folder has pictures without an EXIF exposure time gives those pictures their times,
/// line i to the i-th in name order. Files that cannot be read as images are skipped with a
/// line in `warnings` naming them; exiv2's complaints become one warning line per file. Throws
/// UserError when `dir` is not a folder or holds no picture.
std::vector<Picture> scan_folder(const std::filesystem::path& dir,
                                 std::vector<std::string>& warnings);

}  // namespace relight::author
