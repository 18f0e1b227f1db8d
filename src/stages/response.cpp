#include "stages/response.h"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <vector>

#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"
#include "math/response_calibrate.h"
#include "stages/hdr_merge_params.h"
#include "stages/params.h"

namespace relight::stages {

namespace {
// The planner copies these from the hdr_merge nodes (stages.hdr_merge); the response kind has
// no section of its own.
constexpr ParamDecl planner_set(ParamDecl d) {
  d.user = false;
  return d;
}
constexpr SlotDecl kResponseInputs[] = {
    {"brackets", Arity::many, ArtifactType::image},
};
constexpr OutputDecl kResponseOutputs[] = {
    {"response", "response.json", ArtifactType::table},
};
constexpr ParamDecl kResponseParams[] = {
    {.name = "sets",
     .type = ParamType::array,
     .doc = "Number of images of each bracket set, in the order of the inputs (planner)."},
    {.name = "exposures",
     .type = ParamType::array,
     .doc = "Relative exposure of every image (planner)."},
    kHdrSolverParam,
    kHdrSmoothnessParam,
    planner_set(kHdrSamplesParam),
    kHdrSeedParam,
    planner_set(kHdrDarknessParam),
    planner_set(kHdrSaturationParam),
    kHdrInvalidColourParam,
};
}  // namespace

RELIGHT_STAGE_KIND(response) = {
    "response", 1, kResponseInputs, kResponseOutputs, kResponseParams, run_response};

void run_response(const StageIO& io) {
  ParamReader p(relight_stage_kind_response, io.params);
  const nlohmann::json& sets = p.raw("sets");
  const nlohmann::json& exposures = p.raw("exposures");
  math::CalibrateOptions o;
  o.solver = p.choice("solver");
  o.lambda = p.number("smoothness");
  const int samples = p.integer("samples");
  o.seed = static_cast<std::uint64_t>(p.integer("seed"));
  o.low = p.number("darkness");
  o.high = p.number("saturation");
  o.invalid_colour = read_invalid_colour(p, "response");
  p.finish();
  const auto& files = io.input_list("brackets");
  std::size_t total = 0, largest = 1;
  if (!sets.is_array()) fail("response: 'sets' must list the image count of each set");
  for (const auto& n : sets) {
    if (!n.is_number_unsigned() || n.get<std::size_t>() == 0)
      fail("response: 'sets' must list positive image counts, found {}", sets.dump());
    total += n.get<std::size_t>();
    largest = std::max(largest, n.get<std::size_t>());
  }
  if (total != files.size() || !exposures.is_array() || exposures.size() != files.size())
    fail("response: {} images, but 'sets' counts {} and 'exposures' lists {}", files.size(), total,
         exposures.is_array() ? exposures.size() : 0);
  o.per_bin = std::max(1, samples / (3 * 32 * static_cast<int>(largest) *
                                     static_cast<int>(std::max<std::size_t>(sets.size(), 1))));
  std::vector<Image> images;
  images.reserve(files.size());
  for (std::size_t k = 0; k < files.size(); ++k) {
    io.report(0.5 * static_cast<double>(k) / static_cast<double>(files.size()), "reading");
    images.push_back(io::read_image(files[k]));
  }
  std::vector<math::BracketSet> bsets;
  std::size_t k = 0;
  for (const auto& n : sets) {
    math::BracketSet s;
    for (std::size_t i = 0; i < n.get<std::size_t>(); ++i, ++k) {
      if (!exposures[k].is_number() || !(exposures[k].get<double>() > 0.0))
        fail("response: exposure {} must be a positive number, found {}", k, exposures[k].dump());
      if (!images[k].same_size(images[k - i]))
        fail("response: {} is {}x{}, the first image of its set {}x{}", files[k].string(),
             images[k].width, images[k].height, images[k - i].width, images[k - i].height);
      s.images.push_back(&images[k]);
      s.exposures.push_back(exposures[k].get<double>());
    }
    bsets.push_back(std::move(s));
  }
  io.report(0.6, "solving");
  const math::Calibration c = math::calibrate_camera_response(bsets, o);
  nlohmann::json scores = nlohmann::json::array();
  for (const auto& s : c.scores)
    scores.push_back({{"solver", s.solver}, {"degree", s.degree}, {"held_out_stops", s.held_out}});
  const nlohmann::json out = {
      {"solver", c.solver},
      {"degree", c.degree},
      {"smoothness", o.lambda},
      {"reason", c.reason},
      {"scores", scores},
      {"sets", sets.size()},
      {"points", c.points},
      {"rejected_edges", c.rejected_edges},
      {"rejected_motion", c.rejected_motion},
      {"codes_covered", c.codes_covered},
      {"curve", {c.response.log_table[0], c.response.log_table[1], c.response.log_table[2]}}};
  write_file_atomic(io.output("response.json"), out.dump(1) + "\n");
}

}  // namespace relight::stages
