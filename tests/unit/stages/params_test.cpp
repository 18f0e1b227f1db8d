// ParamReader reads through the kind's declaration: defaults, ranges, choices, and errors
// that name the kind and the key.
#include "stages/params.h"

#include <doctest/doctest.h>

#include <stdexcept>

#include "base/error.h"
#include "stages/stage.h"

using namespace relight;
using namespace relight::stages;
using nlohmann::json;

namespace {

void no_run(const StageIO&) {}

constexpr ParamDecl kParams[] = {
    {.name = "sigma",
     .type = ParamType::number,
     .default_json = "5",
     .lo = 0.0,
     .hi = 180.0,
     .lo_open = true,
     .user = true,
     .doc = "width"},
    {.name = "count",
     .type = ParamType::integer,
     .default_json = "3",
     .lo = 1,
     .hi = 10,
     .doc = "count"},
    {.name = "mode",
     .type = ParamType::choice,
     .default_json = R"("fast")",
     .choices = "fast|exact",
     .user = true,
     .doc = "mode"},
    {.name = "label", .type = ParamType::text, .doc = "no default"},
    {.name = "on", .type = ParamType::boolean, .default_json = "true", .doc = "flag"},
    {.name = "list", .type = ParamType::array, .default_json = "[1, 2]", .doc = "list"},
    {.name = "wiring",
     .type = ParamType::boolean,
     .default_json = "true",
     .user = true,
     .doc = "planner",
     .planner = true},
};
constexpr OutputDecl kOutputs[] = {{"out", "out.json", ArtifactType::table}};
const StageKind kToy = {"toy", 1, {}, kOutputs, kParams, no_run};

}  // namespace

TEST_CASE("a missing key gets the declared default") {
  const json none = json::object();
  ParamReader p(kToy, none);
  CHECK(p.number("sigma") == 5.0);
  CHECK(p.integer("count") == 3);
  CHECK(p.choice("mode") == "fast");
  CHECK(p.boolean("on"));
  CHECK(p.raw("list") == json::array({1, 2}));
  CHECK(p.raw("label").is_null());
  CHECK_FALSE(p.has("sigma"));
  CHECK_NOTHROW(p.finish());
  // A null params object (a node without params) reads the same defaults.
  const json null_params;
  ParamReader q(kToy, null_params);
  CHECK(q.integer("count") == 3);
  // Without a default, a typed read of an absent key names it.
  CHECK_THROWS_WITH_AS(q.text("label"), "toy: 'label' is required", UserError);
}

TEST_CASE("given values are checked against the declared range and choices") {
  const json given = {{"sigma", 30.0}, {"count", 10}, {"mode", "exact"}};
  ParamReader p(kToy, given);
  CHECK(p.number("sigma") == 30.0);
  CHECK(p.integer("count") == 10);
  CHECK(p.choice("mode") == "exact");
  CHECK(p.has("sigma"));
  CHECK_NOTHROW(p.finish());

  auto read = [](json v, auto f) {
    ParamReader r(kToy, v);
    f(r);
  };
  CHECK_THROWS_WITH_AS(read({{"sigma", 0.0}}, [](ParamReader& r) { r.number("sigma"); }),
                       "toy: 'sigma' must be in (0, 180], found 0", UserError);
  CHECK_THROWS_WITH_AS(read({{"sigma", 181}}, [](ParamReader& r) { r.number("sigma"); }),
                       doctest::Contains("'sigma' must be in (0, 180]"), UserError);
  CHECK_THROWS_WITH_AS(read({{"count", 11}}, [](ParamReader& r) { r.integer("count"); }),
                       "toy: 'count' must be in [1, 10], found 11", UserError);
  CHECK_THROWS_WITH_AS(read({{"count", 2.5}}, [](ParamReader& r) { r.integer("count"); }),
                       doctest::Contains("'count' must be an integer"), UserError);
  CHECK_THROWS_WITH_AS(read({{"mode", "exakt"}}, [](ParamReader& r) { r.choice("mode"); }),
                       doctest::Contains("did you mean 'exact'"), UserError);
  CHECK_THROWS_WITH_AS(read({{"on", 1}}, [](ParamReader& r) { r.boolean("on"); }),
                       doctest::Contains("'on' must be true or false"), UserError);
}

TEST_CASE("finish: unknown, planner-only and unread keys are errors") {
  {
    const json v = {{"sigmaa", 1.0}};
    ParamReader p(kToy, v);
    CHECK_THROWS_WITH_AS(p.finish(), doctest::Contains("toy: unknown parameter 'sigmaa'"),
                         UserError);
    CHECK_THROWS_WITH_AS(p.finish(), doctest::Contains("did you mean 'sigma'"), UserError);
  }
  {
    const json v = {{"wiring", false}};
    ParamReader p(kToy, v);
    CHECK_THROWS_WITH_AS(p.finish(), doctest::Contains("'wiring' is read by the planner"),
                         UserError);
  }
  {
    const json v = {{"count", 2}};
    ParamReader p(kToy, v);
    CHECK_THROWS_WITH_AS(p.finish(), doctest::Contains("'count' does not apply"), UserError);
  }
  const json v = json::array();
  CHECK_THROWS_WITH_AS(ParamReader(kToy, v), doctest::Contains("toy: params must be a mapping"),
                       UserError);
}

TEST_CASE("reading a key the kind does not declare, or as another type, is a bug") {
  const json none = json::object();
  ParamReader p(kToy, none);
  CHECK_THROWS_AS(p.number("nope"), std::logic_error);
  CHECK_THROWS_AS(p.raw("nope"), std::logic_error);
  CHECK_THROWS_AS(p.integer("sigma"), std::logic_error);
  CHECK_NOTHROW(p.text("mode"));  // a choice may be read as text
}

TEST_CASE("real kinds: a missing key gets the default, out of range names kind and key") {
  const StageKind& hdr = *find_stage_kind("hdr_merge");
  const json none = json::object();
  ParamReader p(hdr, none);
  CHECK(p.integer("samples") == 3000);  // calibration points of the one response
  CHECK(p.number("saturation") == 254.5 / 255.0);  // exactly the former literal
  CHECK(p.number("darkness") == 0.5 / 255.0);
  const json low = {{"samples", 1}};
  ParamReader q(hdr, low);
  CHECK_THROWS_WITH_AS(q.integer("samples"), "hdr_merge: 'samples' must be in [2, 100000], found 1",
                       UserError);
}
