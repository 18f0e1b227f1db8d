#pragma once
/// The one table of every stage kind a plan may name: the stages library's kinds
/// (stages::stage_kinds) and synth's `truth` (synth/truth_stage.h). The executor's runner and
/// the planners look kinds up here.
#include <span>
#include <string_view>
#include <vector>

#include "stages/stage.h"

namespace relight::plan {

/// Every kind, stages' first, then synth's.
std::span<const stages::StageKind* const> pipeline_stage_kinds();

/// The kind called `name`, or nullptr.
const stages::StageKind* find_pipeline_stage_kind(std::string_view name);

}  // namespace relight::plan
