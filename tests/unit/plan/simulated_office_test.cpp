// Graph shape of the simulated-office planner (src/plan/simulated_office.cpp): the dense
// light-stage graph unchanged, the simulation from the office probes, the office method under
// office/, and the office-vs-dense evaluation.
#include "plan_test_util.h"

using namespace plan_test;

TEST_CASE("simulated_office planner: dense graph, simulation, office method, comparison") {
  const fs::path dir = fresh_dir("sim_shape");
  synth::CaptureOptions o;
  o.lights = 6;
  o.probe_width = 16;
  o.ball_size = 16;
  const fs::path dense = synth_capture(dir / "dense", synth::CaptureKind::light_stage, 24, o);
  const fs::path office = synth_capture(dir / "office", synth::CaptureKind::office_room, 24, o);
  write_envmaps(dir);
  const std::string ls_yaml = "pipeline: light_stage\nstages: {}\nrender:\n  envmaps: [a.hdr]\n";
  const std::string sim_yaml = "pipeline: simulated_office\nstages:\n  simulate: {office: " +
                               office.string() + "}\nrender:\n  envmaps: [a.hdr]\n";
  const plan::Plan ls = plan_of(dir, ls_yaml, dense);
  const plan::Plan sim = plan_of(dir, sim_yaml, dense);
  // Every dense node is planned exactly as the light-stage pipeline plans it.
  for (const auto& n : ls.graph.nodes()) {
    const core::Node* s = sim.graph.find(n.id);
    REQUIRE_MESSAGE(s != nullptr, n.id);
    CHECK(core::node_declaration(*s) == core::node_declaration(n));
  }
  const auto office_capture = manifest::load_capture(office);
  const std::size_t n = office_capture.conditions.size();
  CHECK(feeders(sim, "simulate", "probes").size() == n);
  CHECK(feeders(sim, "simulate", "stack") == std::vector<std::string>{"stack"});
  CHECK(feeders(sim, "simulate", "lights") == std::vector<std::string>{"directions"});
  CHECK(ids_of_kind(sim, "colour_scale").empty());  // one white balance: no colour scaling
  const auto stack_in = feeders(sim, "office/stack", "images");
  REQUIRE(stack_in.size() == n);
  for (const auto& from : stack_in)
    CHECK((from == "simulate" || from.rfind("office/sub/", 0) == 0));
  CHECK(feeders(sim, "office/relight/a", "stack") == std::vector<std::string>{"office/stack"});
  CHECK(feeders(sim, "evaluate/office_vs_dense/a", "frames") ==
        std::vector<std::string>{"office/relight/a"});
  CHECK(feeders(sim, "evaluate/office_vs_dense/a", "truth") ==
        std::vector<std::string>{"relight/a"});
  CHECK(feeders(sim, "evaluate/office_truth/a", "truth") ==
        std::vector<std::string>(1, "truth/a"));
  std::set<std::string> published;
  for (const auto& pub : sim.graph.publications()) published.insert(pub.to.string());
  for (const char* to : {"dense/frames/a", "office/frames/a", "metrics.json",
                         "office/metrics.json", "dense/metrics.json"})
    CHECK_MESSAGE(published.count(to), to);

  // The exposure change reruns both methods' relighting and the comparisons, never the
  // simulation.
  const plan::Plan sim2 = plan_of(dir, sim_yaml, dense, {"render.exposure_stops=1"});
  const auto changed = rerun(sim, sim2);
  CHECK(changed.count("relight/a"));
  CHECK(changed.count("office/relight/a"));
  CHECK(changed.count("evaluate/office_vs_dense/a"));
  CHECK_FALSE(changed.count("simulate"));
  CHECK_FALSE(changed.count("office/stack"));
}
