#include "base/files.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <random>

#include "base/error.h"

namespace relight {

std::vector<std::uint8_t> read_file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) fail("{}: cannot open file: {}", path.string(), std::strerror(errno));
  const std::streamoff size = in.tellg();
  if (size < 0) fail("{}: cannot read file (not a regular file?)", path.string());
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
  in.seekg(0);
  if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), size))
    fail("{}: read error", path.string());
  return bytes;
}

std::string read_file_text(const std::filesystem::path& path) {
  auto bytes = read_file_bytes(path);
  return std::string(bytes.begin(), bytes.end());
}

std::filesystem::path temporary_path_beside(const std::filesystem::path& path) {
  // 64 random bits per call (no shared counter): two writers never pick the same name.
  std::random_device rd;
  const unsigned long long bits = (static_cast<unsigned long long>(rd()) << 32) ^ rd();
  auto name = path.filename().string() + ".tmp." + std::to_string(::getpid()) + "." +
              fmt::format("{:016x}", bits);
  return path.parent_path() / name;
}

namespace {

/// Writes all of `bytes` to `fd` (retrying short writes and EINTR); 0, or the errno that
/// stopped it.
int write_all(int fd, std::string_view bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    done += static_cast<std::size_t>(n);
  }
  return 0;
}

}  // namespace

bool is_temporary_name(const std::string& name) { return name.find(".tmp.") != std::string::npos; }

void write_file_plain(const std::filesystem::path& path, std::string_view bytes) {
  int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail("{}: cannot create file: {}", path.string(), std::strerror(errno));
  if (const int e = write_all(fd, bytes); e != 0) {
    ::close(fd);
    fail("{}: write failed: {}", path.string(), std::strerror(e));
  }
  if (::close(fd) != 0) fail("{}: close failed: {}", path.string(), std::strerror(errno));
}

void write_file_atomic(const std::filesystem::path& path, std::string_view bytes) {
  std::error_code ec;
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
  const auto tmp = temporary_path_beside(path);
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail("{}: cannot create file: {}", tmp.string(), std::strerror(errno));
  if (const int e = write_all(fd, bytes); e != 0) {
    ::close(fd);
    std::filesystem::remove(tmp, ec);
    fail("{}: write failed: {}", path.string(), std::strerror(e));
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    std::filesystem::remove(tmp, ec);
    fail("{}: flush failed: {}", path.string(), std::strerror(errno));
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    fail("{}: cannot rename temporary file into place: {}", path.string(), ec.message());
  }
}

}  // namespace relight
