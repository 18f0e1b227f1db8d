#pragma once
/// `relight-pipeline init`, step 3: the mirror ball of a condition's probe picture, as a guess
/// with its confidence and how it was found.
#include <optional>
#include <string>

#include "author/scan.h"

namespace relight::author {

/// A ball circle in pixels of `picture` (centre cx, cy, radius r; top row 0).
struct BallGuess {
  double cx = 0, cy = 0, r = 0;
  double confidence = 0;  ///< 0 .. 1
  std::string how;        ///< "the ball fills the picture", "edges and rim (find_mirror_ball)"
};

/// Finds the mirror ball in `picture`: a picture that is the ball alone (square, black outside
/// the inscribed circle, as cropped or rendered probes are) gives that circle; otherwise the
/// best candidate of math::find_mirror_ball when its confidence reaches 0.6 (and the stages'
/// math::kConvincingBall), rounded to 0.1 pixel. nullopt when neither is convincing (`why` then says what was seen).
std::optional<BallGuess> find_ball(const Picture& picture, std::string& why);

}  // namespace relight::author
