#pragma once
/// Internal to src/manifest: the regular expressions of the JSON Schemas ("pattern"), matched
/// in time linear in the text (a Pike VM: every thread advances one character at a time, no
/// backtracking and no recursion on the text), so a 40,000-character id cannot exhaust the
/// stack the way std::regex's recursive matcher does.
///
/// The subset: literals, `.`, escapes (`\d`, `\w`, `\s` and escaped punctuation), classes
/// `[a-z_.-]` and `[^...]`, groups `(...)` and `(?:...)`, lookaheads `(?!...)` and `(?=...)`,
/// `|`, the quantifiers `?`, `*`, `+`, and the anchors `^`, `$`. Anything else (counted
/// repetition, lazy quantifiers, back references, lookbehind) is refused when the pattern is
/// compiled, with std::logic_error: the schema would be using something this matcher ignores.
#include <memory>
#include <string>
#include <string_view>

namespace relight::manifest::detail {

/// A compiled pattern.
class Pattern {
 public:
  /// Compiles `source` (ECMAScript syntax, the subset above). Throws std::logic_error naming
  /// the pattern and the construct it cannot handle.
  explicit Pattern(const std::string& source);
  ~Pattern();
  Pattern(Pattern&&) noexcept;
  Pattern& operator=(Pattern&&) noexcept;
  Pattern(const Pattern&) = delete;
  Pattern& operator=(const Pattern&) = delete;

  /// True when the pattern matches somewhere in `text` (JSON Schema's "pattern" semantics, as
  /// std::regex_search): anchor with ^ and $ to match the whole text.
  bool search(std::string_view text) const;

  /// The pattern as written.
  const std::string& source() const;

 private:
  struct Program;
  std::unique_ptr<Program> program_;
};

/// The compiled form of `source`, compiled once per distinct pattern (schemas are loaded once
/// and their patterns are few).
const Pattern& cached_pattern(const std::string& source);

}  // namespace relight::manifest::detail
