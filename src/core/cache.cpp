#include "core/cache.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <random>
#include <set>
#include <thread>

#include "base/error.h"
#include "base/files.h"
#include "core/executor.h"
#include "core/hash.h"

namespace relight::core {

namespace fs = std::filesystem;

namespace {

constexpr std::string_view kTag =
    "Signature: 8a477f597d28d172789f06886806bc55\n"
    "# This folder is a relight-pipeline cache (see relight-pipeline clean).\n";

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

void make_read_only(const fs::path& path, bool is_dir) {
  std::error_code ec;
  if (!is_dir) {
    fs::permissions(path, fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read,
                    ec);
    return;
  }
  for (auto it = fs::recursive_directory_iterator(path, ec); !ec && it != fs::end(it);
       it.increment(ec))
    if (it->is_regular_file(ec)) make_read_only(it->path(), false);
}

void sync_tree(const fs::path& path, bool is_dir) {
  if (!is_dir) {
    sync_path(path);
    return;
  }
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(path, ec); !ec && it != fs::end(it);
       it.increment(ec))
    sync_path(it->path());
  sync_path(path);
}

}  // namespace

bool stat_file(const fs::path& path, std::uint64_t& size, std::int64_t& mtime_ns) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return false;
  size = static_cast<std::uint64_t>(st.st_size);
  mtime_ns = static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1000000000LL + st.st_mtim.tv_nsec;
  return true;
}

void sync_path(const fs::path& path) {
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fsync(fd);
  ::close(fd);
}

std::string id_record_name(const std::string& id) { return hash_text(id) + ".json"; }

Cache::Cache(fs::path dir, FaultInjector* faults, bool durable)
    : dir_(std::move(dir)), faults_(faults), durable_(durable) {}

void Cache::sync_objects() {
  if (durable_) sync_path(dir_ / "objects");
}

Cache::~Cache() {
  if (lock_fd_ >= 0) ::close(lock_fd_);  // closing releases the flock
}

bool Cache::exists() const {
  std::error_code ec;
  return fs::is_regular_file(dir_ / "CACHEDIR.TAG", ec);
}

namespace {

/// True when every entry of folder `dir` is one that Cache::create() makes (another run may be
/// creating the cache right now: it makes the folder, then CACHEDIR.TAG, then the rest).
bool only_cache_layout(const fs::path& dir) {
  static const std::set<std::string> layout = {"objects", "nodes",          "ids", "tmp",
                                               "lock",    "stat-cache.json"};
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (layout.count(name) == 0 && name.rfind("CACHEDIR.TAG", 0) != 0) return false;
  }
  return !ec;
}

}  // namespace

void Cache::create() {
  std::error_code ec;
  if (fs::exists(dir_, ec) && !exists()) {
    if (!fs::is_directory(dir_, ec))
      fail("{}: the cache path exists and is not a folder", dir_.string());
    if (!fs::is_empty(dir_, ec) && !only_cache_layout(dir_))
      fail(
          "{}: folder is not empty and is not a relight cache (no CACHEDIR.TAG); choose another "
          "--cache folder",
          dir_.string());
  }
  fs::create_directories(dir_, ec);
  if (ec) fail("{}: cannot create the cache folder: {}", dir_.string(), ec.message());
  // The tag first, so a run starting meanwhile sees a cache. Its temporary file may be wiped by
  // a run that already holds the lock (debris to it): then try again, unless the tag is there.
  for (int attempt = 0; !exists(); ++attempt) {
    try {
      write_file_atomic(dir_ / "CACHEDIR.TAG", kTag);
    } catch (const UserError&) {
      if (attempt >= 20 && !exists()) throw;
    }
  }
  for (const char* sub : {"objects", "nodes", "ids", "tmp"}) {
    fs::create_directories(dir_ / sub, ec);
    if (ec) fail("{}: cannot create cache folder: {}", (dir_ / sub).string(), ec.message());
  }
}

