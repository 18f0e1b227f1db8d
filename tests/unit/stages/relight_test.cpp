#include "stages/relight.h"

#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "base/error.h"
#include "math/latlong.h"
#include "stage_test_helpers.h"
#include "stages/integrate.h"
#include "stages/stack.h"

using namespace relight;
using namespace relight::stages;
using namespace relight::artifacts;
using ls_test::all_frames;

namespace {

Stack random_stack(int n, int w, int h, io::DType dtype, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Stack s = Stack::in_memory(n, w, h, dtype);
  for (int i = 0; i < n; ++i) {
    Image img(w, h, 3);
    for (float& v : img.data) v = u(rng);
    s.set_image(i, img);
  }
  return s;
}

Weights random_weights(int k, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Weights w;
  w.rotations = k;
  w.lights = n;
  w.angles_deg.assign(k, 0.0);
  w.w.resize(static_cast<std::size_t>(k) * n * 3);
  for (double& v : w.w) v = u(rng);
  return w;
}

}  // namespace

TEST_CASE("stack: planar layout and round trip") {
  Stack s = Stack::in_memory(2, 3, 2, io::DType::f32);
  Image img(3, 2, 3);
  for (std::size_t q = 0; q < img.data.size(); ++q) img.data[q] = static_cast<float>(q);
  s.set_image(1, img);
  StackView v = s.view();
  // Element (image 1, channel 2, pixel 4 = (x 1, y 1)) is at (1 * 3 + 2) * 6 + 4.
  CHECK(v.f32[(1 * 3 + 2) * 6 + 4] == img.at(1, 1, 2));
  Image back = stack_image(v, 1);
  CHECK(back.data == img.data);
  CHECK(v.bytes() == 2u * 3 * 6 * 4);
}

TEST_CASE("stack: gamma linearisation is (p / 255)^gamma") {
  Image img(1, 1, 3);
  img.data = {128.0f / 255.0f, 1.0f, 0.0f};
  linearise_gamma(img, 2.2);
  CHECK(img.data[0] == doctest::Approx(std::pow(128.0 / 255.0, 2.2)).epsilon(1e-6));
  CHECK(img.data[1] == 1.0f);
  CHECK(img.data[2] == 0.0f);
}

TEST_CASE("relight: normalisation by the largest channel sum, exposure in f-stops") {
  Weights w = random_weights(3, 5, 1);
  for (int i = 0; i < 5; ++i)
    for (int c = 0; c < 3; ++c) w.w[(2 * 5 + i) * 3 + c] = 0.0;  // frame 2: a black map
  RelightOptions o;
  FrameWeights fw = frame_weights(w, o);
  for (int k = 0; k < 2; ++k) {
    double sums[3] = {0, 0, 0};
    for (int i = 0; i < 5; ++i)
      for (int c = 0; c < 3; ++c) sums[c] += fw.plane[c][k * 5 + i];
    CHECK(std::max({sums[0], sums[1], sums[2]}) == doctest::Approx(1.0));
    // Same factor for every channel: ratios between channels are kept (no colour shift).
    CHECK(fw.plane[0][k * 5] / fw.plane[1][k * 5] ==
          doctest::Approx(w.at(k, 0, 0) / w.at(k, 0, 1)));
  }
  for (int c = 0; c < 3; ++c) CHECK(fw.plane[c][2 * 5 + 3] == 0.0f);
  o.normalise = Normalisation::none;
  o.exposure_stops = -2;
  FrameWeights raw = frame_weights(w, o);
  CHECK(raw.plane[1][4] == doctest::Approx(w.at(0, 4, 1) / 4.0));
  o.exposure_stops = 1000;
  CHECK_THROWS_AS(frame_weights(w, o), UserError);
}

