// Array blobs (header + 64-byte aligned raw payload, memory-mapped) and half conversion.
#include <cmath>
#include <cstring>
#include <limits>

#include "io/image_io.h"
#include "io_test_util.h"

using namespace relight;
using namespace relight::io;
using relight::io::test::read_bytes;
using relight::io::test::ScratchDir;
using relight::io::test::user_error;
using relight::io::test::write_bytes;

TEST_CASE("f32 array round trip through a memory mapping") {
  ScratchDir dir;
  std::vector<float> values(2 * 3 * 4 * 5);
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = 0.5f * static_cast<float>(i) - 7;
  const auto path = dir / "stack.bin";
  write_array(path, {DType::f32, {2, 3, 4, 5}}, values.data());
  CHECK(std::filesystem::file_size(path) == 64 + values.size() * 4);
  const std::string raw = read_bytes(path);
  CHECK(raw.substr(0, 8) == "RLARRAY1");
  MappedArray a(path);
  CHECK(a.shape() == std::vector<std::uint64_t>{2, 3, 4, 5});
  CHECK(a.dtype() == DType::f32);
  CHECK(a.element_count() == values.size());
  CHECK(reinterpret_cast<std::uintptr_t>(a.data()) % 64 == 0);
  CHECK(std::memcmp(a.f32(), values.data(), values.size() * 4) == 0);
  CHECK(user_error([&] { a.f16(); }) == path.string() + ": array holds f32 values, expected f16");
  MappedArray moved = std::move(a);
  CHECK(moved.f32()[3] == values[3]);
}

TEST_CASE("f16 arrays, half conversion round trips and saturation") {
  ScratchDir dir;
  const std::vector<float> in = {0.0f, 1.0f, -2.5f, 0.1f, 65504.0f, 1e6f, -1e6f, 65520.0f, 1e-9f};
  std::vector<std::uint16_t> halves(in.size());
  halves_from_floats(in.data(), halves.data(), in.size());
  std::vector<float> out(in.size());
  floats_from_halves(halves.data(), out.data(), in.size());
  CHECK(out[0] == 0.0f);
  CHECK(out[1] == 1.0f);
  CHECK(out[2] == -2.5f);
  CHECK(std::abs(out[3] - 0.1f) < 0.1f / 2048);  // 11-bit significand
  CHECK(out[4] == 65504.0f);
  CHECK(out[5] == 65504.0f);  // saturates, not Inf
  CHECK(out[6] == -65504.0f);
  CHECK(out[7] == 65504.0f);               // would round to Inf without saturation
  CHECK(out[8] == 0.0f);                   // below the smallest subnormal
  CHECK(half_from_float(1.0f) == 0x3c00);  // IEEE binary16 bit patterns
  CHECK(half_from_float(-2.0f) == 0xc000);
  CHECK(half_from_float(65504.0f) == 0x7bff);
  CHECK(std::isinf(float_from_half(half_from_float(INFINITY))));
  // Every finite half survives half -> float -> half exactly.
  for (std::uint32_t b = 0; b < 0x10000; ++b) {
    const auto bits = static_cast<std::uint16_t>(b);
    if ((bits & 0x7c00) == 0x7c00) continue;  // Inf/NaN
    REQUIRE(half_from_float(float_from_half(bits)) == bits);
  }
  const auto path = dir / "w.bin";
  write_array(path, {DType::f16, {3, 3}}, halves.data());
  MappedArray a(path);
  CHECK(a.dtype() == DType::f16);
  CHECK(std::memcmp(a.f16(), halves.data(), 18) == 0);
  CHECK(user_error([&] { a.f32(); }) == path.string() + ": array holds f16 values, expected f32");
}

