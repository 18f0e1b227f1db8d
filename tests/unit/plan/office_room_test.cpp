// Graph shape of the office-room planner (src/plan/office_room.cpp, office_relight.cpp): HDR,
// colour scaling and subtraction per condition, the lighting basis per env map, and which
// nodes a param change reruns.
#include <fstream>
#include <iterator>
#include <string>

#include "base/error.h"
#include "plan_test_util.h"

using namespace plan_test;

namespace {

const char* kPipeline =
    "pipeline: office_room\n"
    "stages:\n  probe_unwrap: {resolution: [16, 8]}\n"
    "render:\n  envmaps: [a.hdr]\n  rotations: 2\n";

struct Office {
  fs::path dir, capture;
};

Office office(const std::string& name) {
  Office o{fresh_dir(name), {}};
  synth::CaptureOptions opt;
  opt.probe_width = 16;
  opt.ball_size = 16;
  o.capture = synth_capture(o.dir, synth::CaptureKind::office_room, 24, opt);
  write_envmaps(o.dir);
  return o;
}

}  // namespace

TEST_CASE("office_room planner: per-condition processing and the basis per env map") {
  const Office o = office("office_shape");
  const plan::Plan p = plan_of(o.dir, kPipeline, o.capture);
  const auto capture = manifest::load_capture(o.capture);
  const std::size_t n = capture.conditions.size();
  int tinted = 0, subtracted = 0, balls = 0;
  for (const auto& c : capture.conditions) {
    tinted += c.tinted.value ? 1 : 0;
    // Overlaps subtract their half, every other condition but the dark room the dark room.
    subtracted += c.overlap_of || c.role.value != manifest::Role::dark_room ? 1 : 0;
    balls += c.probe && c.probe->format.value == manifest::ProbeFormat::mirror_ball ? 1 : 0;
  }
  REQUIRE(capture.dark_room() != nullptr);
  const auto counts = kind_counts(p);
  CHECK(ids_of_kind(p, "hdr_merge").size() >= n);  // objects, plus bracketed probes
  CHECK(counts.at("probe_unwrap") == balls);
  CHECK(counts.at("colour_scale") == tinted);
  CHECK(counts.at("subtract") == 2 * subtracted);  // object and probe
  CHECK(counts.at("stack") == 1);
  CHECK(counts.at("lighting_basis") == 1);
  CHECK(counts.at("relight") == 1);
  CHECK(counts.at("frames") == 1);

  // The stack reads each condition's processed image in condition order; the basis reads
  // every processed probe (weights in probe units).
  const auto stack_in = feeders(p, "stack", "images");
  REQUIRE(stack_in.size() == n);
  for (std::size_t k = 0; k < n; ++k) {
    const auto& c = capture.conditions[k];
    const std::string id = c.id.value;
    const bool sub = c.overlap_of || c.role.value != manifest::Role::dark_room;
    const std::string processed = sub ? "sub/" + id + "/object" : "hdr/" + id;
    CHECK(stack_in[k] == (c.tinted.value ? "colour/" + id : processed));
    // Colour scaling comes after subtraction (issue 14): it scales the tinted direct light,
    // measured on the processed image, not the dark room's indirect light in it.
    if (c.tinted.value) {
      CHECK(feeders(p, "colour/" + id, "tinted") == std::vector<std::string>{processed});
      CHECK(feeders(p, "colour/" + id, "targets") ==
            std::vector<std::string>{processed, "sub/" + id + "/probe"});
    }
  }
  CHECK(feeders(p, "basis/a", "probes").size() == n);
  CHECK(feeders(p, "relight/a", "weights") == std::vector<std::string>{"basis/a"});
  CHECK(feeders(p, "relight/a", "stack") == std::vector<std::string>{"stack"});
  CHECK(feeders(p, "background/a", "envmap") == std::vector<std::string>{"basis/a"});
  const std::string ref = capture.reference()->id.value;
  for (const auto& id : ids_of_kind(p, "colour_scale"))
    CHECK(feeders(p, id, "reference") == std::vector<std::string>{"sub/" + ref + "/object"});
}

TEST_CASE("office_room planner: optimise when listed, and what a param change reruns") {
  const Office o = office("office_rerun");
  const plan::Plan base = plan_of(o.dir, kPipeline, o.capture);
  CHECK(ids_of_kind(base, "optimise").empty());
  const std::string with_opt =
      "pipeline: office_room\n"
      "stages:\n  probe_unwrap: {resolution: [16, 8]}\n  optimise: {space: original}\n"
      "render:\n  envmaps: [a.hdr]\n  rotations: 2\n";
  const plan::Plan opt = plan_of(o.dir, with_opt, o.capture);
  CHECK(ids_of_kind(opt, "optimise") == std::vector<std::string>{"optimise/a"});
  CHECK(feeders(opt, "optimise/a", "weights") == std::vector<std::string>{"basis/a"});
  CHECK(feeders(opt, "optimise/a", "angles") == std::vector<std::string>{"basis/a"});
  CHECK(feeders(opt, "relight/a", "weights") == std::vector<std::string>{"optimise/a"});

  // The exposure change: relight and what follows it only.
  const auto exposure =
      rerun(base, plan_of(o.dir, kPipeline, o.capture, {"render.exposure_stops=-1"}));
  CHECK(kinds_of(base, exposure) ==
        std::set<std::string>{"relight", "truth", "frames", "evaluate"});
  // A probe_unwrap param: the probes, their subtraction and everything reading probes, never
  // an object image's HDR merge (the stack may rerun only through a tinted condition's colour
  // node, which scales object and probe together, and is then cut off by identical bytes).
  const auto unwrap = rerun(
      base, plan_of(o.dir, kPipeline, o.capture, {"stages.probe_unwrap.resolution=[8, 4]"}));
  CHECK(kinds_of(base, unwrap).count("probe_unwrap"));
  CHECK(unwrap.count("basis/a"));
  for (const auto& id : ids_of_kind(base, "hdr_merge"))
    if (id.rfind("hdr/", 0) == 0) CHECK_FALSE(unwrap.count(id));
}

