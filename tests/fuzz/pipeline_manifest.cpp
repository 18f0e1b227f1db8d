// libFuzzer harness of the pipeline-manifest loader (manifest/pipeline.h) with its schema
// check and `--set` overrides. The input is a pipeline manifest's YAML text, optionally
// followed by a line "#--set" and then one override ("key.path=value") per line, as given to
// --set. The manifest is written to manifest_sandbox.h's folder and checked with
// check_pipeline() (which never throws for a user error: anything escaping is a finding), then
// validate_manifest() (kind detection), which must agree.
#include <string>
#include <string_view>
#include <vector>

#include "base/error.h"
#include "manifest/pipeline.h"
#include "manifest/validate.h"
#include "manifest_sandbox.h"

namespace fz = relight::fuzz;
namespace mf = relight::manifest;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path file = fz::manifest_dir() / "pipeline.yaml";
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  constexpr std::string_view kSeparator = "\n#--set\n";
  const std::size_t split = text.find(kSeparator);
  const std::string_view yaml = text.substr(0, split);
  std::vector<std::string> overrides;
  if (split != std::string_view::npos) {
    std::string_view rest = text.substr(split + kSeparator.size());
    while (!rest.empty() && overrides.size() < 16) {
      const std::size_t end = rest.find('\n');
      overrides.emplace_back(rest.substr(0, end));
      rest = end == std::string_view::npos ? std::string_view{} : rest.substr(end + 1);
    }
  }
  fz::write_bytes(file, reinterpret_cast<const std::uint8_t*>(yaml.data()), yaml.size());

  mf::Problems problems;
  const bool valid = mf::check_pipeline(file, problems, overrides).has_value();
  if (valid != problems.empty())
    fz::invariant_failed("check_pipeline: a manifest with problems returned, or none without");
  (void)problems.str();
  mf::Problems again;
  const mf::ManifestKind kind = mf::validate_manifest(file, again, overrides);
  if (valid && (kind != mf::ManifestKind::pipeline || !again.empty()))
    fz::invariant_failed("validate_manifest refuses a pipeline check_pipeline accepts");
  return 0;
}
