// Array blobs (see image_io.h for the layout) and float <-> half conversion.
#include <Imath/half.h>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#if defined(__x86_64__)
#include <cpuid.h>
#include <immintrin.h>
#endif

#include <algorithm>
#include <bit>
#include <cassert>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "base/error.h"
#include "base/files.h"
#include "io/codecs.h"
#include "io/image_io.h"

namespace relight::io {

static_assert(std::endian::native == std::endian::little,
              "array blobs and PFM writes assume a little-endian host");

namespace {

constexpr char kMagic[8] = {'R', 'L', 'A', 'R', 'R', 'A', 'Y', '1'};
constexpr std::size_t kMaxDims = 4;

template <typename T>
void put(std::string& out, std::size_t offset, T value) {
  std::memcpy(out.data() + offset, &value, sizeof(T));
}

template <typename T>
T get(const unsigned char* in, std::size_t offset) {
  T value;
  std::memcpy(&value, in + offset, sizeof(T));
  return value;
}

void check_shape(const std::string& name, const ArrayHeader& header) {
  if (header.dtype != DType::f32 && header.dtype != DType::f16 && header.dtype != DType::u8)
    fail("{}: unsupported array dtype {}: expected 1 (f32), 2 (f16) or 3 (u8 codes)", name,
         static_cast<std::uint32_t>(header.dtype));
  if (header.shape.empty() || header.shape.size() > kMaxDims)
    fail("{}: array must have 1 to 4 dims, got {}", name, header.shape.size());
  std::uint64_t count = 1;
  for (std::size_t i = 0; i < header.shape.size(); ++i) {
    const std::uint64_t d = header.shape[i];
    if (d == 0) fail("{}: array dim {} is 0: every dim must be at least 1", name, i);
    if (count > std::numeric_limits<std::uint64_t>::max() / 8 / d)
      fail("{}: array shape is too large", name);
    count *= d;
  }
}

}  // namespace

std::size_t dtype_size(DType dtype) { return dtype == DType::f16 ? 2 : dtype == DType::u8 ? 1 : 4; }

namespace {
/// The first NaN/Inf of `count` floats, or -1.
std::int64_t first_non_finite(const float* values, std::uint64_t count) {
  for (std::uint64_t i = 0; i < count; ++i)
    if (!std::isfinite(values[i])) return static_cast<std::int64_t>(i);
  return -1;
}
}  // namespace

std::uint64_t ArrayHeader::element_count() const {
  if (shape.empty()) return 0;
  std::uint64_t count = 1;
  for (std::uint64_t d : shape) count *= d;
  return count;
}

std::uint64_t ArrayHeader::payload_bytes() const {
  return element_count() * dtype_size(dtype) + (dtype == DType::u8 ? kCodeTableBytes : 0);
}

std::string detail::array_header_bytes(const ArrayHeader& header) {
  std::string bytes(kArrayPayloadOffset, '\0');
  std::memcpy(bytes.data(), kMagic, sizeof(kMagic));
  put<std::uint32_t>(bytes, 8, static_cast<std::uint32_t>(header.dtype));
  put<std::uint32_t>(bytes, 12, static_cast<std::uint32_t>(header.shape.size()));
  for (std::size_t i = 0; i < kMaxDims; ++i)
    put<std::uint64_t>(bytes, 16 + 8 * i, i < header.shape.size() ? header.shape[i] : 1);
  put<std::uint64_t>(bytes, 48, header.payload_bytes());
  return bytes;
}

void detail::check_array_shape(const std::string& name, const ArrayHeader& header) {
  check_shape(name, header);
}

void write_array(const std::filesystem::path& path, const ArrayHeader& header, const void* data) {
  const std::string name = path.string();
  check_shape(name, header);
  const std::uint64_t count = header.element_count();
  const std::uint64_t payload = header.payload_bytes();
  if (header.dtype == DType::f32 || header.dtype == DType::u8) {
    const auto* values = static_cast<const float*>(data);
    const std::uint64_t n = header.dtype == DType::f32 ? count : 256;
    if (const std::int64_t i = first_non_finite(values, n); i >= 0)
      fail("{}: refusing to write {} at array {} {}", name, std::isnan(values[i]) ? "NaN" : "Inf",
           header.dtype == DType::f32 ? "element" : "code table entry", i);
  }
  std::string bytes = detail::array_header_bytes(header);
  bytes.resize(kArrayPayloadOffset + payload, '\0');
  if (payload) std::memcpy(bytes.data() + kArrayPayloadOffset, data, payload);
  write_file_atomic(path, bytes);
}

MappedArray::MappedArray(const std::filesystem::path& path) : path_(path) {
  const std::string name = path.string();
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail("{}: cannot open array file: {}", name, std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int e = errno;
    ::close(fd);
    fail("{}: cannot stat array file: {}", name, std::strerror(e));
  }
  const auto size = static_cast<std::uint64_t>(st.st_size);
  if (size < kArrayPayloadOffset) {
    ::close(fd);
    fail("{}: truncated array file: {} bytes, the header alone needs {}", name, size,
         kArrayPayloadOffset);
  }
  void* map = ::mmap(nullptr, static_cast<std::size_t>(size), PROT_READ, MAP_PRIVATE, fd, 0);
  const int map_errno = errno;
  ::close(fd);
  if (map == MAP_FAILED) fail("{}: cannot map array file: {}", name, std::strerror(map_errno));
  map_ = map;
  map_size_ = static_cast<std::size_t>(size);
  try {
    const auto* bytes = static_cast<const unsigned char*>(map_);
    if (std::memcmp(bytes, kMagic, sizeof(kMagic)) != 0)
      fail("{}: not an array file (bad magic, expected 'RLARRAY1')", name);
    header_.dtype = static_cast<DType>(get<std::uint32_t>(bytes, 8));
    const auto dims = get<std::uint32_t>(bytes, 12);
    if (dims == 0 || dims > kMaxDims)
      fail("{}: corrupt array header: {} dims, expected 1 to 4", name, dims);
    for (std::size_t i = 0; i < dims; ++i)
      header_.shape.push_back(get<std::uint64_t>(bytes, 16 + 8 * i));
    check_shape(name, header_);
    const auto payload = get<std::uint64_t>(bytes, 48);
    if (payload != header_.payload_bytes())
      fail("{}: corrupt array header: payload size {} does not match the shape ({} bytes)", name,
           payload, header_.payload_bytes());
    if (size - kArrayPayloadOffset != payload)
      fail("{}: {}: header says {} payload bytes, file has {}", name,
           size - kArrayPayloadOffset < payload ? "truncated array file" : "array file too long",
           payload, size - kArrayPayloadOffset);
    if (header_.dtype == DType::u8)
      if (const std::int64_t i =
              first_non_finite(reinterpret_cast<const float*>(bytes + kArrayPayloadOffset), 256);
          i >= 0)
        fail("{}: corrupt array file: code table entry {} is not finite", name, i);
  } catch (...) {
    release();
    throw;
  }
}

MappedArray::~MappedArray() { release(); }

MappedArray::MappedArray(MappedArray&& other) noexcept
    : path_(std::move(other.path_)),
      header_(std::move(other.header_)),
      map_(other.map_),
      map_size_(other.map_size_) {
  other.map_ = nullptr;
  other.map_size_ = 0;
}

MappedArray& MappedArray::operator=(MappedArray&& other) noexcept {
  if (this != &other) {
    release();
    path_ = std::move(other.path_);
    header_ = std::move(other.header_);
    map_ = other.map_;
    map_size_ = other.map_size_;
    other.map_ = nullptr;
    other.map_size_ = 0;
  }
  return *this;
}

void MappedArray::release() noexcept {
  if (map_) ::munmap(map_, map_size_);
  map_ = nullptr;
  map_size_ = 0;
}

void MappedArray::drop_resident(const void* begin, std::size_t bytes) const noexcept {
  if (map_ == nullptr || bytes == 0) return;
  const auto base = reinterpret_cast<std::uintptr_t>(map_);
  const auto page = static_cast<std::uintptr_t>(::sysconf(_SC_PAGESIZE));
  auto lo = std::max(reinterpret_cast<std::uintptr_t>(begin), base);
  auto hi = std::min(reinterpret_cast<std::uintptr_t>(begin) + bytes, base + map_size_);
  lo = (lo + page - 1) / page * page;  // whole pages only: a neighbour's bytes stay mapped
  hi = hi / page * page;
  if (hi > lo) ::madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_DONTNEED);
}