TEST_CASE("office_room planner: stages.integrate (eq. 5.8) and stages.stack reach their nodes") {
  // Issue 14: the planner ignored both sections.
  const Office o = office("office_integrate");
  const std::string voronoi =
      "pipeline: office_room\n"
      "stages:\n  probe_unwrap: {resolution: [16, 8]}\n"
      "  find_lights: {method: energy, direction: centroid}\n"
      "  integrate: {kind: gaussian, sigma: 12}\n  stack: {precision: f16}\n"
      "render:\n  envmaps: [a.hdr]\n  rotations: 2\n";
  const plan::Plan p = plan_of(o.dir, voronoi, o.capture);
  const auto& bp = node(p, "basis/a").params;
  CHECK(bp["integration"] == "gaussian_angular");
  CHECK(bp["sigma"] == 12);
  CHECK(feeders(p, "basis/a", "directions") == std::vector<std::string>{"lights"});
  CHECK(node(p, "stack").params["precision"] == "f16");
  CHECK(node(p, "stack").params["linearise"] == "none");
  const plan::Plan pixel =
      plan_of(o.dir, voronoi, o.capture,
              {"stages.integrate.kind=gaussian_pixel", "stages.integrate.variance=50"});
  CHECK(node(pixel, "basis/a").params["integration"] == "gaussian_pixel");
  CHECK(node(pixel, "basis/a").params["variance"] == 50);
  // Point integration (the default) plans no directions slot: eq. 5.7.
  const plan::Plan point = plan_of(o.dir, voronoi, o.capture, {"stages.integrate.kind=point"});
  CHECK(!has_slot(point, "basis/a", "directions"));
  // A Gaussian has no centre on hand-drawn masks: an error naming the section.
  const std::string masks =
      "pipeline: office_room\n"
      "stages:\n  probe_unwrap: {resolution: [16, 8]}\n  find_lights: {method: masks}\n"
      "  integrate: {kind: gaussian}\n"
      "render:\n  envmaps: [a.hdr]\n  rotations: 2\n";
  CHECK_THROWS_WITH_AS(plan_of(o.dir, masks, o.capture), doctest::Contains("eq. 5.8"), UserError);
  const std::string gamma =
      "pipeline: office_room\n"
      "stages:\n  probe_unwrap: {resolution: [16, 8]}\n  stack: {linearise: gamma}\n"
      "render:\n  envmaps: [a.hdr]\n  rotations: 2\n";
  CHECK_THROWS_WITH_AS(plan_of(o.dir, gamma, o.capture), doctest::Contains("stack.linearise"),
                       UserError);
}

TEST_CASE("office_room planner: probe brackets are merged in scene radiance, objects in the reference's units") {
  // A probe given as one HDR image is taken as scene radiance, and so is the env map; a
  // bracketed probe must land in the same units (1 s at f/8, ISO 100: a picture taken at
  // 1/4 s is divided by 0.25), or every relit frame is 1 / t_ref too bright (issue 14, the
  // Cycles office room: 4x). The objects stay in the reference picture's units.
  const Office o = office("office_probe_units");
  std::ifstream in(o.capture);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // The first condition's "probe: {image: P, circle: [..]}" becomes one bracket at 1/4 s.
  const std::string head = "probe: {image: ", mid = ", circle: ";
  const std::size_t at = text.find(head);
  REQUIRE(at != std::string::npos);
  const std::size_t comma = text.find(mid, at);
  const std::size_t end = text.find("]}", comma);
  REQUIRE(comma != std::string::npos);
  REQUIRE(end != std::string::npos);
  const std::string image = text.substr(at + head.size(), comma - at - head.size());
  const std::string circle = text.substr(comma + mid.size(), end + 1 - comma - mid.size());
  text.replace(at, end + 2 - at,
               "probe: {circle: " + circle + ", brackets: [{image: " + image + ", shutter: '1/4'}]}");
  std::ofstream(o.capture) << text;
  const plan::Plan p = plan_of(o.dir, kPipeline, o.capture);
  const auto capture = manifest::load_capture(o.capture);
  const std::string ref = capture.reference()->id.value;
  const auto& probe = node(p, "hdr_probe/" + ref).params["exposures"];
  REQUIRE(probe.size() == 1);
  CHECK(probe[0].get<double>() == doctest::Approx(0.25));
  // The reference's own first object bracket is exposure 1 (its units), whatever its shutter.
  const auto& object = node(p, "hdr/" + ref).params["exposures"];
  REQUIRE(!object.empty());
  CHECK(object[0].get<double>() == doctest::Approx(1.0));
  // The other probes stay single HDR images: no merge node.
  CHECK(ids_of_kind(p, "hdr_merge").size() == capture.conditions.size() + 1);
}
