#pragma once
/// `relight-pipeline init`, step 4: the capture manifest text for a grouping, with a comment
/// on every value init found or guessed ("# found: ...", "# guess: ...") and a `TODO` value
/// (which `validate` reports at its line, with the comment) for everything it could not
/// decide. The same decisions also come back as table rows for stdout.
#include <filesystem>
#include <string>
#include <vector>

#include "author/group.h"

namespace relight::author {

/// One row of init's decision table.
struct Decision {
  std::string item;   ///< picture or condition
  std::string group;  ///< condition id (or "light stage")
  std::string what;   ///< "bracket", "probe", "role", "ball", ...
  std::string value;  ///< what was written ("1/60 s", "TODO", ...)
  std::string why;    ///< where it came from
};

/// What init writes.
struct InitResult {
  std::string yaml;
  std::vector<Decision> decisions;
  int todos = 0;  ///< TODO values written
};

/// Options of the writer.
struct InitOptions {
  CaptureKind kind = CaptureKind::office_room;
  std::filesystem::path dir;       ///< the folder of photographs
  std::filesystem::path manifest;  ///< where the manifest goes (paths are written from there)
  bool find_balls = true;          ///< look for the mirror ball of every condition
};

/// The manifest for `g` (see the file comment).
InitResult write_init_manifest(const Grouping& g, const InitOptions& options);

/// `decisions` as an aligned plain-text table (a header line and one line per row).
std::string decision_table(const std::vector<Decision>& decisions);

/// A shutter time as a camera shows it: "1/60", "0.3", "2" (seconds).
std::string shutter_text(double seconds);

}  // namespace relight::author
