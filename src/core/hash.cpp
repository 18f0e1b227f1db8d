#include "core/hash.h"

#include <xxhash.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <vector>

#include "base/error.h"

namespace relight::core {

struct Hasher::State {
  XXH3_state_t* xxh = nullptr;
};

Hasher::Hasher() : state_(std::make_unique<State>()) {
  state_->xxh = XXH3_createState();
  if (state_->xxh == nullptr) throw std::bad_alloc();
  XXH3_128bits_reset(state_->xxh);
}

Hasher::~Hasher() { XXH3_freeState(state_->xxh); }

void Hasher::add_bytes(const void* data, std::size_t size) {
  XXH3_128bits_update(state_->xxh, data, size);
}

void Hasher::add_u64(std::uint64_t value) {
  unsigned char b[8];
  for (int i = 0; i < 8; ++i) b[i] = static_cast<unsigned char>(value >> (8 * i));
  add_bytes(b, sizeof b);
}

void Hasher::add_field(std::string_view text) {
  add_u64(text.size());
  add_bytes(text.data(), text.size());
}

std::string Hasher::hex() const {
  XXH128_hash_t h = XXH3_128bits_digest(state_->xxh);
  char buf[33];
  std::snprintf(buf, sizeof buf, "%016llx%016llx", static_cast<unsigned long long>(h.high64),
                static_cast<unsigned long long>(h.low64));
  return std::string(buf, 32);
}

std::string hash_text(std::string_view text) {
  Hasher h;
  h.add_bytes(text.data(), text.size());
  return h.hex();
}

namespace {

void add_file(Hasher& h, const std::filesystem::path& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) fail("{}: cannot open file: {}", path.string(), std::strerror(errno));
  std::vector<char> buf(1 << 16);
  for (;;) {
    std::size_t n = std::fread(buf.data(), 1, buf.size(), f);
    if (n > 0) h.add_bytes(buf.data(), n);
    if (n < buf.size()) break;
  }
  bool bad = std::ferror(f) != 0;
  std::fclose(f);
  if (bad) fail("{}: read error", path.string());
}

}  // namespace

std::string hash_file(const std::filesystem::path& path) {
  Hasher h;
  add_file(h, path);
  return h.hex();
}

std::string hash_tree(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  std::vector<std::pair<std::string, fs::path>> files;
  fs::recursive_directory_iterator it(dir, ec), end;
  if (ec) fail("{}: cannot read folder: {}", dir.string(), ec.message());
  for (; it != end; it.increment(ec)) {
    if (ec) fail("{}: cannot read folder: {}", dir.string(), ec.message());
    const fs::file_status st = it->symlink_status();
    if (fs::is_directory(st)) continue;
    if (!fs::is_regular_file(st))
      fail("{}: only regular files and folders may be in an output folder", it->path().string());
    files.emplace_back(it->path().lexically_relative(dir).generic_string(), it->path());
  }
  std::sort(files.begin(), files.end());
  Hasher h;
  h.add_field("tree");
  for (const auto& [rel, path] : files) {
    h.add_field(rel);
    h.add_u64(fs::file_size(path));
    add_file(h, path);
  }
  return h.hex();
}

}  // namespace relight::core
