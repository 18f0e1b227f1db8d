#pragma once
/// Internal to src/manifest: a YAML reader that records every problem (with its location and
/// field path) instead of stopping at the first, and classifies scalars so that `id: 123` is
/// a number, not a string, for the C++ checks exactly as for the JSON Schema. Numbers follow
/// YAML 1.2's core schema (what the editors' YAML language server reads): `1e-3`, `1e1`,
/// `.5`, `0x1F`, `0o17`, `.inf`, `.nan`; `1_000` and `0b1` are strings there. Booleans also
/// accept YAML 1.1's yes/no/on/off, as before.
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "manifest/located.h"

namespace relight::manifest::detail {

/// The JSON type a YAML node resolves to.
enum class YType { null, boolean, integer, number, string, sequence, mapping };

/// The type of `node` under the resolution above (plain scalars only; quoted or !!str-tagged
/// scalars are strings).
YType ytype(const YAML::Node& node);

/// "a mapping", "a list", "nothing", or the scalar quoted: 'abc' (what messages call "found").
std::string describe(const YAML::Node& node);

/// "parent.key" (or "key" at the top level).
std::string field_key(const std::string& parent, const std::string& key);
/// "parent[i]".
std::string field_index(const std::string& parent, std::size_t index);

/// The numeric value of a scalar that ytype() classes as integer or number (+-inf, nan
/// included).
double scalar_number(const YAML::Node& node);

/// The JSON value of a YAML tree under the same resolution rules as ytype().
nlohmann::json json_from_yaml(const YAML::Node& node);

/// Caps on a manifest's YAML tree (checked right after parsing, before anything walks it
/// recursively): nesting depth, entries of one list or mapping, and values in all. Real
/// manifests nest 6 levels and hold a few hundred values.
inline constexpr std::size_t kMaxYamlDepth = 64;
inline constexpr std::size_t kMaxYamlEntries = 100000;
inline constexpr std::size_t kMaxYamlNodes = 400000;

/// Why the tree under `root` exceeds a cap above (and where, in `where`), or nullopt.
std::optional<std::string> tree_problem(const YAML::Node& root, Loc& where);

/// Loads a YAML file; on failure (not a regular file, larger than io::kMaxManifestBytes,
/// unreadable, syntax error, a cap above) adds a problem with the location and returns nullopt.
std::optional<YAML::Node> load_yaml_file(const std::filesystem::path& path, Problems& problems);

/// Parses YAML text (of `source`, for locations) with the checks of load_yaml_file().
std::optional<YAML::Node> parse_yaml_text(const std::string& text, const std::string& source,
                                          Problems& problems);

/// Reads values out of one manifest's YAML tree into Located values, adding a problem for
/// each value that is missing, of the wrong type or out of range.
class Reader {
 public:
  /// `file` is the manifest path as given (for locations), `folder` resolves relative paths.
  Reader(std::string file, std::filesystem::path folder, Problems& problems);

  /// Marks `node` and everything under it as coming from `--set text` (for locations).
  void mark_override(const YAML::Node& node, const std::string& text);

  /// Where `node` was written (1-based line and column).
  Loc loc(const YAML::Node& node) const;
  /// Adds "field: message" at `node`.
  void problem(const YAML::Node& node, const std::string& field, const std::string& message);
  /// Adds "field: message" at `loc`.
  void problem(const Loc& loc, const std::string& field, const std::string& message);

  /// True when `node` is a mapping; else adds "expected a mapping (what), found ...".
  bool mapping(const YAML::Node& node, const std::string& field, const std::string& what);
  /// True when `node` is a list with at least `min_items` entries; else adds a problem.
  bool sequence(const YAML::Node& node, const std::string& field, const std::string& what,
                std::size_t min_items = 1);
  /// Checks the keys of a mapping: every key must be in `allowed` (else "unknown key 'x', did
  /// you mean 'y'?"), every key of `required` must be present, no key may repeat.
  void keys(const YAML::Node& map, const std::string& field,
            const std::vector<std::string>& allowed, const std::vector<std::string>& required);

  /// A string scalar (non-empty when `non_empty`).
  std::optional<Located<std::string>> string(const YAML::Node& node, const std::string& field,
                                             bool non_empty = true);
  /// A string matching [A-Za-z0-9_.-]+ (condition ids, mask set names).
  std::optional<Located<std::string>> identifier(const YAML::Node& node, const std::string& field);
  /// A finite number in the range lo..hi (exclusive ends when the flags say so).
  std::optional<Located<double>> number(const YAML::Node& node, const std::string& field, double lo,
                                        double hi, bool lo_exclusive = false,
                                        bool hi_exclusive = false);
  /// An integer in [lo, hi] (an integral float like 3.0 is accepted, as JSON Schema does).
  std::optional<Located<long long>> integer(const YAML::Node& node, const std::string& field,
                                            long long lo, long long hi);
  /// true or false.
  std::optional<Located<bool>> boolean(const YAML::Node& node, const std::string& field);
  /// One of `names` (returns its index).
  std::optional<Located<std::size_t>> choice(const YAML::Node& node, const std::string& field,
                                             const std::vector<std::string>& names);
  /// A non-empty path string, resolved from the manifest's folder and normalised.
  std::optional<Located<std::filesystem::path>> path(const YAML::Node& node,
                                                     const std::string& field);

  /// The manifest's path as given.
  const std::string& file() const { return file_; }
  /// Problems recorded so far.
  Problems& problems() { return problems_; }

 private:
  std::string file_;
  std::filesystem::path folder_;
  Problems& problems_;
  std::vector<std::pair<YAML::Node, std::string>> overrides_;
};

/// Checks `node` against a JSON Schema (draft 2020-12) fragment `schema` of the document
/// `root` (for local "$ref"s), adding "field: ..." problems to `reader` when `report` is set.
/// Returns true when the node is valid. Supports the keywords the project's schemas use:
/// $ref, type, enum, const, minimum, maximum, exclusiveMinimum, exclusiveMaximum, minLength,
/// pattern, minItems, maxItems, items, prefixItems, properties, required,
/// additionalProperties, minProperties, oneOf, anyOf, allOf, not (title, description,
/// $schema, $id, $defs and default are annotations). Throws std::logic_error for any other
/// keyword, so the schema cannot silently use something this checker ignores.
bool check_against_schema(Reader& reader, const YAML::Node& node, const nlohmann::json& schema,
                          const nlohmann::json& root, const std::string& field, bool report);

/// Reads schemas/<name> from the folder named by the environment variable RELIGHT_SCHEMA_DIR,
/// or else the source tree's schemas/ folder. Throws std::runtime_error (an internal error:
/// the installation is broken) when it cannot be read or parsed.
nlohmann::json load_schema(const std::string& name);

}  // namespace relight::manifest::detail
