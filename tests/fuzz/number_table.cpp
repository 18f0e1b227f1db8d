// libFuzzer harness of the light-table reader (io/number_table.h): the grammar of light-stage
// directions and intensities files. The input is the file's text; every variant of
// strip_count() is run on what number_lines() accepts. A UserError is the expected answer to
// a bad table; anything else escaping or a sanitizer report is a finding.
#include <cmath>
#include <string>
#include <string_view>

#include "base/error.h"
#include "fuzz_util.h"
#include "io/number_table.h"

namespace io = relight::io;
namespace fz = relight::fuzz;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::vector<io::NumberLine> lines;
  try {
    lines = io::number_lines(text, "table.txt");
  } catch (const relight::UserError&) {
    return 0;
  }
  int previous = 0;
  for (const auto& l : lines) {
    if (l.line <= previous) fz::invariant_failed("number_lines: line numbers not increasing");
    previous = l.line;
    if (l.values.empty()) fz::invariant_failed("number_lines: a line without numbers");
    for (double v : l.values)
      if (!std::isfinite(v)) fz::invariant_failed("number_lines: NaN or Inf returned");
  }
  for (bool singles : {false, true}) {
    for (std::size_t expected : {std::size_t{0}, std::size_t{1}, lines.size(), lines.size() - 1}) {
      try {
        const auto kept = io::strip_count(lines, "table.txt", singles, expected);
        if (kept.size() != lines.size() && kept.size() + 1 != lines.size())
          fz::invariant_failed("strip_count dropped more than the count line");
      } catch (const relight::UserError&) {
      }
    }
    try {
      (void)io::strip_count(lines, "table.txt", singles);
    } catch (const relight::UserError&) {
    }
  }
  return 0;
}
