#pragma once
/// String helpers shared by messages across areas.
#include <string>
#include <string_view>
#include <vector>

namespace relight {

/// Levenshtein edit distance.
std::size_t edit_distance(std::string_view a, std::string_view b);

/// " (did you mean 'x'?)"-style hint: returns ", did you mean 'x'?" for the closest candidate
/// within a small edit distance, or "" when none is close.
std::string did_you_mean(std::string_view word, const std::vector<std::string>& candidates);

/// Joins with a separator.
std::string join(const std::vector<std::string>& parts, std::string_view separator);

}  // namespace relight
