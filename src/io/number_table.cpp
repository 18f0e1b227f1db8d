#include "io/number_table.h"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "base/error.h"

namespace relight::io {
namespace {

/// True when the count line's value `declared` (an integer, maybe negative or beyond any
/// size_t) is `n`: compared as doubles, since converting such a value to size_t is undefined.
bool count_is(double declared, std::size_t n) { return declared == static_cast<double>(n); }

}  // namespace

std::vector<NumberLine> number_lines(std::string_view text, const std::string& source) {
  std::vector<NumberLine> out;
  int line_no = 0;
  std::size_t pos = 0;
  // A UTF-8 byte order mark (editors on Windows write one) is not part of the first number.
  if (text.substr(0, 3) == "\xEF\xBB\xBF") pos = 3;
  while (pos <= text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string line(text.substr(pos, end - pos));
    pos = end + 1;
    ++line_no;
    // Every character the number scan skips as white space (\t \r \v \f too) is a separator,
    // so a line of only such characters is blank, not a line without numbers.
    for (char& ch : line)
      if (ch == ',' || std::isspace(static_cast<unsigned char>(ch))) ch = ' ';
    std::size_t first = line.find_first_not_of(' ');
    if (first == std::string::npos || line[first] == '#') {
      if (end == text.size()) break;
      continue;
    }
    NumberLine nl;
    nl.line = line_no;
    std::istringstream in(line);
    std::string token;
    bool all_integer = true;
    while (in >> token) {
      char* stop = nullptr;
      double v = std::strtod(token.c_str(), &stop);
      if (stop == token.c_str() || *stop != '\0' || !std::isfinite(v))
        fail("{}:{}: expected numbers, found '{}'", source, line_no, token);
      if (token.find_first_of(".eE") != std::string::npos) all_integer = false;
      nl.values.push_back(v);
    }
    nl.single_integer = nl.values.size() == 1 && all_integer;
    out.push_back(std::move(nl));
    if (end == text.size()) break;
  }
  if (out.empty()) fail("{}: no lights found (the file is empty)", source);
  return out;
}

std::vector<NumberLine> strip_count(std::vector<NumberLine> lines, const std::string& source,
                                    bool single_values_allowed,
                                    std::optional<std::size_t> expected) {
  if (expected && lines.size() == *expected) return lines;
  if (lines.size() >= 2 && lines.front().single_integer &&
      (!single_values_allowed || lines[1].values.size() != 1 ||
       count_is(lines.front().values[0], lines.size() - 1))) {
    const double declared = lines.front().values[0];
    const int line_no = lines.front().line;
    lines.erase(lines.begin());
    if (!count_is(declared, lines.size()))
      fail("{}:{}: the count line says {} lights, but {} follow", source, line_no, declared,
           lines.size());
  }
  return lines;
}

}  // namespace relight::io
