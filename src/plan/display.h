#pragma once
/// The display block after relighting: background/<e> (when the capture has an object mask
/// and background.enabled is not false) compositing the relit object over the env map, then
/// frames/<e>, published as frames/<e>.
#include <string>

#include "core/graph.h"
#include "manifest/capture.h"
#include "manifest/pipeline.h"
#include "plan/builder.h"
#include "plan/plan.h"

namespace relight::plan {

/// Adds background/<e> (reading `relit` and `envmap`, the working-resolution env map,
/// linear) and frames/<e> for env map `e` at manifest location `loc`. Records the decision
/// "background" in `plan` when the background is left out. The background gets
/// render.image_scale: the object mask is reduced to the frames' scale as the stack's was.
void add_display_nodes(NodeBuilder& b, Plan& plan, const manifest::PipelineManifest& pipeline,
                       const manifest::CaptureManifest& capture, const std::string& e,
                       const std::string& loc, const core::InputRef& relit,
                       const core::InputRef& envmap);

}  // namespace relight::plan
