// Stage `metrics_choice`: a truth evaluation's metrics.json with the lighting-model choice of
// `basis: {kind: auto}` attached, so metrics.json records every candidate's cross-validation
// error beside the relit frames' error against the truth (issue 18 item 3).
//
// Inputs: "metrics" (evaluate's metrics.json), "choice" (the basis stage's choice.json).
// Output "merged": metrics.json = the metrics object plus
//   "basis_choice": {"chosen", "method", "summary", "candidates": [{"name", "error" |
//   "skipped"}, ...]} (copied from choice.json).
#include <nlohmann/json.hpp>

#include "artifacts/basis.h"
#include "base/error.h"
#include "base/files.h"
#include "stages/params.h"
#include "stages/stage.h"

namespace relight::stages {

namespace {
constexpr SlotDecl kInputs[] = {
    {"metrics", Arity::one, ArtifactType::table},
    {"choice", Arity::one, ArtifactType::table},
};
constexpr OutputDecl kOutputs[] = {
    {"merged", "metrics.json", ArtifactType::table},
};

void run(const StageIO& io);
}  // namespace

RELIGHT_STAGE_KIND(metrics_choice) = {"metrics_choice", 1, kInputs, kOutputs, {}, run};

namespace {
void run(const StageIO& io) {
  ParamReader p(relight_stage_kind_metrics_choice, io.params);
  p.finish();
  nlohmann::json metrics = artifacts::read_json_file(io.input("metrics"));
  const nlohmann::json choice = artifacts::read_json_file(io.input("choice"));
  if (!metrics.is_object()) fail("{}: expected a JSON object", io.input("metrics").string());
  if (!choice.is_object() || !choice.contains("candidates") || !choice["candidates"].is_array())
    fail("{}: expected a basis choice with a 'candidates' list", io.input("choice").string());
  nlohmann::json c;
  for (const char* key : {"chosen", "method", "summary", "candidates"})
    if (choice.contains(key)) c[key] = choice[key];
  metrics["basis_choice"] = c;
  write_file_atomic(io.output("metrics.json"), metrics.dump(1));
}
}  // namespace

}  // namespace relight::stages
