#pragma once
/// One camera response from every bracket set of a capture (the object and probe brackets of
/// every condition): sample points chosen to cover the whole code range in every channel and
/// every exposure while avoiding edges and motion, then the solvers of math/response_solve.h
/// scored against each other on held-out points; the best-fitting one (or the named one) is
/// refitted on all points.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "math/image.h"
#include "math/response.h"

namespace relight::math {

/// The brackets of one scene (one condition's object or probe), all the same size.
struct BracketSet {
  std::vector<const Image*> images;  ///< stored values in [0, 1], 1-4 channels
  std::vector<double> exposures;     ///< relative exposure of each image, > 0
  const Image* valid_mask = nullptr; ///< optional: value > 0.5 is valid
};

/// Options of calibrate_camera_response.
struct CalibrateOptions {
  double low = 0.5 / 255.0, high = 254.5 / 255.0;  ///< clipping levels on stored values
  std::optional<std::array<float, 3>> invalid_colour;  ///< marker colour of invalid pixels
  std::string solver = "auto";  ///< auto | debevec_malik | robertson | mitsunaga_nayar
  double lambda = 50.0;         ///< Debevec-Malik smoothness
  int per_bin = 8;              ///< points per (channel, exposure, 8-code bin)
  std::uint64_t seed = 1;
};

/// One solver's held-out fit.
struct SolverScore {
  std::string solver;       ///< e.g. "robertson", "mitsunaga_nayar"
  int degree = 0;           ///< polynomial degree (Mitsunaga-Nayar), else 0
  double held_out = 0.0;    ///< RMS residual of held-out points, stops (2-fold, mean)
};

/// What calibrate_camera_response found.
struct Calibration {
  CameraResponse response;          ///< a ResponseCurve::table response
  std::string solver;               ///< the one used
  int degree = 0;                   ///< its polynomial degree (Mitsunaga-Nayar)
  std::string reason;               ///< why that one, with the scores
  std::vector<SolverScore> scores;  ///< every solver's score
  std::size_t points = 0;           ///< sample points used
  std::size_t rejected_edges = 0, rejected_motion = 0;  ///< candidates left out, and why
  std::array<int, 3> codes_covered{};  ///< distinct weighted codes per channel in the samples
};

/// Calibrates from `sets` (sets with one image are ignored). Throws UserError when no set has
/// two images or no point is valid and consistent.
Calibration calibrate_camera_response(std::span<const BracketSet> sets,
                                      const CalibrateOptions& options);

}  // namespace relight::math
