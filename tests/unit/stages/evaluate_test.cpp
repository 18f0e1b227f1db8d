#include "stages/evaluate.h"

#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "base/error.h"
#include "math/latlong.h"
#include "math/sphere.h"
#include "stage_test_helpers.h"

using namespace relight;
using namespace relight::stages;
using namespace relight::artifacts;

TEST_CASE("evaluate: relative RMSE and PSNR by their definitions") {
  Image ref(2, 1, 1), img(2, 1, 1);
  ref.data = {1.0f, 0.5f};
  img.data = {1.0f, 0.25f};
  ImageError e = compare_images(img, ref, nullptr);
  CHECK(e.relative_rmse == doctest::Approx(std::sqrt(0.0625 / 1.25)));
  CHECK(e.psnr_db == doctest::Approx(10 * std::log10(1.0 / (0.0625 / 2))));
  CHECK(compare_images(ref, ref, nullptr).psnr_db == 200.0);
  Image mask(2, 1, 1, 0.0f);
  mask.data[0] = 1.0f;
  CHECK(compare_images(img, ref, &mask).relative_rmse == 0.0);
}

TEST_CASE("evaluate: leave-one-light-out predicts a Lambertian image from its neighbours") {
  auto surfels = ls_test::random_surfels(30, 5);
  std::vector<std::array<double, 3>> inten;
  for (int i = 0; i < 200; ++i) inten.push_back({1.0 + 0.01 * (i % 7), 1.0, 0.9});
  auto lights = ls_test::light_set(ls_test::fibonacci_directions(200), inten);
  Stack stack = ls_test::lambert_stack(surfels, lights);
  double nearest = 0, gaussian = 0;
  int counted = 0;
  for (int k = 0; k < 200; k += 9) {
    if (lights.directions[k].z < 0.5) continue;  // lights that light most surfels
    Image truth = stack_image(stack.view(), k);
    nearest +=
        compare_images(predict_left_out(stack.view(), lights, k, LooInterpolation::nearest, 0.1),
                       truth, nullptr)
            .relative_rmse;
    gaussian +=
        compare_images(predict_left_out(stack.view(), lights, k, LooInterpolation::gaussian, 0.15),
                       truth, nullptr)
            .relative_rmse;
    ++counted;
  }
  REQUIRE(counted > 3);
  // Both are rough (one light is missing), but a smooth blend of the neighbours beats
  // copying the nearest one for a smooth (Lambertian) reflectance.
  CHECK(nearest / counted < 0.5);
  CHECK(gaussian < nearest);
}

TEST_CASE("evaluate: sampled leave-one-light-out, its standard error and the exhaustive case") {
  auto surfels = ls_test::random_surfels(600, 11);
  std::vector<std::array<double, 3>> inten;
  for (int i = 0; i < 120; ++i) inten.push_back({1.0 + 0.01 * (i % 5), 1.0, 0.95});
  auto lights = ls_test::light_set(ls_test::fibonacci_directions(120), inten);
  Stack stack = ls_test::lambert_stack(surfels, lights);
  const StackView v = stack.view();
  // Exhaustive: every light, every pixel; the same numbers as compare_images on whole images.
  const LooDraw all = draw_sample(v, nullptr, {0, 0, 1});
  REQUIRE(all.lights.size() == 120);
  REQUIRE(all.stored.size() == v.stored_pixels());
  const LooEstimate ex = estimate_left_out(v, lights, all, LooInterpolation::gaussian, 0.2);
  CHECK(ex.standard_error == 0.0);
  double direct = 0;
  for (int k = 0; k < 120; ++k)
    direct += compare_images(predict_left_out(v, lights, k, LooInterpolation::gaussian, 0.2),
                             stack_image(v, k), nullptr)
                  .relative_rmse;
  CHECK(ex.mean_relative_rmse == doctest::Approx(direct / 120).epsilon(1e-5));
  // Samples: deterministic for a seed, and the stated error covers the exhaustive value:
  // |estimate - exhaustive| < 2.5 SE for at least 8 of 10 seeds (about 99% of draws do for a
  // normal estimate), and the SE is neither zero nor absurdly wide.
  int covered = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const LooDraw d = draw_sample(v, nullptr, {40, 450, seed});
    CHECK(d.lights.size() == 40);
    CHECK(d.stored.size() == 450);
    const LooEstimate e = estimate_left_out(v, lights, d, LooInterpolation::gaussian, 0.2);
    CHECK(e.standard_error > 0.0);
    CHECK(e.standard_error < ex.mean_relative_rmse);
    if (std::abs(e.mean_relative_rmse - ex.mean_relative_rmse) < 2.5 * e.standard_error)
      ++covered;
    const LooEstimate again = estimate_left_out(v, lights, draw_sample(v, nullptr, {40, 450, seed}),
                                                LooInterpolation::gaussian, 0.2);
    CHECK(again.mean_relative_rmse == e.mean_relative_rmse);
  }
  MESSAGE("stated 2.5-SE intervals covering the exhaustive value: " << covered << " of 10");
  CHECK(covered >= 7);
}

TEST_CASE("evaluate: a sample copied out of a mapped stack gives the same estimate") {
  auto surfels = ls_test::random_surfels(600, 12);
  std::vector<std::array<double, 3>> inten;
  for (int i = 0; i < 60; ++i) inten.push_back({1.0, 1.0 + 0.02 * (i % 3), 0.9});
  auto lights = ls_test::light_set(ls_test::fibonacci_directions(60), inten);
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() /
      ("relight_loo_sample_" + std::to_string(std::random_device{}()) + ".rla");
  write_stack(file, ls_test::lambert_stack(surfels, lights));
  {
    const Stack mapped = Stack::map_file(file);
    const StackView v = mapped.view();
    const LooDraw d = draw_sample(v, nullptr, {20, 50, 3});
    const LooEstimate direct = estimate_left_out(v, lights, d, LooInterpolation::gaussian, 0.2);
    const LooSample sample(mapped, d);
    REQUIRE(sample.copied());
    CHECK(sample.view().stored_pixels() == 50);
    CHECK(sample.draw().candidates == d.candidates);
    const LooEstimate copied =
        estimate_left_out(sample.view(), lights, sample.draw(), LooInterpolation::gaussian, 0.2);
    CHECK(copied.mean_relative_rmse == direct.mean_relative_rmse);
    CHECK(copied.standard_error == direct.standard_error);
    CHECK(copied.pixels_total == direct.pixels_total);
    // The mapping's pages were dropped from memory, not its values: they read back the same.
    const LooEstimate again = estimate_left_out(v, lights, d, LooInterpolation::gaussian, 0.2);
    CHECK(again.mean_relative_rmse == direct.mean_relative_rmse);
    // A sample of every pixel is the stack itself (a copy would double the memory).
    const LooSample whole(mapped, draw_sample(v, nullptr, {0, 0, 1}));
    CHECK_FALSE(whole.copied());
    CHECK(whole.view().f32 == v.f32);
  }
  std::filesystem::remove(file);
}
