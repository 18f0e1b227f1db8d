#pragma once
/// Which `stages.<kind>` sections a pipeline reads. Each pipeline kind declares the stage kinds
/// whose sections it uses (PipelinePlanner::uses, plan.cpp); a section of another kind, or a
/// key that is not a user parameter of its kind's declaration (stages/stage.h), would be
/// dropped without a word, so it is an error at its FILE:LINE:COL, found by `validate` and by
/// every verb that plans.
#include "manifest/located.h"
#include "manifest/pipeline.h"

namespace relight::plan {

/// Adds to `problems` "stages.<kind> is not used by pipeline <pipeline>" at the section's key
/// for every section `pipeline` does not use, and "stages.<kind>.<key> is not a parameter of
/// <kind> (parameters: ...)" at the key for every key of a used section that is not a declared
/// user parameter of the kind.
void check_stage_use(const manifest::PipelineManifest& pipeline, manifest::Problems& problems);

/// check_stage_use, throwing UserError listing every problem when there is any.
void require_stage_use(const manifest::PipelineManifest& pipeline);

}  // namespace relight::plan
