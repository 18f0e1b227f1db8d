#pragma once
/// `--set key.path=value` overrides, applied to a manifest's YAML tree before decoding, so an
/// overridden value is checked exactly like one written in the file.
#include <yaml-cpp/yaml.h>

#include <string>
#include <utility>

namespace relight::manifest {

/// Splits "key.path=value" at the first '='. Throws UserError (naming the text) when there is
/// no '=' or the key is empty.
std::pair<std::string, std::string> split_override(const std::string& text);

/// Sets the value at `key_path` (dot-separated keys; a number addresses a list entry, e.g.
/// "render.envmaps.0") to `value` parsed as YAML ("360" a number, "[0, 90]" a list, "x" a
/// string). Every key but the last must exist; the last may be new in an existing mapping
/// (the decoder then checks it like any key). Returns the new value's node. Throws UserError
/// for a key that does not exist (with "did you mean 'x'?"), a path through a value that is
/// not a mapping or list, a bad list index, or a value that is not valid YAML.
YAML::Node apply_override(YAML::Node& root, const std::string& key_path, const std::string& value);

}  // namespace relight::manifest
