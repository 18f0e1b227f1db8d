#include "stages/probe_unwrap.h"

#include "base/error.h"
#include "io/image_io.h"
#include "math/probe.h"
#include "stages/params.h"

namespace relight::stages {

void run_probe_unwrap(const StageIO& io) {
  ParamReader p("probe_unwrap", io.params);
  const nlohmann::json& circle = p.raw("circle");
  const nlohmann::json& res = p.raw("resolution");
  p.finish();
  if (!circle.is_array() || circle.size() != 3 || !circle[0].is_number() ||
      !circle[1].is_number() || !circle[2].is_number())
    fail("probe_unwrap: 'circle' must be [cx, cy, r] in pixels, found {}", circle.dump());
  const math::Circle c{circle[0].get<double>(), circle[1].get<double>(), circle[2].get<double>()};
  int width = 256;
  if (!res.is_null()) {
    if (!res.is_array() || res.size() != 2 || !res[0].is_number_integer() ||
        !res[1].is_number_integer() || res[0].get<int>() != 2 * res[1].get<int>() ||
        res[1].get<int>() < 1)
      fail("probe_unwrap: 'resolution' must be [W, H] with W = 2H >= 2, found {}", res.dump());
    width = res[0].get<int>();
  }
  const Image ball = io::read_image(io.input("ball"));
  if (!(c.r > 0.0) || !math::circle_inside_image(c, ball.width, ball.height))
    fail("probe_unwrap: circle [{}, {}, {}] is not inside the {}x{} probe image {}", c.cx, c.cy,
         c.r, ball.width, ball.height, io.input("ball").string());
  io::write_image(io.output("latlong.exr"), math::latlong_from_ball(ball, c, width));
}

namespace {
constexpr SlotDecl kProbeUnwrapInputs[] = {
    {"ball", Arity::one, ArtifactType::image},
};
constexpr OutputDecl kProbeUnwrapOutputs[] = {
    {"latlong", "latlong.exr", ArtifactType::envmap},
};
constexpr ParamDecl kProbeUnwrapParams[] = {
    {.name = "circle",
     .type = ParamType::array,
     .doc = "[cx, cy, r] of the ball in the image, pixels (planner)."},
    {.name = "resolution",
     .type = ParamType::array,
     .default_json = R"([256, 128])",
     .user = true,
     .doc = "[W, H] of the lat-long probe (W = 2H)."},
};
}  // namespace

RELIGHT_STAGE_KIND(probe_unwrap) = {"probe_unwrap",     1,
                                    kProbeUnwrapInputs, kProbeUnwrapOutputs,
                                    kProbeUnwrapParams, run_probe_unwrap};

}  // namespace relight::stages