void Cache::lock(double timeout_seconds, std::FILE* status, bool shared) {
  const fs::path path = dir_ / "lock";
  lock_fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd_ < 0) fail("{}: cannot open the cache lock: {}", path.string(), std::strerror(errno));
  const auto start = std::chrono::steady_clock::now();
  bool told = false;
  for (;;) {
    if (::flock(lock_fd_, (shared ? LOCK_SH : LOCK_EX) | LOCK_NB) == 0) break;
    if (errno != EWOULDBLOCK && errno != EINTR)
      fail("{}: cannot lock the cache: {}", path.string(), std::strerror(errno));
    std::string holder = "another process";
    {
      char buf[32] = {};
      ssize_t n = ::pread(lock_fd_, buf, sizeof buf - 1, 0);
      if (n > 0) {
        std::string pid(buf, static_cast<std::size_t>(n));
        while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
        if (!pid.empty()) holder = "pid " + pid;
      }
    }
    const double waited =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (waited >= timeout_seconds)
      fail("{}: the cache is locked by another run ({}); gave up after {:.0f} s (--lock-timeout)",
           path.string(), holder, waited);
    if (!told && status != nullptr) {
      std::fprintf(status, "waiting for the cache lock %s (held by %s)...\n", path.c_str(),
                   holder.c_str());
      std::fflush(status);
      told = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));  // a waiting run starts soon
  }
  // Shared holders are many: they clear the pid so a waiting whole run says "another process".
  if (shared) {
    (void)::ftruncate(lock_fd_, 0);
    return;
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(lock_fd_, 0) == 0) (void)::pwrite(lock_fd_, pid.data(), pid.size(), 0);
}

bool Cache::open_existing(double lock_timeout_seconds, std::string_view done) {
  std::error_code ec;
  if (!fs::exists(dir_, ec)) return false;
  if (!exists())
    fail("{}: not a relight cache (no CACHEDIR.TAG); nothing was {}", dir_.string(), done);
  lock(lock_timeout_seconds, stdout);
  wipe_debris();
  return true;
}

void Cache::wipe_debris() {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir_ / "tmp", ec)) fs::remove_all(e.path(), ec);
  for (const char* sub : {"nodes", "ids", "objects", "."}) {
    for (const auto& e : fs::directory_iterator(dir_ / sub, ec)) {
      if (is_temporary_name(e.path().filename().string())) fs::remove_all(e.path(), ec);
    }
  }
}

namespace {

/// The "files" object of the stat cache file at `path` (empty when missing or unreadable).
nlohmann::json read_stat_files(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return nlohmann::json::object();
  try {
    auto j = nlohmann::json::parse(read_file_text(path));
    if (j.at("files").is_object()) return j.at("files");
  } catch (const std::exception&) {
  }
  return nlohmann::json::object();  // an unreadable stat cache only costs rehashing
}

}  // namespace

std::map<std::string, Cache::StatEntry> Cache::read_stat_cache() const {
  std::map<std::string, StatEntry> entries;
  const nlohmann::json files = read_stat_files(dir_ / "stat-cache.json");
  try {
    for (const auto& [path, e] : files.items())
      entries[path] = {e.at("size").get<std::uint64_t>(), e.at("mtime_ns").get<std::int64_t>(),
                       e.at("hash").get<std::string>()};
  } catch (const std::exception&) {
    entries.clear();
  }
  return entries;
}

void Cache::load_stat_cache() {
  auto entries = read_stat_cache();
  std::lock_guard<std::mutex> guard(mutex_);
  stat_ = std::move(entries);
}

void Cache::save_stat_cache(bool merge) {
  nlohmann::json files = nlohmann::json::object();
  const std::int64_t limit = now_ns() - 1000000000LL;
  if (merge) {
    auto saved = read_stat_cache();
    std::lock_guard<std::mutex> guard(mutex_);
    for (auto& [path, e] : saved) stat_.try_emplace(path, std::move(e));
  }
  {
    std::lock_guard<std::mutex> guard(mutex_);
    for (const auto& [path, e] : stat_)
      if (e.mtime_ns < limit)
        files[path] = {{"size", e.size}, {"mtime_ns", e.mtime_ns}, {"hash", e.hash}};
  }
  nlohmann::json j = {{"format", 1}, {"files", files}};
  const std::string text = j.dump(1);
  // Unchanged (a cached run): not rewritten, which saves a flush while other runs wait.
  std::error_code ec;
  const fs::path path = dir_ / "stat-cache.json";
  if (fs::file_size(path, ec) == text.size() && !ec) {
    try {
      if (read_file_text(path) == text) return;
    } catch (const std::exception&) {
    }
  }
  write_atomic(path, text, "statcache");
}

std::string Cache::source_hash(const fs::path& path, bool update) {
  std::uint64_t size = 0;
  std::int64_t mtime = 0;
  const std::string name = path.string();
  if (!stat_file(path, size, mtime)) {
    std::error_code ec;
    if (fs::is_directory(path, ec)) fail("{}: is a folder where a file was expected", name);
    fail("{}: source file is missing", name);
  }
  {
    std::lock_guard<std::mutex> guard(mutex_);
    auto it = stat_.find(name);
    if (it != stat_.end() && it->second.size == size && it->second.mtime_ns == mtime)
      return it->second.hash;
  }
  std::string h = hash_file(path);
  std::uint64_t size2 = 0;
  std::int64_t mtime2 = 0;
  std::lock_guard<std::mutex> guard(mutex_);
  ++hashed_;
  // Record only when the file did not change while it was read.
  if (update && stat_file(path, size2, mtime2) && size2 == size && mtime2 == mtime)
    stat_[name] = {size, mtime, h};
  return h;
}

