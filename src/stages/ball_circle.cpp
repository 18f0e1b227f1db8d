#include "stages/ball_circle.h"

#include <fmt/format.h>

#include <algorithm>

#include "base/error.h"
#include "math/ball_detect.h"

namespace relight::stages {

math::Circle parse_ball_circle(const nlohmann::json& param, const std::string& what) {
  if (!param.is_array() || param.size() != 3 || !param[0].is_number() || !param[1].is_number() ||
      !param[2].is_number() || !(param[2].get<double>() > 0))
    fail("{}: circle must be [cx, cy, r] with r > 0, found {}", what, param.dump());
  return {param[0].get<double>(), param[1].get<double>(), param[2].get<double>()};
}

BallCircleChoice choose_ball_circle(const nlohmann::json& param, const Image& image,
                                    const std::string& what, const std::string& image_name) {
  BallCircleChoice out;
  if (!param.is_null()) {
    out.circle = parse_ball_circle(param, what);
    out.record = {{"circle", param}, {"source", "manifest"}};
    return out;
  }
  const math::BallSearch search = math::find_mirror_ball(image);
  nlohmann::json candidates = nlohmann::json::array();
  std::string listed;
  for (const math::BallCircle& c : search.candidates) {
    candidates.push_back({{"circle", {c.cx, c.cy, c.r}}, {"confidence", c.confidence}});
    if (candidates.size() <= 3)
      listed += fmt::format("{}[{:.1f}, {:.1f}, {:.1f}] confidence {:.2f}", listed.empty() ? "" : "; ",
                            c.cx, c.cy, c.r, c.confidence);
  }
  if (search.candidates.empty() || search.candidates.front().confidence < math::kConvincingBall ||
      !math::circle_inside_image({search.candidates.front().cx, search.candidates.front().cy,
                                  search.candidates.front().r},
                                 image.width, image.height))
    fail("{}: no convincing mirror ball found in {} ({}x{}; confidence >= {} needed): {}; give the "
         "probe's circle by hand: 'probe: {{image: ..., circle: [cx, cy, r]}}' (pixels, top row 0)",
         what, image_name, image.width, image.height, math::kConvincingBall,
         listed.empty() ? "no circular edge at all" : "best candidates " + listed);
  const math::BallCircle& best = search.candidates.front();
  out.circle = {best.cx, best.cy, best.r};
  out.found = true;
  out.confidence = best.confidence;
  out.record = {{"circle", {best.cx, best.cy, best.r}},
                {"source", "found"},
                {"confidence", best.confidence},
                {"candidates", candidates}};
  return out;
}

}  // namespace relight::stages
