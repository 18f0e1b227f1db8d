#include "io/input_file.h"

#include <fmt/format.h>
#include <sys/resource.h>
#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "base/error.h"

namespace relight::io {

std::optional<std::string> input_file_problem(const std::filesystem::path& path,
                                              const std::string& what) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    int err = errno;
    if (err == ELOOP) return "is a loop of symbolic links (or a chain of more than 40)";
    if (err == ENOENT) {
      struct stat link {};
      if (::lstat(path.c_str(), &link) == 0 && S_ISLNK(link.st_mode))
        return "is a symbolic link to a file that does not exist";
      return "no such file";
    }
    if (err == ENOTDIR) return "no such file (a part of the path is not a folder)";
    return fmt::format("cannot be read: {}", std::strerror(err));
  }
  if (S_ISREG(st.st_mode)) return std::nullopt;
  if (S_ISDIR(st.st_mode)) return fmt::format("is a folder, expected {}", what);
  if (S_ISFIFO(st.st_mode)) return fmt::format("is a FIFO (named pipe), expected {}", what);
  if (S_ISSOCK(st.st_mode)) return fmt::format("is a socket, expected {}", what);
  if (S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode))
    return fmt::format("is a device, expected {}", what);
  return fmt::format("is not a regular file, expected {}", what);
}

void require_input_file(const std::filesystem::path& path, const std::string& what,
                        std::uintmax_t max_bytes) {
  if (auto problem = input_file_problem(path, what)) fail("{}: {}", path.string(), *problem);
  std::error_code ec;
  std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (!ec && size > max_bytes)
    fail("{}: is {} bytes, more than the limit of {} ({}) for {}", path.string(), size, max_bytes,
         bytes_text(static_cast<double>(max_bytes)), what);
}

std::optional<std::uint64_t> available_memory_bytes() {
  std::optional<std::uint64_t> out;
  std::ifstream in("/proc/meminfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("MemAvailable:", 0) != 0) continue;
    std::istringstream s(line.substr(13));
    std::uint64_t kib = 0;
    if (s >> kib) out = kib * 1024;
  }
  // A limit on the address space (ulimit -v) caps what can be allocated too.
  struct rlimit lim {};
  if (::getrlimit(RLIMIT_AS, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY) {
    auto as = static_cast<std::uint64_t>(lim.rlim_cur);
    if (!out || as < *out) out = as;
  }
  return out;
}

std::string bytes_text(double bytes) {
  const char* units[] = {"bytes", "KiB", "MiB", "GiB", "TiB", "PiB"};
  int u = 0;
  while (bytes >= 1024 && u < 5) {
    bytes /= 1024;
    ++u;
  }
  return u == 0 ? fmt::format("{:.0f} bytes", bytes) : fmt::format("{:.1f} {}", bytes, units[u]);
}

}  // namespace relight::io
