// WritableArray: an array blob mapped writable and published by rename (image_io.h).
#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "base/error.h"
#include "io/codecs.h"
#include "io/image_io.h"

namespace relight::io {

WritableArray::WritableArray(const std::filesystem::path& path, const ArrayHeader& header)
    : path_(path) {
  const std::string name = path.string();
  detail::check_array_shape(name, header);
  temp_ = path;
  temp_ += ".partial";
  fd_ = ::open(temp_.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) fail("{}: cannot create array file: {}", name, std::strerror(errno));
  map_size_ = kArrayPayloadOffset + static_cast<std::size_t>(header.payload_bytes());
  const std::string head = detail::array_header_bytes(header);
  if (::ftruncate(fd_, static_cast<off_t>(map_size_)) != 0 ||
      ::pwrite(fd_, head.data(), head.size(), 0) != static_cast<ssize_t>(head.size())) {
    const int e = errno;
    ::close(fd_);
    ::unlink(temp_.c_str());
    fail("{}: cannot size array file ({} bytes): {}", name, map_size_, std::strerror(e));
  }
  void* map = ::mmap(nullptr, map_size_, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, 0);
  if (map == MAP_FAILED) {
    const int e = errno;
    ::close(fd_);
    ::unlink(temp_.c_str());
    fail("{}: cannot map array file for writing: {}", name, std::strerror(e));
  }
  map_ = map;
}

WritableArray::~WritableArray() {
  if (map_) ::munmap(map_, map_size_);
  if (fd_ >= 0) {
    ::close(fd_);
    ::unlink(temp_.c_str());
  }
}

void* WritableArray::data() { return static_cast<unsigned char*>(map_) + kArrayPayloadOffset; }

void WritableArray::commit() {
  const std::string name = path_.string();
  // munmap of a shared mapping leaves its bytes in the file (the page cache); flushing them to
  // disk is the cache's business (it fsyncs what it commits when durable).
  ::munmap(map_, map_size_);
  map_ = nullptr;
  ::close(fd_);
  fd_ = -1;
  if (::rename(temp_.c_str(), path_.c_str()) != 0) {
    const int e = errno;
    ::unlink(temp_.c_str());
    fail("{}: cannot move array file into place: {}", name, std::strerror(e));
  }
}

}  // namespace relight::io
