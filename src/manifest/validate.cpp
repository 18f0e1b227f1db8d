#include "manifest/validate.h"

#include "manifest/capture.h"
#include "manifest/decode.h"
#include "manifest/pipeline.h"

namespace relight::manifest {

namespace detail {
std::optional<CaptureManifest> check_capture_node(const YAML::Node& root,
                                                  const std::filesystem::path& path,
                                                  Problems& problems);
std::optional<PipelineManifest> check_pipeline_node(YAML::Node root,
                                                    const std::filesystem::path& path,
                                                    Problems& problems,
                                                    const std::vector<std::string>& overrides);
}  // namespace detail

ManifestKind validate_manifest(const std::filesystem::path& path, Problems& problems,
                               const std::vector<std::string>& overrides) {
  Problems found;
  ManifestKind kind = ManifestKind::unknown;
  if (auto root = detail::load_yaml_file(path, found)) {
    bool capture = root->IsMap() && (*root)["capture"].IsDefined();
    bool pipeline = root->IsMap() && (*root)["pipeline"].IsDefined();
    if (capture && pipeline) {
      found.add({path.string(), 1, 1},
                "expected one top-level key 'capture:' (a capture manifest) or 'pipeline:' (a "
                "pipeline manifest), found both");
    } else if (capture) {
      kind = ManifestKind::capture;
      detail::check_capture_node(*root, path, found);
    } else if (pipeline) {
      kind = ManifestKind::pipeline;
      detail::check_pipeline_node(*root, path, found, overrides);
    } else {
      Loc loc{path.string(), 1, 1};
      if (root->IsDefined() && !root->Mark().is_null())
        loc = Loc{path.string(), root->Mark().line + 1, root->Mark().column + 1};
      found.add(loc,
                "expected a capture manifest (top-level key 'capture:') or a pipeline manifest "
                "(top-level key 'pipeline:'), found neither");
    }
  }
  found.sort();
  problems.items.insert(problems.items.end(), found.items.begin(), found.items.end());
  problems.warnings.insert(problems.warnings.end(), found.warnings.begin(), found.warnings.end());
  return kind;
}

}  // namespace relight::manifest
