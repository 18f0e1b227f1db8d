#pragma once
/// Light-stage text tables (directions and intensities files): the one grammar both the
/// manifest check (`validate`) and the light_directions stage read, so a file one accepts the
/// other accepts too. One light per line, numbers separated by spaces, tabs or commas; blank
/// lines and lines starting with '#' are skipped; CRLF line ends are fine; an optional first
/// line holding a single integer is the count of the lines that follow.
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace relight::io {

/// One non-comment, non-blank line of a table: its 1-based line number and its numbers.
struct NumberLine {
  int line = 0;
  std::vector<double> values;
  bool single_integer = false;  ///< one value written without '.', 'e' or 'E'
};

/// Every line of `text` that holds numbers. Throws UserError "SOURCE:LINE: expected numbers,
/// found 'x'" for a word that is not a finite number, and "SOURCE: no lights found (the file is
/// empty)" when no line holds numbers.
std::vector<NumberLine> number_lines(std::string_view text, const std::string& source);

/// Drops a leading count line (a single integer) when the table has one, and checks that it
/// matches the number of lines after it (UserError "SOURCE:LINE: the count line says N lights,
/// but M follow"). With `single_values_allowed` (intensities: one grey value per line) a first
/// line that is a single integer is a count only when it equals the number of lines after it or
/// the next line is not a single value. When the number of lights is known (`expected`, e.g.
/// from the images) and the table has exactly that many lines, it has no count line: so
/// "1 / 0.5 0.5 0.6" is two intensities (grey 1, then RGB) for a two-light capture.
std::vector<NumberLine> strip_count(std::vector<NumberLine> lines, const std::string& source,
                                    bool single_values_allowed,
                                    std::optional<std::size_t> expected = std::nullopt);

}  // namespace relight::io
