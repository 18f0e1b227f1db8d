#pragma once
/// The display block after the weights: background/<e> (when the capture has an object mask
/// and background.enabled is not false: the background pinhole's env-map taps, keyed by the
/// env map and the camera only, so every capture with that camera shares it) and frames/<e>
/// (relighting, background and encoding in one pass, published as frames/<e>). The
/// object-only relit frames (relight/<e>, float EXR) are made only when something reads them
/// (object_frames_wanted).
#include <string>
#include <vector>

#include "core/graph.h"
#include "manifest/capture.h"
#include "manifest/pipeline.h"
#include "plan/builder.h"
#include "plan/plan.h"

namespace relight::plan {

/// Adds background/<e> (reading `envmap`, the working-resolution env map, linear) and
/// frames/<e> for env map `e` at manifest location `loc`; `relight` holds the relighting's
/// slots (stack, pixels, weights, angles). Records the decision "background" in `plan` when the
/// background is left out. The frame size the background is made for is read from the object
/// mask's header at render.image_scale (the frames' size).
void add_display_nodes(NodeBuilder& b, Plan& plan, const manifest::PipelineManifest& pipeline,
                       const manifest::CaptureManifest& capture, const std::string& e,
                       const std::string& loc, const std::vector<Slot>& relight,
                       const core::InputRef& envmap);

/// True when the plan needs the object-only relit frames relight/<e>: the capture has ground
/// truth (evaluate/truth compares them), the pipeline is a simulated office room (office vs
/// dense, frame by frame) or the pipeline sets relight.object_frames.
bool object_frames_wanted(const manifest::PipelineManifest& pipeline,
                          const manifest::CaptureManifest& capture);

}  // namespace relight::plan
