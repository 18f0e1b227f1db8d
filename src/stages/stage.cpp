#include "stages/stage.h"

#include <fmt/format.h>

#include "base/error.h"

namespace relight::stages {

namespace {
template <class Decl>
const Decl* find_named(std::span<const Decl> decls, std::string_view name) {
  for (const Decl& d : decls)
    if (d.name == name) return &d;
  return nullptr;
}
}  // namespace

// The table of kinds (stage_kinds, find_stage_kind) is generated: cmake/stage_table.cmake.

const SlotDecl* StageKind::slot(std::string_view n) const { return find_named(inputs, n); }
const OutputDecl* StageKind::output(std::string_view n) const { return find_named(outputs, n); }
const ParamDecl* StageKind::param(std::string_view n) const { return find_named(params, n); }

std::string OutputDecl::file_of(int k) const {
  if (!indexed) return std::string(file);
  return fmt::format(fmt::runtime(file), k);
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
