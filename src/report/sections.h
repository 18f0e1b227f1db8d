#pragma once
/// The sections of the run report's page (page.cpp puts them together), each HTML text made
/// from a run's results; none throws for a missing or corrupt artifact.
#include <cstddef>
#include <set>
#include <string>

#include "report/run_results.h"

namespace relight::report {

/// Title, status line (ok, no work, FAILED) and the run summary table (run_sections.cpp).
std::string header(const RunResults& run);
/// The failed and skipped nodes with their causes; empty when there are none.
std::string failures(const RunResults& run);
/// run.json's planner decisions (choice, value, reason).
std::string decisions(const RunResults& run);
/// Per-stage-kind and per-node timings with cache hits, and a bar chart of seconds per kind.
std::string timings(const RunResults& run);
/// Every publication with its state, and thumbnails of published images (at most 16).
std::string outputs_list(const RunResults& run);

/// The HDR section (hdr_section.cpp): the capture's calibrated response and every hdr_merge
/// node's response, bracket shifts and ghosted fraction; empty when no node merges brackets.
std::string hdr_section(const RunResults& run);

/// The free-form section (free_form_section.cpp): from each collect_directions node's
/// highlights.json, the pictures used, skipped (on_uncertain: skip, with the reason) and merged
/// (one light direction), and where the field of view came from; empty without such a node.
std::string free_form_section(const RunResults& run);

/// The section of frames node number `frames_index` (result_section.cpp): how it was made, the
/// basis and weights figures, the frames (contact sheet, video), the metrics computed
/// downstream of its relight node (their ids are added to `shown_metrics`) and the "auto"
/// choices in the published JSON of its upstream nodes.
std::string result_section(const RunResults& run, std::size_t frames_index,
                           std::set<std::string>& shown_metrics);

/// The `basis` nodes' model choice: every candidate's cross-validation error (basis_choice.cpp);
/// empty when the run has no such node.
std::string basis_choice(const RunResults& run);

/// Node `node_id`'s metrics.json as tables and plots, under a heading; `sec` prefixes ids.
std::string metrics_block(const RunResults& run, const std::string& sec,
                          const std::string& node_id);

}  // namespace relight::report
