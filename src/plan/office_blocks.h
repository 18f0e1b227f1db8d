#pragma once
/// Blocks the office-room method shares between its planners (office room, simulated office):
/// each condition's probe as a linear lat-long map, and the overlap and dark-room subtraction
/// of the object images and probes.
#include <optional>
#include <string>
#include <vector>

#include "core/graph.h"
#include "manifest/capture.h"
#include "manifest/pipeline.h"
#include "plan/builder.h"

namespace relight::plan {

/// One condition's images as planned so far.
struct ConditionImages {
  const manifest::Condition* c = nullptr;
  core::InputRef object;
  std::optional<core::InputRef> probe;
};

/// Condition `c`'s probe as a linear lat-long map: <prefix>hdr_probe/<c> (merging its brackets
/// of relative exposures `exposures` / `reference`, unless it is one float picture without a
/// shutter) and <prefix>probe/<c> (unwrapping a mirror ball, stages.probe_unwrap). `pipeline`'s
/// stages.hdr_merge reaches the merge when `hdr_section`.
core::InputRef add_probe(NodeBuilder& b, const std::string& prefix,
                         const manifest::PipelineManifest& pipeline, bool hdr_section,
                         const manifest::CaptureManifest& capture, const manifest::Condition& c,
                         const std::vector<double>& exposures, double reference);

/// Overlap (full - half window, stages.subtract.overlaps) and indirect-light (- the dark
/// room, stages.subtract.indirect) removal of each condition's object image and probe (thesis
/// 5.4.3, 5.4.4): <prefix>sub/<c>/object and <prefix>sub/<c>/probe, after scaling. Updates
/// `conds` to the differences.
void add_subtraction(NodeBuilder& b, const std::string& prefix,
                     const manifest::PipelineManifest& pipeline, const manifest::Condition* dark,
                     std::vector<ConditionImages>& conds);

}  // namespace relight::plan