int Cache::sources_hashed() const {
  std::lock_guard<std::mutex> guard(mutex_);
  return hashed_;
}

fs::path Cache::object_path(const std::string& name) const { return dir_ / "objects" / name; }

bool Cache::has_object(const std::string& name) const {
  std::error_code ec;
  return !name.empty() && fs::exists(object_path(name), ec);
}

bool object_matches(const fs::path& path, const std::string& name, std::uint64_t* bytes) {
  constexpr std::size_t kHexDigits = 32;
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(path, ec);
  try {
    if (fs::is_directory(st)) {
      if (bytes != nullptr)
        for (auto it = fs::recursive_directory_iterator(path, ec); !ec && it != fs::end(it);
             it.increment(ec))
          if (it->is_regular_file(ec)) *bytes += it->file_size(ec);
      return hash_tree(path) == name;
    }
    if (!fs::is_regular_file(st) || name.size() < kHexDigits) return false;
    if (bytes != nullptr) *bytes += fs::file_size(path, ec);
    return hash_file(path) == name.substr(0, kHexDigits);
  } catch (const std::exception&) {
    return false;  // unreadable, or a folder holding something other than files: damaged
  }
}

bool Cache::verify_object(const std::string& name) {
  {
    std::lock_guard<std::mutex> guard(mutex_);
    auto it = verified_.find(name);
    if (it != verified_.end()) return it->second;
  }
  std::uint64_t bytes = 0;
  const bool ok = !name.empty() && object_matches(object_path(name), name, &bytes);
  std::lock_guard<std::mutex> guard(mutex_);
  bytes_verified_ += bytes;
  verified_[name] = ok;
  return ok;
}

std::uint64_t Cache::bytes_verified() const {
  std::lock_guard<std::mutex> guard(mutex_);
  return bytes_verified_;
}

void Cache::evict_object(const std::string& name) {
  const fs::path path = object_path(name);
  std::error_code ec;
  fs::create_directories(dir_ / "tmp", ec);
  const fs::path aside = temporary_path_beside(dir_ / "tmp" / ("evicted." + name));
  fs::rename(path, aside, ec);
  if (ec) {
    if (!fs::exists(fs::symlink_status(path, ec))) return;  // gone already (another run)
    fs::remove_all(path, ec);
  } else {
    fs::remove_all(aside, ec);
  }
  if (fs::exists(fs::symlink_status(path, ec)))
    fail("{}: cannot evict the damaged cache object: {}", path.string(), ec.message());
  std::lock_guard<std::mutex> guard(mutex_);
  verified_.erase(name);
}

std::string Cache::commit_object(const fs::path& produced, const std::string& output_name,
                                 bool is_dir) {
  std::string name;
  if (is_dir) {
    name = hash_tree(produced);
  } else {
    name = hash_file(produced) + fs::path(output_name).extension().string();
  }
  fault("object.hashed");
  const fs::path dest = object_path(name);
  std::error_code ec;
  if (fs::exists(fs::symlink_status(dest, ec))) {
    if (verify_object(name)) {
      fs::remove_all(produced, ec);
      return name;
    }
    evict_object(name);  // damaged: the freshly produced bytes take its place
  }
  make_read_only(produced, is_dir);
  if (durable_) sync_tree(produced, is_dir);
  fault("object.before_rename");
  fs::rename(produced, dest, ec);
  if (ec) {
    std::error_code ec2;
    // A concurrent worker may have committed identical content first.
    if (!fs::exists(dest, ec2))
      fail("{}: cannot move output into the cache: {}", dest.string(), ec.message());
    fs::remove_all(produced, ec2);
  }
  fault("object.after_rename");
  std::lock_guard<std::mutex> guard(mutex_);
  verified_[name] = true;  // hashed just now
  return name;
}

std::vector<std::string> Cache::record_keys() const {
  std::vector<std::string> keys;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir_ / "nodes", ec)) {
    const std::string name = e.path().filename().string();
    if (is_temporary_name(name) || e.path().extension() != ".json") continue;
    keys.push_back(e.path().stem().string());
  }
  return keys;
}

