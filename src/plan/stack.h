#pragma once
/// The stack block of the Voronoi pipelines (light stage, free form): one linearised,
/// channel-planar array of every object image, holding only the object's pixels (a compacted
/// stack plus its pixel list) when the capture has an object mask and the background is
/// composited, which replaces every pixel outside the mask.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/graph.h"
#include "manifest/capture.h"
#include "manifest/pipeline.h"
#include "plan/builder.h"
#include "plan/plan.h"

namespace relight::plan {

/// Whether the stack holds only the object's pixels: when the capture has an object mask and
/// background.enabled is not false. Records the decision "stack_object_pixels_only" in `plan`.
bool decide_compact_stack(Plan& plan, const manifest::PipelineManifest& pipeline,
                          const manifest::CaptureManifest& capture);

/// Node "stack" of `images` with `params` (stages.stack, passed through, under the planner's
/// own), reading the object mask and writing the pixel list when `compact`.
NodeHandle add_stack(NodeBuilder& b, const manifest::PipelineManifest& pipeline,
                     const manifest::CaptureManifest& capture, nlohmann::json params,
                     std::vector<core::InputRef> images, bool compact, std::string loc);

/// The pixel-list ref of a compacted stack for the "pixels" slot of its readers (empty for a
/// full stack, which leaves the slot out).
std::vector<core::InputRef> pixels_of(const NodeHandle& stack);

}  // namespace relight::plan
