#include "author/ball.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "base/error.h"
#include "io/image_io.h"

namespace relight::author {

namespace {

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
  why = "no ball found automatically";
  return std::nullopt;
}

}  // namespace relight::author
