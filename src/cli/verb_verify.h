#pragma once
// `relight-pipeline verify [--cache DIR]`.
#include <CLI/CLI.hpp>

namespace relight::cli {

/// Adds the `verify` verb: rehash every cache object, evict damaged ones, print a summary.
void add_verify_verb(CLI::App& app, int& exit_code);

}  // namespace relight::cli