const void* MappedArray::data() const {
  return map_ ? static_cast<const unsigned char*>(map_) + kArrayPayloadOffset : nullptr;
}

const float* MappedArray::f32() const {
  if (header_.dtype != DType::f32)
    fail("{}: array holds {} values, expected f32", path_.string(),
         header_.dtype == DType::f16 ? "f16" : "u8 code");
  return static_cast<const float*>(data());
}

const std::uint16_t* MappedArray::f16() const {
  if (header_.dtype != DType::f16)
    fail("{}: array holds {} values, expected f16", path_.string(),
         header_.dtype == DType::f32 ? "f32" : "u8 code");
  return static_cast<const std::uint16_t*>(data());
}

const float* MappedArray::code_values() const {
  if (header_.dtype != DType::u8) fail("{}: array holds floats, expected u8 codes", path_.string());
  return static_cast<const float*>(data());
}

const std::uint8_t* MappedArray::codes() const {
  return reinterpret_cast<const std::uint8_t*>(code_values()) + kCodeTableBytes;
}

void MappedArray::read_floats(std::uint64_t first, std::size_t count, float* out) const {
  assert(first + count <= element_count());
  switch (header_.dtype) {
    case DType::f32:
      std::copy_n(f32() + first, count, out);
      return;
    case DType::f16:
      floats_from_halves(f16() + first, out, count);
      return;
    case DType::u8:
      floats_from_codes(codes() + first, code_values(), out, count);
      return;
  }
}

