#pragma once
/// A capture manifest's YAML as a JSON tree the editor page (edit_page.h) can change and write
/// back as YAML: every scalar keeps its text as written and whether it was plain (so `1/60`,
/// `f/8` and `60` come back as the same YAML values), mappings keep their key order. Also the
/// file's top-level sections by line, so the page rewrites only `conditions:` and `mask_sets:`
/// and keeps every other line (comments included) byte for byte.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace relight::edit {

/// The tree of a YAML document. Encoding (what the page's script reads):
///   plain scalar  -> {"p": "text"}        quoted, literal or folded scalar -> {"q": "text"}
///   null          -> {"n": true}           sequence -> [item, ...]
///   mapping       -> {"m": [[key, value], ...]} (keys are scalars, as above)
/// Throws UserError naming `file` for a document nested deeper than 64 levels (a validated
/// manifest never is) or a non-scalar mapping key.
nlohmann::json yaml_tree(const std::string& text, const std::filesystem::path& file);

/// The manifest's text cut around its top-level `conditions:` and `mask_sets:` sections:
/// a list of {"text": "..."} and {"section": "conditions" | "mask_sets"} entries whose texts,
/// with each section's original lines in place, give back the file. A section runs from its key's
/// line to the line before the next top-level key, less the comment and blank lines just before
/// that key (they stay in the text). A missing `mask_sets` is a section at the end. When the
/// document is not a block mapping with its keys in column 0, the whole file is one section
/// {"section": "*"} (the page writes the whole tree).
nlohmann::json yaml_sections(const std::string& text, const std::filesystem::path& file);

}  // namespace relight::edit
