#pragma once
/// Helpers shared by the capture writers (internal to synth).
#include <filesystem>
#include <optional>
#include <string>

#include "math/image.h"
#include "synth/raster.h"
#include "synth/scene.h"

namespace relight::synth::detail {

/// The `# yaml-language-server: $schema=...` line for a manifest written into `out`: the path
/// of the source tree's schemas/capture.schema.json relative to `out` (absolute if none).
std::string schema_comment(const std::filesystem::path& out);

/// Writes 8-bit code values (k / 255) as an 8-bit PNG.
void write_png8(const std::filesystem::path& path, const Image& codes);

/// Writes a linear image as a float EXR.
void write_exr(const std::filesystem::path& path, const Image& linear);

/// Writes text atomically.
void write_text(const std::filesystem::path& path, const std::string& text);

/// Writes DIR/truth/scene.yaml (the effective scene) and returns its manifest-relative path.
std::string write_truth_scene(const Scene& scene, const std::filesystem::path& out);

/// A square of `side` pixels with no object pixel, `margin` pixels from two image edges, tried
/// in the order top-left, top-right, bottom-left, bottom-right; nullopt when none is free.
struct PixelRect {
  int x = 0, y = 0, w = 0, h = 0;
};
std::optional<PixelRect> free_corner(const SurfaceBuffer& surface, int side, int margin,
                                     bool bottom_right_first);

/// Near lights: the mean depth (world z) of the object's pixels, where synth puts the geometry
/// plane (0 when no pixel sees the object).
double mean_object_depth(const SurfaceBuffer& surface);

/// The manifest's near-light geometry block, flow style: {view_width, centre, plane: {point,
/// normal: [0, 0, 1]}} for the scene's camera and a plane at z = `plane_z`.
std::string near_plane_geometry_yaml(const Scene& scene, double plane_z);

/// `text` as a single-quoted YAML scalar ('' escapes a quote).
std::string yaml_quote(const std::string& text);

/// Round-trip text of a number ("0.1", "1e-05").
std::string num(double v);

}  // namespace relight::synth::detail

namespace relight::synth {
struct CaptureOptions;
struct CaptureSummary;
/// Writers of each kind (see write_capture in captures.h).
CaptureSummary write_light_stage(const Scene& scene, const CaptureOptions& options,
                                 const std::filesystem::path& out);
CaptureSummary write_office_room(const Scene& scene, const CaptureOptions& options,
                                 const std::filesystem::path& out);
CaptureSummary write_free_form(const Scene& scene, const CaptureOptions& options,
                               const std::filesystem::path& out);
}  // namespace relight::synth
