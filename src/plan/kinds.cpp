#include "plan/kinds.h"

#include "synth/truth_stage.h"

namespace relight::plan {

std::span<const stages::StageKind* const> pipeline_stage_kinds() {
  static const std::vector<const stages::StageKind*> all = [] {
    std::vector<const stages::StageKind*> v;
    for (const auto& k : stages::stage_kinds()) v.push_back(&k);
    v.push_back(&synth::truth_stage_kind());
    return v;
  }();
  return all;
}

const stages::StageKind* find_pipeline_stage_kind(std::string_view name) {
  for (const stages::StageKind* k : pipeline_stage_kinds())
    if (k->name == name) return k;
  return nullptr;
}

}  // namespace relight::plan
