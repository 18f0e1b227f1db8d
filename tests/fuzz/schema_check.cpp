// libFuzzer harness of the JSON Schema checker on its own (manifest/decode.h
// check_against_schema): the input is parsed as YAML and checked against the schemas the
// loaders check with it (pipeline, scene; the capture schema uses keywords only editors check),
// reporting and silent; json_from_yaml is run on
// the same tree. Only a YAML syntax error (YAML::Exception) is an expected failure; anything
// else escaping, or the reporting and silent checks disagreeing, is a finding.
#include <yaml-cpp/yaml.h>

#include <string>

#include "fuzz_util.h"
#include "manifest/decode.h"

namespace fz = relight::fuzz;
namespace mf = relight::manifest;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const nlohmann::json schemas[] = {mf::detail::load_schema("pipeline.schema.json"),
                                           mf::detail::load_schema("scene.schema.json")};
  YAML::Node root;
  try {
    root = YAML::Load(std::string(reinterpret_cast<const char*>(data), size));
  } catch (const YAML::Exception&) {
    return 0;
  }
  (void)mf::detail::json_from_yaml(root);
  for (const nlohmann::json& schema : schemas) {
    mf::Problems problems;
    mf::detail::Reader reader("input.yaml", fz::scratch_dir(), problems);
    const bool reported = mf::detail::check_against_schema(reader, root, schema, schema, "", true);
    if (reported != problems.empty())
      fz::invariant_failed("check_against_schema: result and problems disagree");
    mf::Problems none;
    mf::detail::Reader quiet("input.yaml", fz::scratch_dir(), none);
    if (mf::detail::check_against_schema(quiet, root, schema, schema, "", false) != reported)
      fz::invariant_failed("check_against_schema: reporting and silent checks disagree");
    if (!none.empty()) fz::invariant_failed("check_against_schema: silent check reported");
  }
  return 0;
}
