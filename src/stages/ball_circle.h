#pragma once
/// The mirror ball's circle of a probe stage: given by the planner ([cx, cy, r] from the
/// capture manifest), or found in the stage's own input picture by math::find_mirror_ball when
/// the manifest gives none (`probe: {image: ball.png}`). Shared by probe_unwrap and
/// highlight_direction, which record the result (source, confidence, the other candidates)
/// in their JSON output.
#include <nlohmann/json.hpp>
#include <string>

#include "math/image.h"
#include "math/probe.h"

namespace relight::stages {

/// A circle and where it came from.
struct BallCircleChoice {
  math::Circle circle;
  bool found = false;       ///< true: detected in the picture (else given)
  double confidence = 1.0;  ///< detection confidence (1 when given)
  nlohmann::json record;    ///< {circle, source, confidence, candidates} for the output JSON
};

/// The circle of a non-null "circle" param: [cx, cy, r] with r > 0, else UserError naming
/// `what`.
math::Circle parse_ball_circle(const nlohmann::json& param, const std::string& what);

/// `param` is the stage's "circle" param: [cx, cy, r] (r > 0) or null (find it in `image`).
/// `what` names the stage and condition for messages, `image_name` the picture. Throws
/// UserError when the param is malformed, or when no convincing ball is found (listing the
/// best candidates and how to give the circle by hand).
BallCircleChoice choose_ball_circle(const nlohmann::json& param, const Image& image,
                                    const std::string& what, const std::string& image_name);

}  // namespace relight::stages
