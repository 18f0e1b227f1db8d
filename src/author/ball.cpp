#include "author/ball.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "base/error.h"
#include "io/image_io.h"
#include "math/ball_detect.h"

namespace relight::author {

namespace {

/// Confidence from which init writes a detected circle as found. Higher than the stages'
/// threshold (math::kConvincingBall): the Memorial church's round arch, with no ball in the
/// picture, scores 0.38; below this the circle stays a TODO naming the candidate.
constexpr double kInitConfidence = 0.6;

/// The circle inscribed in a square picture when everything outside it is black and the
/// inside is not.
std::optional<BallGuess> ball_filling(const Image& im) {
  if (std::abs(im.width - im.height) > 1 || im.width < 8) return std::nullopt;
  const double cx = 0.5 * im.width, cy = 0.5 * im.height, r = 0.5 * std::min(im.width, im.height);
  const int ch = std::min(im.channels, 3);
  double outside = 0, inside = 0;
  std::size_t n_out = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const double d = std::hypot(x + 0.5 - cx, y + 0.5 - cy);
      double v = 0;
      for (int c = 0; c < ch; ++c) v = std::max(v, static_cast<double>(im.at(x, y, c)));
      if (d > r + 0.75) {
        outside = std::max(outside, v);
        ++n_out;
      } else if (d < 0.9 * r) {
        inside = std::max(inside, v);
      }
    }
  if (n_out == 0 || !(inside > 0) || outside > 1e-4 * inside) return std::nullopt;
  return BallGuess{cx, cy, r, 1.0, "the ball fills the picture (black outside the circle)"};
}

}  // namespace

std::optional<BallGuess> find_ball(const Picture& picture, std::string& why) {
  Image im;
  try {
    im = io::read_image(picture.path);
  } catch (const UserError& e) {
    why = e.what();
    return std::nullopt;
  }
  if (auto b = ball_filling(im)) return b;
  const math::BallSearch s = math::find_mirror_ball(im);
  if (s.candidates.empty()) {
    why = "no circular edge found";
    return std::nullopt;
  }
  const math::BallCircle& c = s.candidates.front();
  const double need = std::max(kInitConfidence, math::kConvincingBall);
  if (c.confidence < need) {
    why = fmt::format(
        "the best candidate [{:.1f}, {:.1f}, {:.1f}] has confidence {:.2f}, below {:.2f}: copy it "
        "here if it is the ball",
        c.cx, c.cy, c.r, c.confidence, need);
    return std::nullopt;
  }
  return BallGuess{std::round(c.cx * 10) / 10, std::round(c.cy * 10) / 10,
                   std::round(c.r * 10) / 10, c.confidence,
                   "edges and rim (math::find_mirror_ball)"};
}

}  // namespace relight::author
