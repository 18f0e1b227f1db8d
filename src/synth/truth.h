#pragma once
/// Ground truth for synthetic captures: the relit image of a scene's objects under any
/// lat-long env map and rotation, computed from the analytic scene (not from the captured
/// images), one rotation at a time: `relight-pipeline synth truth` writes it. For many
/// rotations of one map, synth/truth_rotations.h (the pipeline's truth stage) is far cheaper.
#include <filesystem>
#include <string>

#include "math/image.h"
#include "synth/raster.h"
#include "synth/scene.h"
#include "synth/shading.h"

namespace relight::synth {

/// Options of the truth renderer.
struct TruthOptions {
  /// Env maps wider than this are resampled (energy-preserving, math::resample_latlong) to
  /// this width before integration; 0 (the default) keeps the map's own full resolution.
  int max_env_width = 0;
  EnvMethod method = EnvMethod::grid;  ///< grid (fast) or exact (per-pixel integration)
  int grid_size = 128;                 ///< normal-grid size for EnvMethod::grid
};

/// Renders truth images of one scene under many env maps and rotations; the scene is
/// ray-cast once, at construction.
class TruthRenderer {
 public:
  /// Prepares `scene` (already checked by parse_scene/check_scene).
  explicit TruthRenderer(const Scene& scene, TruthOptions options = {});

  /// Linear RGB radiance of the objects lit by `envmap` (3-channel lat-long, DESIGN
  /// conventions) rotated about y by `rotation` radians (L_a(theta, phi) = L(theta, phi - a));
  /// 0 outside the object mask. The image has the scene's size and carries attributes naming
  /// the scene, rotation and method. Throws UserError starting with `env_name` for a map with
  /// negative or non-finite values or not 3 channels.
  Image render(const Image& envmap, double rotation, const std::string& env_name = "envmap") const;

  /// The object mask (1 inside, 0 outside), same size as render()'s images.
  Image mask() const { return object_mask(surface_); }
  /// The ray-cast surface.
  const SurfaceBuffer& surface() const { return surface_; }

 private:
  Scene scene_;
  TruthOptions options_;
  SurfaceBuffer surface_;
};

/// One-shot truth image (see TruthRenderer::render).
Image truth_image(const Scene& scene, const Image& envmap, double rotation,
                  const TruthOptions& options = {}, const std::string& env_name = "envmap");

}  // namespace relight::synth