std::optional<NodeRecord> Cache::read_record(const std::string& key) const {
  const fs::path path = dir_ / "nodes" / (key + ".json");
  std::error_code ec;
  if (!fs::exists(path, ec)) return std::nullopt;
  try {
    const auto j = nlohmann::json::parse(read_file_text(path));
    NodeRecord r;
    r.key = j.at("key").get<std::string>();
    if (r.key != key) return std::nullopt;
    r.id = j.at("id").get<std::string>();
    r.kind = j.at("kind").get<std::string>();
    r.version = j.at("version").get<int>();
    for (const auto& s : j.at("inputs"))
      r.inputs.emplace_back(s.at(0).get<std::string>(), s.at(1).get<std::vector<std::string>>());
    r.outputs = j.at("outputs").get<std::map<std::string, std::string>>();
    r.seconds = j.at("seconds").get<double>();
    return r;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

void Cache::write_record(const NodeRecord& r) {
  nlohmann::json inputs = nlohmann::json::array();
  for (const auto& [slot, hashes] : r.inputs) inputs.push_back({slot, hashes});
  nlohmann::json j = {{"format", 1},          {"key", r.key},         {"id", r.id},
                      {"kind", r.kind},       {"version", r.version}, {"inputs", inputs},
                      {"outputs", r.outputs}, {"seconds", r.seconds}};
  write_atomic(dir_ / "nodes" / (r.key + ".json"), j.dump(1), "record");
}

std::optional<IdRecord> Cache::read_id_record(const std::string& id) const {
  const fs::path path = dir_ / "ids" / id_record_name(id);
  std::error_code ec;
  if (!fs::exists(path, ec)) return std::nullopt;
  try {
    const auto j = nlohmann::json::parse(read_file_text(path));
    IdRecord r;
    r.id = j.at("id").get<std::string>();
    if (r.id != id) return std::nullopt;
    r.key = j.at("key").get<std::string>();
    r.kind = j.at("kind").get<std::string>();
    r.version = j.at("version").get<int>();
    r.params = j.at("params");
    r.outputs = j.at("outputs").get<std::vector<std::string>>();
    for (const auto& s : j.at("inputs")) {
      std::vector<std::pair<std::string, std::string>> refs;
      for (const auto& ref : s.at(1))
        refs.emplace_back(ref.at(0).get<std::string>(), ref.at(1).get<std::string>());
      r.inputs.emplace_back(s.at(0).get<std::string>(), std::move(refs));
    }
    return r;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

void Cache::write_id_record(const IdRecord& r) {
  nlohmann::json inputs = nlohmann::json::array();
  for (const auto& [slot, refs] : r.inputs) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& [what, hash] : refs) list.push_back({what, hash});
    inputs.push_back({slot, list});
  }
  nlohmann::json j = {{"format", 1},          {"id", r.id},           {"key", r.key},
                      {"kind", r.kind},       {"version", r.version}, {"params", r.params},
                      {"outputs", r.outputs}, {"inputs", inputs}};
  write_atomic(dir_ / "ids" / id_record_name(r.id), j.dump(1), "idrecord");
}

fs::path Cache::make_temp_dir(const std::string& key) {
  std::random_device rd;
  for (int attempt = 0; attempt < 100; ++attempt) {
    const fs::path p =
        dir_ / "tmp" / (key + "." + std::to_string(::getpid()) + "." + std::to_string(rd()));
    std::error_code ec;
    if (fs::create_directories(p, ec)) return p;
  }
  fail("{}: cannot create a temporary folder", (dir_ / "tmp").string());
}

void Cache::write_atomic(const fs::path& path, std::string_view bytes, std::string_view point) {
  const fs::path tmp = temporary_path_beside(path);
  const std::string p(point);
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail("{}: cannot create file: {}", tmp.string(), std::strerror(errno));
  auto write_all = [&](std::string_view part) {
    std::size_t done = 0;
    while (done < part.size()) {
      ssize_t n = ::write(fd, part.data() + done, part.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) {
        int e = errno;
        ::close(fd);
        std::error_code ec;
        fs::remove(tmp, ec);
        fail("{}: write failed: {}", path.string(), std::strerror(e));
      }
      done += static_cast<std::size_t>(n);
    }
  };
  const std::size_t half = bytes.size() / 2;
  write_all(bytes.substr(0, half));
  fault(p + ".partial");
  write_all(bytes.substr(half));
  if ((durable_ && ::fsync(fd) != 0) || ::close(fd) != 0) {
    std::error_code ec;
    fs::remove(tmp, ec);
    fail("{}: flush failed: {}", path.string(), std::strerror(errno));
  }
  fault(p + ".before_rename");
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    std::error_code ec2;
    fs::remove(tmp, ec2);
    fail("{}: cannot rename temporary file into place: {}", path.string(), ec.message());
  }
  fault(p + ".after_rename");
}

void Cache::fault(std::string_view point) {
#ifdef RELIGHT_FAULT_INJECTION
  if (faults_ != nullptr) faults_->at(point);
#else
  (void)point;
#endif
}

}  // namespace relight::core
