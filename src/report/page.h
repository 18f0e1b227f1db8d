#pragma once
/// report.html: one self-contained page per `run`, written to <out>/report.html after the
/// executor has published the outputs and run.json. Everything is discovered generically from
/// run.json (every node, its state, reason, timing and output objects), the stage graph (which
/// node feeds which, what is published where) and the cache's objects. Artifacts are found by
/// the outputs stage kinds declare (stages::StageKind::output: a name such as "envmap" and the
/// file it stands for), never by file name, so a new pipeline whose stages write the usual
/// kinds of outputs gets a report without any change here:
///   - one section per `frames` node: the working-resolution env map (the nearest upstream
///     `envmap` output) with its Voronoi `cells` or light `masks` drawn over it, the light
///     `directions` as dots, the `weights` of every rotation (heat strip, an inline SVG bar
///     chart and the cells/masks coloured by weight), the contact sheet and the video of the
///     `frames`, and every `metrics` output computed downstream of its relight node (table +
///     per-frame plot);
///   - metrics not tied to one result (leave-one-light-out), the planner's decisions (run.json
///     "decisions" and the "auto" blocks of published JSON files), per-node and per-stage
///     timings with cache hits, the failed and skipped nodes of a failed run, and the list of
///     published outputs.
/// Every image is embedded as a data: URI (PNG, scaled down when large); the video is embedded
/// when it is small enough, else linked relative to the page. A missing or corrupt artefact is
/// shown as a placeholder saying what is missing and why; the page never holds a broken image
/// and no external URL. The report only reads: no cache key or published output changes.
#include <filesystem>
#include <string>

#include "core/graph.h"

namespace relight::report {

/// What the report reads.
struct ReportInputs {
  std::filesystem::path out_dir;       ///< the run's --out folder (holds run.json)
  std::filesystem::path cache_dir;     ///< the run's cache (objects named by run.json)
  const core::Graph* graph = nullptr;  ///< the planned graph (edges, publications); required
};

/// The report's HTML text. Never throws for missing or corrupt artefacts (they become
/// placeholders); a missing run.json gives a page saying so.
std::string render_run_report(const ReportInputs& in);

/// Writes render_run_report(in) to in.out_dir / "report.html" atomically and returns its path.
/// Throws UserError when the file cannot be written.
std::filesystem::path write_run_report(const ReportInputs& in);

/// What `run` calls after the executor: write_run_report when in.out_dir is set; a failure to
/// write the page is a warning on stderr (the run's outputs and exit code stand).
void write_report_or_warn(const ReportInputs& in);

/// The page for a run that stopped before the executor ran (a manifest or planning error, a
/// missing input file, the cache lock): status FAILED, the pipeline and capture as given and
/// the error text.
std::string render_failure_report(const std::string& pipeline, const std::string& capture,
                                  const std::string& error);

/// What `run` does when it stops with an error before writing run.json. Earlier outputs stay
/// intact: an existing out_dir/report.html is left byte for byte as it is (it still shows the
/// previous run) and a note on stderr says so; only when out_dir holds no report.html yet is
/// render_failure_report written there (the folder is created), so the page a user opens says
/// why nothing was made. Returns the note printed (empty when a failure page was written or
/// out_dir is empty). Never throws: a failure to write is a warning on stderr.
std::string report_early_failure(const std::filesystem::path& out_dir, const std::string& pipeline,
                                 const std::string& capture, const std::string& error);

}  // namespace relight::report