TEST_CASE("relight: the blocked matrix product equals the per-frame loop, f32 and f16") {
  const int n = 7, w = 9, h = 5, k = 6;
  Stack s = random_stack(n, w, h, io::DType::f32, 3);
  FrameWeights fw = frame_weights(random_weights(k, n, 4), {});
  const auto row = s.view().row_elements();
  std::vector<float> loop(k * row);
  for (int f = 0; f < k; ++f) relight_frame_loop(s.view(), fw, f, loop.data() + f * row);
  for (std::size_t block : {std::size_t{1}, row * 4 * 4, std::size_t{1} << 30}) {
    auto gemm = all_frames(s.view(), fw, block);
    for (std::size_t q = 0; q < gemm.size(); ++q)
      REQUIRE(gemm[q] == doctest::Approx(loop[q]).epsilon(1e-5));
  }
  // A half stack of the same values: within half's 2^-11 relative rounding.
  Stack s16 = random_stack(n, w, h, io::DType::f16, 3);
  auto g16 = all_frames(s16.view(), fw, 1);
  std::vector<float> l16(row);
  relight_frame_loop(s16.view(), fw, 5, l16.data());
  double num = 0, den = 0;
  for (std::size_t q = 0; q < g16.size(); ++q) {
    num += (g16[q] - loop[q]) * (g16[q] - loop[q]);
    den += loop[q] * loop[q];
  }
  CHECK(std::sqrt(num / den) < 1e-3);
  CHECK(std::sqrt(num / den) > 0);  // half really rounds
  for (std::size_t q = 0; q < row; ++q)
    CHECK(l16[q] == doctest::Approx(g16[5 * row + q]).epsilon(1e-5));
}

TEST_CASE("relight: point integration converges as the lights go 32 -> 128 -> 512") {
  auto surfels = ls_test::random_surfels(60, 11);
  Image env = ls_test::smooth_env(128, 64);
  std::vector<double> errors;
  for (int count : {32, 128, 512}) {
    // Unequal intensities, divided out by the default IntensityUse::divide.
    std::vector<std::array<double, 3>> inten;
    for (int i = 0; i < count; ++i) inten.push_back({1.0 + (i % 3), 2.0, 0.5 + (i % 5) * 0.25});
    auto lights = ls_test::light_set(ls_test::fibonacci_directions(count), inten);
    Stack stack = ls_test::lambert_stack(surfels, lights);
    Weights w = integrate_weights(env, lights, {0.0, 90.0}, {});
    FrameWeights fw = frame_weights(w, {Normalisation::none, 0.0});
    auto frames = all_frames(stack.view(), fw, 1 << 20);
    double e0 = ls_test::relative_rmse(frames.data(), ls_test::lambert_truth(surfels, env, 0.0));
    double e1 = ls_test::relative_rmse(frames.data() + stack.view().row_elements(),
                                       ls_test::lambert_truth(surfels, env, 90.0));
    MESSAGE(count << " lights: relative RMSE " << e0 << " (0 deg), " << e1 << " (90 deg)");
    errors.push_back(std::max(e0, e1));
  }
  CHECK(errors[1] < 0.7 * errors[0]);
  CHECK(errors[2] < 0.7 * errors[1]);
  CHECK(errors[2] < 0.005);
}

TEST_CASE("relight: a single light along the map's only bright pixel relights exactly") {
  const int w = 64, h = 32;
  Image env(w, h, 3, 0.0f);
  const int bi = 41, bj = 9;
  env.at(bi, bj, 0) = 500.0f;
  env.at(bi, bj, 1) = 300.0f;
  env.at(bi, bj, 2) = 100.0f;
  auto dirs = ls_test::fibonacci_directions(20);
  const int chosen = 7;
  dirs[chosen] = math::latlong_pixel_direction(bi, bj, w, h);
  std::vector<std::array<double, 3>> inten(20, {1.0, 1.0, 1.0});
  inten[chosen] = {2.0, 0.5, 4.0};
  auto lights = ls_test::light_set(dirs, inten);
  Stack stack = random_stack(20, 6, 4, io::DType::f32, 9);
  Weights wt = integrate_weights(env, lights, {0.0}, {});
  FrameWeights fw = frame_weights(wt, {Normalisation::none, 0.0});
  auto frame = all_frames(stack.view(), fw, 1 << 20);
  const double sr = math::latlong_pixel_solid_angle(bj, w, h);
  Image x = stack_image(stack.view(), chosen);
  const double v[3] = {500.0, 300.0, 100.0};
  const std::size_t p = stack.view().pixels();
  for (std::size_t q = 0; q < p; ++q)
    for (int c = 0; c < 3; ++c)
      CHECK(frame[c * p + q] ==
            doctest::Approx(x.data[q * 3 + c] * v[c] * sr / inten[chosen][c]).epsilon(1e-6));
}

