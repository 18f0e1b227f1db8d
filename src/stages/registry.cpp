#include <algorithm>

#include "base/error.h"
#include "stages/stage.h"

namespace relight::stages {

// Each stage file declares its entry point here; the table below is the only list of kinds.
// (declarations: void run_<kind>(const StageIO&);)
void run_hdr_merge(const StageIO&);
void run_colour_scale(const StageIO&);
void run_subtract(const StageIO&);
void run_find_lights(const StageIO&);
void run_lighting_basis(const StageIO&);
void run_optimise(const StageIO&);
void run_probe_unwrap(const StageIO&);
void run_light_directions(const StageIO&);
void run_stack(const StageIO&);
void run_voronoi(const StageIO&);
void run_integrate(const StageIO&);
void run_relight(const StageIO&);
void run_background(const StageIO&);
void run_frames(const StageIO&);
void run_evaluate(const StageIO&);
void run_simulate(const StageIO&);
void run_highlight_direction(const StageIO&);
void run_collect_directions(const StageIO&);

namespace {
// Bump a kind's version whenever its output for the same inputs changes.
constexpr StageKind kKinds[] = {
    {"", 0, nullptr},  // sentinel so the table is never empty; skipped by lookups
    {"hdr_merge", 1, run_hdr_merge},
    {"colour_scale", 1, run_colour_scale},
    {"subtract", 1, run_subtract},
    {"find_lights", 1, run_find_lights},
    {"lighting_basis", 5, run_lighting_basis},
    {"optimise", 3, run_optimise},
    {"probe_unwrap", 1, run_probe_unwrap},
    {"light_directions", 1, run_light_directions},
    {"stack", 1, run_stack},
    {"voronoi", 2, run_voronoi},
    {"integrate", 1, run_integrate},
    {"relight", 2, run_relight},
    {"background", 2, run_background},
    {"frames", 1, run_frames},
    {"evaluate", 2, run_evaluate},
    {"simulate", 1, run_simulate},
    {"highlight_direction", 2, run_highlight_direction},
    {"collect_directions", 1, run_collect_directions},
};
}  // namespace

std::span<const StageKind> stage_kinds() { return {kKinds + 1, std::size(kKinds) - 1}; }

const StageKind* find_stage_kind(std::string_view name) {
  for (const auto& k : stage_kinds())
    if (k.name == name) return &k;
  return nullptr;
}

const std::filesystem::path& StageIO::input(const std::string& name) const {
  auto it = inputs.find(name);
  if (it == inputs.end() || it->second.empty()) fail("stage input '{}' is missing", name);
  if (it->second.size() != 1)
    fail("stage input '{}' holds {} files where one was expected", name, it->second.size());
  return it->second.front();
}

const std::vector<std::filesystem::path>& StageIO::input_list(const std::string& name) const {
  static const std::vector<std::filesystem::path> none;  // immutable empty sentinel
  auto it = inputs.find(name);
  return it == inputs.end() ? none : it->second;
}

}  // namespace relight::stages
