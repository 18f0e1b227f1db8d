#pragma once
/// Error types shared by every area. A `UserError` is something the user can fix (a bad
/// manifest, a missing or corrupt file, an impossible value): the CLI prints its message and
/// exits 1. Anything else that escapes is an internal error: exit 2.
#include <stdexcept>
#include <string>

#include <fmt/format.h>

namespace relight {

/// A problem caused by the user's input. The message names the file (and field or line when
/// known), what was expected and what was found.
class UserError : public std::runtime_error {
 public:
  explicit UserError(const std::string& message) : std::runtime_error(message) {}
};

/// Throws UserError with a fmt-formatted message.
template <typename... Args>
[[noreturn]] void fail(fmt::format_string<Args...> format, Args&&... args) {
  throw UserError(fmt::format(format, std::forward<Args>(args)...));
}

}  // namespace relight