// The tiled matrix-product path of relight_frames (pixel tiles shared out to worker threads,
// half tiles widened per worker) against the straightforward per-frame loop.
namespace tiled_cases {

namespace {

Stack random_stack(int n, int w, int h, io::DType dtype, std::vector<std::uint32_t> index,
                   unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  if (dtype == io::DType::u8) {  // random codes of a gamma 2.2 table
    std::vector<float> table(256);
    for (int c = 0; c < 256; ++c) table[c] = std::pow(c / 255.0f, 2.2f);
    Stack s = Stack::in_memory_codes(n, w, h, table, std::move(index));
    std::uniform_int_distribution<int> code(0, 255);
    for (int i = 0; i < n; ++i) {
      std::uint8_t* row = s.u8_row(i);
      for (std::size_t q = 0; q < s.view().stored_row_elements(); ++q)
        row[q] = static_cast<std::uint8_t>(code(rng));
    }
    return s;
  }
  Stack s = Stack::in_memory(n, w, h, dtype, std::move(index));
  for (int i = 0; i < n; ++i) {
    Image img(w, h, 3);
    for (float& v : img.data) v = u(rng);
    s.set_image(i, img);
  }
  return s;
}

FrameWeights random_frame_weights(int k, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Weights w;
  w.rotations = k;
  w.lights = n;
  w.angles_deg.assign(static_cast<std::size_t>(k), 0.0);
  w.w.resize(static_cast<std::size_t>(k) * n * 3);
  for (double& v : w.w) v = u(rng);
  return frame_weights(w, {});
}

/// Every pixel whose index is not a multiple of 3 or 5 (irregular gaps, ascending).
std::vector<std::uint32_t> sparse_pixels(int w, int h) {
  std::vector<std::uint32_t> index;
  for (std::uint32_t q = 0; q < static_cast<std::uint32_t>(w * h); ++q)
    if (q % 3 != 0 && q % 5 != 0) index.push_back(q);
  return index;
}

/// The number of values of relight_frames(tiling) that differ from the loop's by more than
/// 2e-6 relative (or are not exactly 0 outside a compacted stack's pixels), and checks that
/// the frames come in order, each once.
int mismatches(const StackView& s, const FrameWeights& fw, const RelightTiling& tiling) {
  const std::size_t row = s.row_elements();
  std::vector<float> loop(row);
  int bad = 0, next = 0;
  relight_frames(s, fw, tiling, [&](int first, int count, const float* f) {
    CHECK(first == next);
    next = first + count;
    for (int b = 0; b < count; ++b) {
      relight_frame_loop(s, fw, first + b, loop.data());
      for (std::size_t q = 0; q < row; ++q) {
        const float g = f[static_cast<std::size_t>(b) * row + q], l = loop[q];
        if (!(std::abs(g - l) <= 2e-6f * std::max(1.0f, std::abs(l)))) ++bad;
      }
    }
  });
  CHECK(next == fw.frames);
  return bad;
}

}  // namespace

TEST_CASE("relight tiled: equals the loop for f32/f16/u8, compacted/full, odd tiles, K = 1") {
  const int n = 13, w = 19, h = 11;  // 209 pixels; the sparse mask keeps 111 (prime-ish)
  const auto index = sparse_pixels(w, h);
  REQUIRE(index.size() == 111);
  for (io::DType dtype : {io::DType::f32, io::DType::f16, io::DType::u8})
    for (bool compacted : {false, true}) {
      CAPTURE(static_cast<int>(dtype));
      CAPTURE(compacted);
      const Stack stack =
          random_stack(n, w, h, dtype, compacted ? index : std::vector<std::uint32_t>{}, 21);
      const StackView v = stack.view();
      REQUIRE(v.compacted() == compacted);
      for (int k : {1, 9}) {
        CAPTURE(k);
        const FrameWeights fw = random_frame_weights(k, n, 22);
        // Tiles of 7 (dividing neither 209 nor 111), one tile for everything, single pixels;
        // blocks of one frame, 4 frames and all; 1 and 3 workers.
        for (std::size_t tile : {std::size_t{7}, std::size_t{1000}, std::size_t{1}})
          for (std::size_t frames : {std::size_t{1}, std::size_t{4}, std::size_t{100}})
            for (int threads : {1, 3}) {
              CAPTURE(tile);
              CAPTURE(frames);
              CAPTURE(threads);
              RelightTiling t;
              t.block_bytes = frames * v.stored_row_elements() * sizeof(float);
              t.tile_pixels = tile;
              t.threads = threads;
              CHECK(mismatches(v, fw, t) == 0);
            }
        // The defaults.
        CHECK(mismatches(v, fw, RelightTiling{}) == 0);
      }
    }
}

TEST_CASE("relight: a u8 stack's frames are those of the f32 stack of its values") {
  const int n = 17, w = 31, h = 9;
  for (bool compacted : {false, true}) {
    CAPTURE(compacted);
    const auto index = compacted ? sparse_pixels(w, h) : std::vector<std::uint32_t>{};
    const Stack codes = random_stack(n, w, h, io::DType::u8, index, 41);
    Stack floats = Stack::in_memory(n, w, h, io::DType::f32, index);
    const StackView c = codes.view();
    c.widen(0, static_cast<std::size_t>(n) * c.stored_row_elements(), floats.f32_row(0));
    const FrameWeights fw = random_frame_weights(6, n, 42);
    // The default tiling (the pipeline's), and odd tiles.
    for (std::size_t tile : {std::size_t{0}, std::size_t{7}}) {
      RelightTiling t;
      t.tile_pixels = tile;
      std::vector<float> a, b;
      auto keep = [](std::vector<float>& into, std::size_t row) {
        return [&into, row](int, int count, const float* f) {
          into.insert(into.end(), f, f + static_cast<std::size_t>(count) * row);
        };
      };
      relight_frames(c, fw, t, keep(a, c.row_elements()));
      relight_frames(floats.view(), fw, t, keep(b, c.row_elements()));
      REQUIRE(a.size() == b.size());
      CHECK(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
    }
    CHECK(mismatches(c, fw, RelightTiling{}) == 0);
  }
}

TEST_CASE("relight tiled: a wrong weight is caught (the comparison can fail)") {
  const int n = 5, w = 8, h = 6;
  const Stack stack = random_stack(n, w, h, io::DType::f32, {}, 31);
  FrameWeights fw = random_frame_weights(3, n, 32);
  FrameWeights off = fw;
  off.plane[1][2 * n + 4] *= 1.001f;  // frame 2, light 4, green: 0.1% heavier
  const std::size_t row = stack.view().row_elements();
  std::vector<float> loop(row);
  relight_frame_loop(stack.view(), off, 2, loop.data());
  int bad = 0;
  RelightTiling t;
  t.tile_pixels = 5;
  relight_frames(stack.view(), fw, t, [&](int first, int count, const float* f) {
    for (int b = 0; b < count; ++b)
      if (first + b == 2)
        for (std::size_t q = 0; q < row; ++q)
          if (std::abs(f[b * row + q] - loop[q]) > 2e-6f * std::max(1.0f, std::abs(loop[q]))) ++bad;
  });
  CHECK(bad > 0);
}

TEST_CASE("relight tiled: frames per block are bounded by the block and rounded to 4s") {
  const Stack stack = Stack::in_memory(3, 4, 2, io::DType::f16, {1, 2, 5});
  const StackView v = stack.view();
  const std::size_t frame = v.stored_row_elements() * sizeof(float);  // 36 bytes
  CHECK(frames_per_block(v, 100, 0) == 1);
  CHECK(frames_per_block(v, 100, 7 * frame) == 7);
  CHECK(frames_per_block(v, 100, 11 * frame + 3) == 8);
  CHECK(frames_per_block(v, 5, 11 * frame) == 5);
}

}  // namespace tiled_cases
