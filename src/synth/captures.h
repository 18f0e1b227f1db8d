#pragma once
/// Writers of complete synthetic captures: a folder with capture.yaml (valid under
/// schemas/capture.schema.json), its images, and truth/ (the effective scene file named by the
/// manifest's ground_truth section, plus what was hidden from the pipeline: true probes, light
/// directions, noise-free radiance). Deterministic: the same scene, options and seed give
/// byte-identical files.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "synth/envmaps.h"
#include "synth/scene.h"

namespace relight::synth {

/// The capture kinds of `relight-pipeline synth --kind`.
enum class CaptureKind { light_stage, office_room, free_form };

/// CaptureKind from its name. Throws UserError "synth --kind: expected one of light_stage,
/// office_room, free_form, found 'x'" with a did-you-mean hint.
CaptureKind parse_capture_kind(std::string_view name);

/// Parameters of the capture writers (the scene gives the image size and objects).
struct CaptureOptions {
  int lights = 253;       ///< light_stage: number of directional lights (>= 1)
  int conditions = 142;   ///< free_form: number of hand-held light positions (>= 1)
  int probe_width = 256;  ///< office_room: width of the lat-long probes (even, >= 8)
  int ball_size = 256;    ///< office_room: mirror-ball image size in pixels (>= 8)
  bool noise = true;      ///< shot and read noise in LDR pictures
  /// office_room: brackets as camera RAW files (12-bit Bayer DNGs, io/dng.h) instead of sRGB
  /// PNGs, their exposure in the DNG's metadata only (the manifest gives no shutter).
  bool raw = false;
  /// light_stage, free_form: 0 for directional lights (free_form: a small disc); else near
  /// lights, point lights at this distance (world units) from the origin in the directions of
  /// the directional set, written as `positions` with a `geometry` plane (light_stage) or as
  /// each condition's `lights: [{position}]` with the capture's `geometry` (free_form;
  /// math/near_light.h).
  double light_distance = 0.0;
};

/// What a writer produced.
struct CaptureSummary {
  std::filesystem::path manifest;  ///< DIR/capture.yaml
  int images = 0;                  ///< number of image files written
  std::string description;         ///< one line for the CLI
};

/// Writes a capture of `kind` into `out` (created if missing; existing files are replaced).
/// The scene's seed drives every random choice. Throws UserError for impossible options
/// (naming the option) or when the frame has no room for the colour card or mirror ball.
CaptureSummary write_capture(CaptureKind kind, const Scene& scene, const CaptureOptions& options,
                             const std::filesystem::path& out);

/// One office-room lighting condition (thesis 5.3.1), as area lights on the sphere.
struct OfficeCondition {
  std::string id;
  std::string description;
  std::string role;        ///< "reference", "dark_room" or "normal"
  std::string overlap_of;  ///< for a full window: its half's id ("" otherwise)
  bool tinted = false;     ///< orange house lights
  std::vector<AreaLight> lights;
};

/// The nine conditions in the thesis's order: right window full/half, left window full/half,
/// dark room, front and back house lights (orange), torch left and right.
std::vector<OfficeCondition> office_conditions();

/// The dim, broad indirect (wall) light present in every office condition, radiance toward
/// direction d (unit): 0.4 (1 + 0.4 y + 0.3 x) times a warm white.
Rgb office_indirect_radiance(const math::Vec3& d);

/// The lat-long probe (width x width/2) of an office condition: its lights plus indirect.
Image office_probe(const OfficeCondition& condition, int width);

/// Light-stage directions (unit, from the object toward the light): round(2n/3) on a
/// Fibonacci spiral over the upper hemisphere, the rest over the lower one; the spiral's
/// starting angle is seeded.
std::vector<math::Vec3> light_stage_directions(int n, std::uint64_t seed);

/// Free-form hand-held light directions (unit, toward the light): a Fibonacci spiral with
/// seeded jitter, minus the directions an office blocks (below 10 deg under the horizon, a
/// cupboard at the back left, a desk at the right back). Exactly `count` directions.
std::vector<math::Vec3> free_form_directions(int count, std::uint64_t seed);

/// True when the free-form light cannot be at direction d (see free_form_directions).
bool free_form_blocked(const math::Vec3& d);

}  // namespace relight::synth