TEST_CASE("u8 arrays: codes with their table through a mapping, and a bad table refused") {
  ScratchDir dir;
  std::vector<unsigned char> payload(kCodeTableBytes + 2 * 3 * 5);
  std::vector<float> table(256);
  for (int c = 0; c < 256; ++c) table[c] = std::pow(c / 255.0f, 2.2f) * 1e30f;  // huge values
  std::memcpy(payload.data(), table.data(), kCodeTableBytes);
  for (std::size_t i = kCodeTableBytes; i < payload.size(); ++i)
    payload[i] = static_cast<unsigned char>((i * 37) % 256);
  const auto path = dir / "codes.rla";
  write_array(path, {DType::u8, {2, 3, 5}}, payload.data());
  CHECK(std::filesystem::file_size(path) == 64 + 1024 + 30);
  MappedArray a(path);
  CHECK(a.dtype() == DType::u8);
  CHECK(a.element_count() == 30);
  CHECK(reinterpret_cast<std::uintptr_t>(a.codes()) % 64 == 0);
  std::vector<float> out(30);
  a.read_floats(0, 30, out.data());
  for (std::size_t i = 0; i < 30; ++i) CHECK(out[i] == table[payload[kCodeTableBytes + i]]);
  CHECK(user_error([&] { a.f32(); }) ==
        path.string() + ": array holds u8 code values, expected f32");
  // A NaN in the table: refused on writing, and on reading a file that holds one.
  table[7] = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(payload.data(), table.data(), kCodeTableBytes);
  CHECK(user_error([&] {
          write_array(dir / "nan.rla", {DType::u8, {30}}, payload.data());
        }) == (dir / "nan.rla").string() + ": refusing to write NaN at array code table entry 7");
  std::string raw = read_bytes(path);
  std::memcpy(raw.data() + 64 + 7 * 4, &table[7], 4);
  write_bytes(dir / "bad.rla", raw);
  CHECK(user_error([&] { MappedArray b(dir / "bad.rla"); }) ==
        (dir / "bad.rla").string() + ": corrupt array file: code table entry 7 is not finite");
}

TEST_CASE("floats_from_codes and floats_from_halves give the scalar values at every length") {
  std::vector<float> table(256);
  for (int c = 0; c < 256; ++c) table[c] = static_cast<float>(c * c) - 3.0f;
  std::vector<std::uint8_t> codes(1000);
  for (std::size_t i = 0; i < codes.size(); ++i)
    codes[i] = static_cast<std::uint8_t>((i * 91 + 5) % 256);
  for (std::size_t count : {std::size_t{0}, std::size_t{1}, std::size_t{7}, std::size_t{8},
                            std::size_t{9}, std::size_t{999}}) {
    std::vector<float> out(count + 1, -1.0f);
    floats_from_codes(codes.data() + 1, table.data(), out.data(), count);  // unaligned start
    int bad = 0;
    for (std::size_t i = 0; i < count; ++i) bad += out[i] != table[codes[i + 1]];
    CHECK(bad == 0);
    CHECK(out[count] == -1.0f);  // nothing written past the end
  }
  std::vector<std::uint16_t> bits(65536 + 5);  // 65541: exercises the scalar tail
  for (std::size_t q = 0; q < bits.size(); ++q) bits[q] = static_cast<std::uint16_t>(q);
  std::vector<float> fast(bits.size());
  floats_from_halves(bits.data(), fast.data(), bits.size());
  int mismatches = 0;
  for (std::size_t q = 0; q < bits.size(); ++q) {
    const float ref = float_from_half(bits[q]);
    const bool same = std::isnan(ref)
                          ? std::isnan(fast[q])
                          : (fast[q] == ref && std::signbit(fast[q]) == std::signbit(ref));
    if (!same) ++mismatches;
  }
  CHECK(mismatches == 0);
}

