#pragma once
/// HDR assembly from exposure brackets (thesis 2.2.3, eq. 2.1; Debevec and Malik 1997):
///   ln E = sum_k w(Z_k) (ln f^-1(Z_k) - ln t_k) / sum_k w(Z_k)
/// per pixel and channel, with the hat weight w, the inverse camera response f^-1 (linear,
/// gamma, sRGB or calibrated) and each bracket's relative exposure t_k = shutter (ISO/100)/N^2.
/// Pixels no bracket exposes well are never NaN or 0-divided: saturated in every bracket they
/// take the shortest exposure's value, dark in every bracket the longest's, and they are
/// flagged. Invalid pixels (a marker colour or a mask) are left out of the sums and flagged.
/// The merge is one pass per bracket over 16-bit lookup tables of weight and log (or linear)
/// value, threaded over rows; its working memory is within 2x of the output images.
#include <array>
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "math/image.h"
#include "math/response.h"
#include "stages/stage.h"

namespace relight::stages {

/// One exposure of a bracket.
struct HdrBracket {
  const Image* image = nullptr;  ///< stored values in [0, 1] (codes / 255 or / 65535), 1-4 ch
  double exposure = 1.0;         ///< relative exposure t (ISO/100) / N^2, > 0
};

/// Whether eq. 2.1 averages logarithms (the thesis) or linear values (lower noise).
enum class HdrDomain { log, linear };

/// Options of merge_hdr. Defaults: the linear-domain maximum-likelihood merge (below).
struct HdrMergeOptions {
  math::CameraResponse response;  ///< inverse response applied to stored values
  double low = 0.5 / 255.0;       ///< values <= low are dark: weight 0
  double high = 254.5 / 255.0;    ///< values >= high are saturated: weight 0
  /// linear (default): X = sum_k w_k t_k^q X_k / sum_k w_k t_k^q with X_k = f^-1(z_k) / t_k and
  /// q = exposure_power = 2, i.e. sum w t f^-1(z) / sum w t^2, the maximum-likelihood estimate
  /// for noise constant in linear units (Robertson et al.'s); log: eq. 2.1, the mean of
  /// ln X_k weighted by the hat and the noise factor (noise_power 2).
  HdrDomain domain = HdrDomain::linear;
  /// Power p of the noise factor min(1, (s_ref / s(z))^p) that scales the hat weight, s the
  /// response's log slope d ln X / dz and s_ref its median over the unclipped codes (where a
  /// code step is a large step in log radiance an observation is noisier); 0: the hat alone.
  double noise_power = 0.0;
  /// Power q of each bracket's exposure in its weights, (t / t_max)^q (0: none).
  double exposure_power = 2.0;
  /// Stored RGB value (in [0, 1]) that marks an invalid pixel in a bracket (e.g. Debevec's
  /// pure blue (0, 0, 1)); matched within half a code of 8 bits.
  std::optional<std::array<float, 3>> invalid_colour;
  /// One-channel mask of the brackets' size: value > 0.5 is valid, else invalid everywhere.
  const Image* valid_mask = nullptr;
  /// Per bracket (empty: none): the translation (dx, dy) that aligns it to the reference,
  /// i.e. the merge reads bracket k at (x - dx, y - dy); pixels shifted in from outside are
  /// left out of that bracket (and flagged excluded).
  std::vector<std::array<int, 2>> shifts;
  /// Per pixel (empty: none): bit k set = bracket k is a ghost here (math/deghost.h), left out.
  const std::vector<std::uint32_t>* ghosts = nullptr;
};

/// Bits of the flags map (stored as exact small integers in a float image).
enum HdrFlag : int {
  kHdrSaturated = 1,  ///< some channel was saturated in every bracket (shortest value used)
  kHdrDark = 2,       ///< some channel was dark in every bracket (longest value used)
  kHdrExcluded = 4,   ///< at least one bracket was invalid here and left out
  kHdrInvalid = 8,    ///< every bracket was invalid here: radiance 0, confidence 0
  kHdrGhost = 16,     ///< some bracket disagreed with the reference exposure and was left out
};

/// What merge_hdr produces.
struct HdrMergeResult {
  Image radiance;    ///< linear radiance per unit relative exposure; 1 or 3 channels
  /// 1 channel in [0, 1]: min(1, the sum over brackets of the least channel's weight, the
  /// exposure factor left out).
  Image confidence;
  Image flags;       ///< 1 channel: OR of HdrFlag bits
  std::size_t saturated = 0, dark = 0, excluded = 0, invalid = 0, ghost = 0;  ///< pixel counts

  /// Counts and the pixel total as JSON (for the stage's table).
  nlohmann::json summary() const;
};

/// Merges `brackets` (>= 1, all the same size and channel count, exposures > 0 and finite).
/// Throws UserError when they are not, naming the bracket index. Alpha channels are dropped.
/// Every output value is finite (radiances beyond float range are clamped to FLT_MAX).
HdrMergeResult merge_hdr(std::span<const HdrBracket> brackets, const HdrMergeOptions& options);

/// The calibrated response of a `response` stage's response.json (3 x 256 log tables).
/// Throws UserError naming `what` when the JSON is not one.
math::CameraResponse response_from_json(const nlohmann::json& j, const std::string& what);

/// Stage `hdr_merge`. Inputs: "brackets" (one image per exposure, in the order of the
/// `exposures` param), optional "valid_mask" (1-channel image, white = valid), optional
/// "response" (a response stage's response.json). Params: exposures (relative, one per bracket,
/// any order), response (linear | gamma | srgb | table: the response input | calibrate: from
/// this node's own brackets), gamma, smoothness, samples, seed, solver, darkness/saturation
/// (clipping levels on stored values), domain (log | linear), invalid_colour ([r, g, b] 8-bit
/// codes), align (none | mtb), deghost (+ deghost_threshold, stops), white_balance (as_shot |
/// daylight | none | custom with white_balance_multipliers: how camera RAW brackets are read).
/// Outputs: radiance.exr, confidence.exr, flags.exr, hdr_merge.json (flag counts, the response
/// used and why, the alignment shifts, the ghosted fraction, the RAW white balance applied).
void run_hdr_merge(const StageIO& io);

}  // namespace relight::stages