std::uint16_t half_from_float(float value) {
  constexpr float kHalfMax = 65504.0f;
  if (std::isfinite(value)) value = std::clamp(value, -kHalfMax, kHalfMax);
  return Imath::half(value).bits();
}

float float_from_half(std::uint16_t bits) {
  Imath::half h;
  h.setBits(bits);
  return static_cast<float>(h);
}

namespace {

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
/// halves_from_floats with the CPU's F16C conversion (round to nearest even, as Imath), eight
/// values at a time; a group holding a NaN, an Inf or a value beyond +-65504 goes through
/// half_from_float, so the bits are the same as the scalar loop's for every input.
__attribute__((target("avx,f16c"))) void halves_f16c(const float* in, std::uint16_t* out,
                                                     std::size_t count) {
  const __m256 limit = _mm256_set1_ps(65504.0f);
  const __m256 sign = _mm256_set1_ps(-0.0f);
  std::size_t i = 0;
  for (; i + 8 <= count; i += 8) {
    const __m256 v = _mm256_loadu_ps(in + i);
    const __m256 outside = _mm256_cmp_ps(_mm256_andnot_ps(sign, v), limit, _CMP_NLE_UQ);
    if (_mm256_movemask_ps(outside) != 0) {
      for (std::size_t j = i; j < i + 8; ++j) out[j] = half_from_float(in[j]);
      continue;
    }
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + i),
                     _mm256_cvtps_ph(v, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC));
  }
  for (; i < count; ++i) out[i] = half_from_float(in[i]);
}

/// CPUID leaf 1: AVX (ECX bit 28) and F16C (bit 29), with the OS saving the YMM registers
/// (OSXSAVE, bit 27, and XCR0 bits 1-2). __builtin_cpu_supports("f16c") is GCC-only.
bool detect_f16c() {
  unsigned a = 0, b = 0, c = 0, d = 0;
  if (__get_cpuid(1, &a, &b, &c, &d) == 0) return false;
  constexpr unsigned kOsxsave = 1u << 27, kAvx = 1u << 28, kF16c = 1u << 29;
  if ((c & (kOsxsave | kAvx | kF16c)) != (kOsxsave | kAvx | kF16c)) return false;
  unsigned lo = 0, hi = 0;
  __asm__ volatile("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0));
  return (lo & 6u) == 6u;
}

/// floats_from_halves with F16C, eight at a time (exact, as the scalar conversion).
__attribute__((target("avx,f16c"))) void floats_f16c(const std::uint16_t* in, float* out,
                                                     std::size_t count) {
  std::size_t i = 0;
  for (; i + 8 <= count; i += 8)
    _mm256_storeu_ps(out + i,
                     _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(in + i))));
  for (; i < count; ++i) out[i] = float_from_half(in[i]);
}

/// CPUID leaf 7: AVX2 (EBX bit 5), on top of cpu_has_f16c's AVX and YMM checks.
bool detect_avx2() {
  unsigned a = 0, b = 0, c = 0, d = 0;
  if (!detect_f16c() || __get_cpuid_count(7, 0, &a, &b, &c, &d) == 0) return false;
  return (b & (1u << 5)) != 0;
}

/// The CPU's answers, asked once (CPUID traps to the hypervisor in a VM, so it is not asked
/// per call: the conversions run per tile of the relight product).
bool cpu_has_f16c() {
  static const bool has = detect_f16c();
  return has;
}
bool cpu_has_avx2() {
  static const bool has = detect_avx2();
  return has;
}

/// floats_from_codes with AVX2: eight codes widened to 32-bit indices, one gather.
__attribute__((target("avx2"))) void floats_avx2(const std::uint8_t* in, const float* table,
                                                 float* out, std::size_t count) {
  std::size_t i = 0;
  for (; i + 8 <= count; i += 8) {
    const __m256i idx =
        _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(in + i)));
    _mm256_storeu_ps(out + i, _mm256_i32gather_ps(table, idx, 4));
  }
  for (; i < count; ++i) out[i] = table[in[i]];
}
#endif

}  // namespace

void halves_from_floats(const float* in, std::uint16_t* out, std::size_t count) {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  if (cpu_has_f16c()) {
    halves_f16c(in, out, count);
    return;
  }
#endif
  for (std::size_t i = 0; i < count; ++i) out[i] = half_from_float(in[i]);
}

void floats_from_halves(const std::uint16_t* in, float* out, std::size_t count) {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  if (cpu_has_f16c()) {
    floats_f16c(in, out, count);
    return;
  }
#endif
  for (std::size_t i = 0; i < count; ++i) out[i] = float_from_half(in[i]);
}

void floats_from_codes(const std::uint8_t* in, const float* table, float* out, std::size_t count) {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  if (cpu_has_avx2()) {
    floats_avx2(in, table, out, count);
    return;
  }
#endif
  for (std::size_t i = 0; i < count; ++i) out[i] = table[in[i]];
}

}  // namespace relight::io
