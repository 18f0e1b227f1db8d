#include "plan/stage_use.h"

#include <algorithm>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/strings.h"
#include "plan/builder.h"
#include "plan/plan.h"

namespace relight::plan {

void check_stage_use(const manifest::PipelineManifest& pipeline, manifest::Problems& problems) {
  const PipelinePlanner* planner = find_planner(pipeline.kind.value);
  const char* name = manifest::pipeline_kind_name(pipeline.kind.value);
  for (const manifest::StageParams& sp : pipeline.stages) {
    const std::string& kind = sp.kind.value;
    const bool used = planner != nullptr && std::find(planner->uses.begin(), planner->uses.end(),
                                                      kind) != planner->uses.end();
    if (!used) {
      std::vector<std::string> uses;
      if (planner != nullptr)
        for (std::string_view u : planner->uses) uses.emplace_back(u);
      problems.add(sp.kind.loc, fmt::format("stages.{} is not used by pipeline {} (it uses: {})",
                                            kind, name, uses.empty() ? "none" : join(uses, ", ")));
      continue;
    }
    const stages::StageKind& decl = declared_kind(kind, "stages." + kind);
    if (!sp.params.is_object()) continue;
    std::vector<std::string> user;
    for (const stages::ParamDecl& p : decl.params)
      if (p.user) user.emplace_back(p.name);
    for (const auto& [key, value] : sp.params.items()) {
      if (std::find(user.begin(), user.end(), key) != user.end()) continue;
      problems.add(sp.where(key),
                   fmt::format("stages.{}.{} is not a parameter of {} (parameters: {}){}", kind,
                               key, kind, user.empty() ? "none" : join(user, ", "),
                               did_you_mean(key, user)));
    }
  }
}

void require_stage_use(const manifest::PipelineManifest& pipeline) {
  manifest::Problems problems;
  check_stage_use(pipeline, problems);
  if (problems.empty()) return;
  problems.sort();
  throw UserError(problems.str());
}

}  // namespace relight::plan
