// Graph shape of the light-stage planner (src/plan/light_stage.cpp): node count and kinds per
// env map, which output feeds which slot, and which nodes a param change reruns.
#include "plan_test_util.h"

using namespace plan_test;

namespace {

const char* kPipeline =
    "pipeline: light_stage\n"
    "stages:\n  stack: {}\n  evaluate: {}\n"
    "render:\n  envmaps: [a.hdr, b.hdr]\n  rotations: 3\n";

struct LightStage {
  fs::path dir, capture;
};

LightStage light_stage(const std::string& name) {
  LightStage ls{fresh_dir(name), {}};
  synth::CaptureOptions o;
  o.lights = 6;
  ls.capture = synth_capture(ls.dir, synth::CaptureKind::light_stage, 24, o);
  write_envmaps(ls.dir);
  return ls;
}

}  // namespace

TEST_CASE("light_stage planner: nodes per env map, wiring and published outputs") {
  const LightStage ls = light_stage("ls_shape");
  const plan::Plan p = plan_of(ls.dir, kPipeline, ls.capture);
  const auto capture = manifest::load_capture(ls.capture);
  REQUIRE(capture.object_mask);   // the synth light stage has a mask ...
  REQUIRE(capture.ground_truth);  // ... and ground truth
  // directions, stack, leave-one-light-out; per env map: cells, weights, relight, background,
  // frames, truth and its evaluation.
  const int envs = 2;
  CHECK(p.graph.nodes().size() == static_cast<std::size_t>(3 + 7 * envs));
  const auto counts = kind_counts(p);
  for (const char* k : {"voronoi", "integrate", "relight", "background", "frames", "truth"})
    CHECK_MESSAGE(counts.at(k) == envs, k);
  CHECK(counts.at("evaluate") == envs + 1);
  CHECK(counts.at("light_directions") == 1);
  CHECK(counts.at("stack") == 1);

  // Wiring: one light set feeds cells, weights and the leave-one-out evaluation; the stack
  // (compacted: the capture has a mask) feeds relight with its pixel list.
  CHECK(feeders(p, "cells/a", "lights") == std::vector<std::string>{"directions"});
  CHECK(feeders(p, "weights/a", "cells") == std::vector<std::string>{"cells/a"});
  CHECK(feeders(p, "weights/a", "envmap") == std::vector<std::string>{"cells/a"});
  CHECK(feeders(p, "relight/a", "stack") == std::vector<std::string>{"stack"});
  CHECK(feeders(p, "relight/a", "pixels") == std::vector<std::string>{"stack"});
  CHECK(feeders(p, "relight/a", "weights") == std::vector<std::string>{"weights/a"});
  CHECK(feeders(p, "relight/b", "angles") == std::vector<std::string>{"weights/b"});
  // frames/a relights, composites and encodes in one pass (issue 16): it reads the stack and
  // the weights itself, and the background's table, which reads only the working env map.
  CHECK(feeders(p, "frames/a", "stack") == std::vector<std::string>{"stack"});
  CHECK(feeders(p, "frames/a", "weights") == std::vector<std::string>{"weights/a"});
  CHECK(feeders(p, "frames/a", "background") == std::vector<std::string>{"background/a"});
  CHECK(feeders(p, "background/a", "envmap") == std::vector<std::string>{"cells/a"});
  CHECK(p.graph.find("background/a")->inputs.size() == 1);
  CHECK(feeders(p, "evaluate/truth/a", "frames") == std::vector<std::string>{"relight/a"});
  // The truth renders one frame per rotation.
  CHECK(feeders(p, "evaluate/truth/a", "truth").size() == 3);
  CHECK(feeders(p, "evaluate/leave_one_light_out", "stack") == std::vector<std::string>{"stack"});
  CHECK(node(p, "stack").params["image_scale"] == 1.0);

  std::set<std::string> published;
  for (const auto& pub : p.graph.publications()) published.insert(pub.to.string());
  for (const char* to : {"frames/a", "frames/b", "cells/a.png", "metrics_a.json",
                         "metrics_b.json", "leave_one_light_out.json"})
    CHECK_MESSAGE(published.count(to), to);
}

TEST_CASE("light_stage planner: what a param change reruns") {
  const LightStage ls = light_stage("ls_rerun");
  const plan::Plan base = plan_of(ls.dir, kPipeline, ls.capture);
  // The exposure change is a param of relight, frames and truth only: the evaluation
  // follows; directions, stack, cells, weights and the background table (keyed by the env
  // map and the camera alone) stay cached.
  const auto exposure = rerun(base, plan_of(ls.dir, kPipeline, ls.capture,
                                            {"render.exposure_stops=1"}));
  CHECK(kinds_of(base, exposure) ==
        std::set<std::string>{"relight", "truth", "frames", "evaluate"});
  CHECK_FALSE(exposure.count("evaluate/leave_one_light_out"));
  // The rotation count is a param of the weights: cells and the stack stay.
  const auto rotations = rerun(base, plan_of(ls.dir, kPipeline, ls.capture,
                                             {"render.rotations=4"}));
  CHECK(rotations.count("weights/a"));
  CHECK_FALSE(rotations.count("cells/a"));
  CHECK_FALSE(rotations.count("stack"));
  CHECK_FALSE(rotations.count("directions"));
  // The image scale reaches the nodes that read object images or the mask, and what follows
  // them; never the light set, the cells or the weights.
  const auto scale = rerun(base, plan_of(ls.dir, kPipeline, ls.capture,
                                         {"render.image_scale=0.5"}));
  CHECK(scale.count("stack"));
  CHECK(scale.count("relight/a"));
  CHECK_FALSE(scale.count("weights/a"));
  CHECK_FALSE(scale.count("cells/a"));
  // A stack param reruns the stack and what reads it.
  const auto precision = rerun(base, plan_of(ls.dir, kPipeline, ls.capture,
                                             {"stages.stack.precision=f16"}));
  CHECK(precision.count("stack"));
  CHECK_FALSE(precision.count("weights/a"));
}

TEST_CASE("light_stage planner: no evaluate section, no leave-one-light-out node") {
  const LightStage ls = light_stage("ls_no_eval");
  const plan::Plan p = plan_of(
      ls.dir, "pipeline: light_stage\nstages: {}\nrender:\n  envmaps: [a.hdr]\n", ls.capture);
  CHECK(p.graph.find("evaluate/leave_one_light_out") == nullptr);
  CHECK(ids_of_kind(p, "evaluate") == std::vector<std::string>{"evaluate/truth/a"});
}
