// The unused-section check (src/plan/stage_use.cpp): every stages.<kind> section a pipeline
// does not use, and every key that is not a user parameter of its kind, is an error at its
// FILE:LINE:COL; planning refuses such a pipeline.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "base/error.h"
#include "manifest/pipeline.h"
#include "plan/plan.h"
#include "plan/stage_use.h"
#include "stages/stage.h"

namespace fs = std::filesystem;
using namespace relight;

namespace {

manifest::PipelineManifest pipeline_of(const std::string& name, const std::string& yaml) {
  const fs::path dir = fs::temp_directory_path() / "relight_plan_stage_use";
  fs::create_directories(dir);
  cv::imwrite((dir / "env.hdr").string(), cv::Mat(8, 16, CV_32FC3, cv::Scalar(1, 1, 1)));
  const fs::path p = dir / (name + ".yaml");
  std::ofstream(p) << yaml;
  return manifest::load_pipeline(p);
}

std::string problems_of(const manifest::PipelineManifest& p) {
  manifest::Problems problems;
  plan::check_stage_use(p, problems);
  return problems.str();
}

}  // namespace

TEST_CASE("a section the pipeline does not use is an error at its line") {
  const auto p = pipeline_of("ff_hdr_office",
                             "pipeline: free_form\n"
                             "stages:\n"
                             "  stack: {}\n"
                             "  lighting_basis: {}\n"
                             "render:\n  envmaps: [env.hdr]\n");
  const std::string s = problems_of(p);
  CHECK(s.find("ff_hdr_office.yaml:4:3: stages.lighting_basis is not used by pipeline "
               "free_form") != std::string::npos);
  CHECK(s.find("stages.stack") == std::string::npos);
}

TEST_CASE("free_form uses hdr_merge, light_stage does not") {
  const std::string stages = "stages:\n  hdr_merge: {}\nrender:\n  envmaps: [env.hdr]\n";
  CHECK(problems_of(pipeline_of("ff_hdr", "pipeline: free_form\n" + stages)).empty());
  CHECK(problems_of(pipeline_of("ls_hdr", "pipeline: light_stage\n" + stages))
            .find("stages.hdr_merge is not used by pipeline light_stage") != std::string::npos);
}

TEST_CASE("every key of a used section is a declared user parameter") {
  // Find a kind the light-stage pipeline uses and one of its non-user params, so the test
  // follows the declarations.
  const stages::StageKind* stack = stages::find_stage_kind("stack");
  REQUIRE(stack != nullptr);
  std::string user_key, planner_only;
  for (const auto& d : stack->params) {
    if (d.user && user_key.empty()) user_key = std::string(d.name);
    if (!d.user && planner_only.empty()) planner_only = std::string(d.name);
  }
  REQUIRE_FALSE(user_key.empty());
  REQUIRE_FALSE(planner_only.empty());
  manifest::PipelineManifest p =
      pipeline_of("ls_keys", "pipeline: light_stage\nstages:\n  stack: {}\nrender:\n  envmaps: [env.hdr]\n");
  // The schema refuses unknown keys already; a key it allows but the kind does not declare
  // as a user parameter is the planner's to refuse.
  p.stages[0].params[user_key] = stages::find_stage_kind("stack")->param(user_key)->default_json;
  p.stages[0].params[planner_only] = 1;
  const std::string s = problems_of(p);
  CHECK(s.find("stages.stack." + planner_only + " is not a parameter of stack") !=
        std::string::npos);
  CHECK(s.find("stages.stack." + user_key + " ") == std::string::npos);
  CHECK_THROWS_AS(plan::require_stage_use(p), UserError);
}

TEST_CASE("every stage kind a pipeline plans a node of is a declared kind") {
  for (const auto& planner : plan::pipeline_planners())
    for (std::string_view k : planner.uses)
      CHECK_MESSAGE(stages::find_stage_kind(k) != nullptr, k);
}