TEST_CASE("array errors: shapes, NaN, truncated and corrupt files") {
  ScratchDir dir;
  const std::string base = dir.path().string() + "/";
  const std::vector<float> v(12, 1.0f);
  CHECK(user_error([&] {
          write_array(dir / "a.bin", {DType::f32, {}}, v.data());
        }) == base + "a.bin: array must have 1 to 4 dims, got 0");
  CHECK(user_error([&] {
          write_array(dir / "a.bin", {DType::f32, {1, 1, 1, 1, 12}}, v.data());
        }) == base + "a.bin: array must have 1 to 4 dims, got 5");
  CHECK(user_error([&] {
          write_array(dir / "a.bin", {DType::f32, {3, 0}}, v.data());
        }) == base + "a.bin: array dim 1 is 0: every dim must be at least 1");
  std::vector<float> nan = v;
  nan[7] = std::numeric_limits<float>::quiet_NaN();
  CHECK(user_error([&] {
          write_array(dir / "a.bin", {DType::f32, {12}}, nan.data());
        }) == base + "a.bin: refusing to write NaN at array element 7");
  CHECK_FALSE(std::filesystem::exists(dir / "a.bin"));

  write_array(dir / "ok.bin", {DType::f32, {3, 4}}, v.data());
  const std::string good = read_bytes(dir / "ok.bin");
  write_bytes(dir / "cut.bin", good.substr(0, good.size() - 5));
  CHECK(user_error([&] { MappedArray m(dir / "cut.bin"); }) ==
        base + "cut.bin: truncated array file: header says 48 payload bytes, file has 43");
  write_bytes(dir / "long.bin", good + "x");
  CHECK(user_error([&] { MappedArray m(dir / "long.bin"); }) ==
        base + "long.bin: array file too long: header says 48 payload bytes, file has 49");
  write_bytes(dir / "head.bin", good.substr(0, 30));
  CHECK(user_error([&] { MappedArray m(dir / "head.bin"); }) ==
        base + "head.bin: truncated array file: 30 bytes, the header alone needs 64");
  std::string bad = good;
  bad[0] = 'X';
  write_bytes(dir / "magic.bin", bad);
  CHECK(user_error([&] { MappedArray m(dir / "magic.bin"); }) ==
        base + "magic.bin: not an array file (bad magic, expected 'RLARRAY1')");
  bad = good;
  bad[8] = 9;
  write_bytes(dir / "dtype.bin", bad);
  CHECK(user_error([&] { MappedArray m(dir / "dtype.bin"); }) ==
        base + "dtype.bin: unsupported array dtype 9: expected 1 (f32), 2 (f16) or 3 (u8 codes)");
  bad = good;
  bad[12] = 7;
  write_bytes(dir / "dims.bin", bad);
  CHECK(user_error([&] { MappedArray m(dir / "dims.bin"); }) ==
        base + "dims.bin: corrupt array header: 7 dims, expected 1 to 4");
  CHECK(user_error([&] { MappedArray m(dir / "none.bin"); }) ==
        base + "none.bin: cannot open array file: No such file or directory");
}

TEST_CASE("halves_from_floats gives half_from_float's bits for every kind of float") {
  // A sweep of bit patterns (every sign, exponent, subnormals, NaN payloads, Inf), in blocks
  // long enough for the eight-wide conversion, with the odd values mixed into the blocks.
  std::vector<float> in;
  for (std::uint64_t b = 0; b <= 0xffffffffULL; b += 65537) {
    float v = 0;
    const auto bits = static_cast<std::uint32_t>(b);
    std::memcpy(&v, &bits, sizeof v);
    in.push_back(v);
  }
  for (float v : {0.0f, -0.0f, 65504.0f, 65519.0f, 65520.0f, -65520.0f, INFINITY, -INFINITY, NAN,
                  5.9604645e-8f, 2.9802322e-8f, 2.9802326e-8f, 6.1035156e-5f, 1e-30f, -1e-30f})
    for (int at = 0; at < 9; ++at) in.insert(in.begin() + at * 11, v);
  std::vector<std::uint16_t> halves(in.size());
  halves_from_floats(in.data(), halves.data(), in.size());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < in.size(); ++i) differ += halves[i] != half_from_float(in[i]);
  CHECK(differ == 0);
  // Tails shorter than a block, and an unaligned start.
  for (std::size_t n = 0; n < 20; ++n) {
    std::vector<std::uint16_t> part(n);
    halves_from_floats(in.data() + 3, part.data(), n);
    for (std::size_t i = 0; i < n; ++i) REQUIRE(part[i] == half_from_float(in[3 + i]));
  }
}
