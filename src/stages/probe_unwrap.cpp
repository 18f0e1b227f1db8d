#include "stages/probe_unwrap.h"

#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"
#include "math/probe.h"
#include "stages/ball_circle.h"
#include "stages/params.h"

namespace relight::stages {

namespace {
constexpr SlotDecl kProbeUnwrapInputs[] = {
    {"ball", Arity::one, ArtifactType::image},
};
constexpr OutputDecl kProbeUnwrapOutputs[] = {
    {"latlong", "latlong.exr", ArtifactType::envmap},
    {"ball", "ball.json", ArtifactType::table},
};
constexpr ParamDecl kProbeUnwrapParams[] = {
    {.name = "circle",
     .type = ParamType::array,
     .doc = "[cx, cy, r] of the ball in the image, pixels (planner); null: find the ball."},
    {.name = "resolution",
     .type = ParamType::array,
     .default_json = R"([256, 128])",
     .user = true,
     .doc = "[W, H] of the lat-long probe (W = 2H)."},
    {.name = "samples",
     .type = ParamType::integer,
     .default_json = R"(2)",
     .lo = 1,
     .hi = 64,
     .user = true,
     .doc = "Supersampling per pixel per axis; the unwrap takes one sample per pixel.",
     .planner = true},
};
}  // namespace

RELIGHT_STAGE_KIND(probe_unwrap) = {"probe_unwrap",     2,
                                    kProbeUnwrapInputs, kProbeUnwrapOutputs,
                                    kProbeUnwrapParams, run_probe_unwrap};

void run_probe_unwrap(const StageIO& io) {
  ParamReader p(relight_stage_kind_probe_unwrap, io.params);
  const nlohmann::json& circle = p.raw("circle");
  const nlohmann::json& res = p.raw("resolution");
  p.finish();
  int width = 256;
  if (!res.is_null()) {
    if (!res.is_array() || res.size() != 2 || !res[0].is_number_integer() ||
        !res[1].is_number_integer() || res[0].get<int>() != 2 * res[1].get<int>() ||
        res[1].get<int>() < 1)
      fail("probe_unwrap: 'resolution' must be [W, H] with W = 2H >= 2, found {}", res.dump());
    width = res[0].get<int>();
  }
  const Image ball = io::read_image(io.input("ball"));
  const BallCircleChoice choice =
      choose_ball_circle(circle, ball, "probe_unwrap", io.input("ball").filename().string());
  const math::Circle c = choice.circle;
  if (!(c.r > 0.0) || !math::circle_inside_image(c, ball.width, ball.height))
    fail("probe_unwrap: circle [{}, {}, {}] is not inside the {}x{} probe image {}", c.cx, c.cy,
         c.r, ball.width, ball.height, io.input("ball").string());
  io::write_image(io.output("latlong.exr"), math::latlong_from_ball(ball, c, width));
  write_file_atomic(io.output("ball.json"), choice.record.dump(1) + "\n");
}

}  // namespace relight::stages
