#include "stages/integrate.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "math/latlong.h"
#include "stages/integrate.h"
#include "stages/voronoi.h"
#include "stage_test_helpers.h"

using namespace relight;
using namespace relight::stages;
using namespace relight::artifacts;

namespace {

double weight_sum(const Weights& w, int k, int c) {
  double s = 0;
  for (int i = 0; i < w.lights; ++i) s += w.at(k, i, c);
  return s;
}

/// Largest |a - b| over all weights divided by the largest weight of b.
double max_relative_difference(const Weights& a, const Weights& b) {
  double m = 0, d = 0;
  for (std::size_t q = 0; q < a.w.size(); ++q) {
    d = std::max(d, std::abs(a.w[q] - b.w[q]));
    m = std::max(m, std::abs(b.w[q]));
  }
  return d / m;
}

}  // namespace

TEST_CASE("integrate: point weights of a constant map are the cells' solid angles") {
  auto lights = ls_test::light_set(ls_test::fibonacci_directions(20));
  Image env(64, 32, 3, 2.0f);
  Weights w = integrate_weights(env, lights, {0.0}, {});
  CellMap cells = voronoi_cells(lights.directions, 64, 32);
  auto sr = math::latlong_row_solid_angles(64, 32);
  std::vector<double> area(20, 0.0);
  for (int j = 0; j < 32; ++j)
    for (int i = 0; i < 64; ++i) area[cells.at(i, j)] += sr[j];
  for (int i = 0; i < 20; ++i) CHECK(w.at(0, i, 1) == doctest::Approx(2.0 * area[i]));
  for (int c = 0; c < 3; ++c)
    CHECK(weight_sum(w, 0, c) == doctest::Approx(2.0 * 4.0 * math::kPi).epsilon(1e-9));
}

TEST_CASE("integrate: intensities divide by default, multiply as the thesis, or are ignored") {
  std::vector<std::array<double, 3>> inten(12, {2.0, 4.0, 0.5});
  auto lights = ls_test::light_set(ls_test::fibonacci_directions(12), inten);
  Image env = ls_test::smooth_env(32, 16);
  IntegrateOptions o;
  o.intensities = IntensityUse::ignore;
  Weights plain = integrate_weights(env, lights, {0.0}, o);
  o.intensities = IntensityUse::divide;
  Weights div = integrate_weights(env, lights, {0.0}, o);
  o.intensities = IntensityUse::multiply;
  Weights mul = integrate_weights(env, lights, {0.0}, o);
  for (int i = 0; i < 12; ++i) {
    CHECK(div.at(0, i, 0) == doctest::Approx(plain.at(0, i, 0) / 2.0));
    CHECK(div.at(0, i, 1) == doctest::Approx(plain.at(0, i, 1) / 4.0));
    CHECK(mul.at(0, i, 2) == doctest::Approx(plain.at(0, i, 2) * 0.5));
  }
}

TEST_CASE("integrate: rotating the directions equals rotating the map") {
  auto lights = ls_test::light_set(ls_test::fibonacci_directions(25));
  Image env = ls_test::smooth_env(64, 32);
  for (auto kind : {IntegrationKind::point, IntegrationKind::gaussian_pixel,
                    IntegrationKind::gaussian_angular}) {
    IntegrateOptions o;
    o.kind = kind;
    o.pixel_variance = 20.0;
    o.angular_sigma = 0.3;
    // Whole-pixel shifts (multiples of 360/64 degrees, negative too): exactly the same sums.
    std::vector<double> whole = {0.0, 5.625, 90.0, 185.625, -33.75};
    Weights a = integrate_weights(env, lights, whole, o);
    Weights b = weights_rotating_map(env, lights, whole, o);
    CHECK(max_relative_difference(a, b) < 1e-5);
    // Fractional shifts: the map path interpolates, so they agree to the interpolation error.
    std::vector<double> frac = {1.0, 47.0, 200.5};
    Weights c = integrate_weights(env, lights, frac, o);
    Weights d = weights_rotating_map(env, lights, frac, o);
    CHECK(max_relative_difference(c, d) < 0.1);
    // ... and both are far from the unrotated weights, so the check above is not vacuous.
    Weights z = integrate_weights(env, lights, {0.0, 0.0, 0.0}, o);
    CHECK(max_relative_difference(z, d) > 0.3);
  }
}

TEST_CASE("integrate: a rotation by 360 degrees reproduces rotation 0") {
  auto lights = ls_test::light_set(ls_test::fibonacci_directions(30));
  Image env = ls_test::smooth_env(60, 30);
  Weights w = integrate_weights(env, lights, {0.0, 360.0, 7.3, 367.3}, {});
  for (int i = 0; i < w.lights; ++i)
    for (int c = 0; c < 3; ++c) {
      CHECK(w.at(1, i, c) == doctest::Approx(w.at(0, i, c)).epsilon(1e-9));
      CHECK(w.at(3, i, c) == doctest::Approx(w.at(2, i, c)).epsilon(1e-6));
    }
  CHECK(max_relative_difference(w, integrate_weights(env, lights, {0.0, 0.0, 0.0, 0.0}, {})) >
        0.05);
}

TEST_CASE("integrate: a Gaussian of huge variance approaches point integration") {
  auto lights = ls_test::light_set(ls_test::fibonacci_directions(40));
  Image env = ls_test::smooth_env(64, 32);
  Weights point = integrate_weights(env, lights, {0.0, 30.0}, {});
  IntegrateOptions o;
  o.kind = IntegrationKind::gaussian_pixel;
  double previous = 1e9;
  for (double variance : {30.0, 3000.0, 3e7}) {
    o.pixel_variance = variance;
    Weights g = integrate_weights(env, lights, {0.0, 30.0}, o);
    double diff = max_relative_difference(g, point);
    CHECK(diff < previous);
    previous = diff;
  }
  CHECK(previous < 1e-5);
  o.kind = IntegrationKind::gaussian_angular;
  o.angular_sigma = 1e3;
  CHECK(max_relative_difference(integrate_weights(env, lights, {0.0, 30.0}, o), point) < 1e-5);
  o.angular_sigma = 0.1;  // a narrow one really weights the cells' radiance differently
  CHECK(max_relative_difference(integrate_weights(env, lights, {0.0, 30.0}, o), point) > 0.05);
}

TEST_CASE("integrate: the Gaussians keep a constant map's energy, cell by cell, at any width") {
  // Issue 14: gaussian_angular at 6 deg made frames 1.3-1.44x too dark and gaussian_pixel kept
  // a 1 / (2 pi var) factor (1900x at variance 300). A constant map must integrate to the
  // point weights (each cell's solid angle) whatever the kernel: tiny and huge widths, lights
  // at the poles, on the seam and between pixels.
  std::vector<math::Vec3> dirs = ls_test::fibonacci_directions(12, 0.3);
  dirs[0] = {0, 1, 0};                                    // north pole
  dirs[1] = {0, -1, 0};                                   // south pole
  dirs[2] = {0, 0, -1};                                   // the seam (phi = +-pi)
  dirs[3] = math::normalize(math::Vec3{0.01, 0.2, -1.0});  // next to the seam
  auto lights = ls_test::light_set(dirs);
  Image env(96, 48, 3, 3.0f);
  const Weights point = integrate_weights(env, lights, {0.0, 7.5}, {});
  for (double sigma_deg : {0.01, 1.0, 6.0, 12.0, 40.0, 180.0}) {
    IntegrateOptions o;
    o.kind = IntegrationKind::gaussian_angular;
    o.angular_sigma = sigma_deg * math::kPi / 180.0;
    const Weights g = integrate_weights(env, lights, {0.0, 7.5}, o);
    CAPTURE(sigma_deg);
    CHECK(max_relative_difference(g, point) < 1e-5);
    CHECK(weight_sum(g, 1, 0) == doctest::Approx(3.0 * 4.0 * math::kPi).epsilon(1e-5));
  }
  for (double variance : {1e-4, 1.0, 300.0, 1e9}) {
    IntegrateOptions o;
    o.kind = IntegrationKind::gaussian_pixel;
    o.pixel_variance = variance;
    const Weights g = integrate_weights(env, lights, {0.0, 7.5}, o);
    CAPTURE(variance);
    CHECK(max_relative_difference(g, point) < 1e-5);
    CHECK(weight_sum(g, 0, 2) == doctest::Approx(3.0 * 4.0 * math::kPi).epsilon(1e-5));
  }
}

TEST_CASE("integrate: a tiny Gaussian takes the radiance at the light, times the cell") {
  // Two lights at the poles: each cell is a hemisphere. A map bright only in the pixels next
  // to the north pole: a kernel far below a pixel gives the north cell that pixel's radiance
  // times its whole solid angle (2 pi), never 0 or NaN.
  auto lights = ls_test::light_set({{0, 1, 0}, {0, -1, 0}});
  Image env(64, 32, 3, 1.0f);
  for (int i = 0; i < 64; ++i)
    for (int c = 0; c < 3; ++c) env.at(i, 0, c) = 5.0f;
  IntegrateOptions o;
  o.kind = IntegrationKind::gaussian_angular;
  o.angular_sigma = 1e-6;
  const Weights w = integrate_weights(env, lights, {0.0}, o);
  CHECK(w.at(0, 0, 0) == doctest::Approx(5.0 * 2.0 * math::kPi).epsilon(1e-5));
  CHECK(w.at(0, 1, 0) == doctest::Approx(2.0 * math::kPi).epsilon(1e-5));
}

TEST_CASE("integrate: both Gaussians treat a light on the seam like one facing the camera") {
  // A constant map is invariant under a half turn, so the weights of a light set and of the
  // same set turned by 180 degrees (which moves +z onto the -z seam) must match light by light.
  auto dirs = ls_test::fibonacci_directions(16, 0.0);
  dirs[0] = {0, 0, 1};
  std::vector<math::Vec3> turned;
  for (auto d : dirs) turned.push_back(math::rotate_y(d, math::kPi));
  Image env(64, 32, 3, 1.0f);
  for (auto kind : {IntegrationKind::gaussian_pixel, IntegrationKind::gaussian_angular}) {
    IntegrateOptions o;
    o.kind = kind;
    o.pixel_variance = 30.0;
    o.angular_sigma = 0.3;
    Weights a = integrate_weights(env, ls_test::light_set(dirs), {0.0}, o);
    Weights b = integrate_weights(env, ls_test::light_set(turned), {0.0}, o);
    CHECK(max_relative_difference(a, b) < 1e-4);
  }
}

TEST_CASE("integrate: weights write and read back") {
  auto lights = ls_test::light_set(ls_test::fibonacci_directions(5));
  Weights w = integrate_weights(ls_test::smooth_env(16, 8), lights, {0.0, 90.0}, {});
  auto dir = std::filesystem::temp_directory_path() / "ls_weights_test";
  std::filesystem::create_directories(dir);
  write_weights(dir, w);
  Weights r = read_weights(dir / "weights.rla", dir / "weights.json");
  CHECK(r.rotations == 2);
  CHECK(r.angles_deg[1] == 90.0);
  CHECK(r.at(1, 4, 2) == doctest::Approx(w.at(1, 4, 2)).epsilon(1e-6));
  std::filesystem::remove_all(dir);
}

TEST_CASE("integrate: lights of one direction share their cell, skipped lights weigh 0") {
  // A map with structure (a bright patch and a gradient), so the cells' weights differ.
  Image env(64, 32, 3, 0.0f);
  for (int j = 0; j < 32; ++j)
    for (int i = 0; i < 64; ++i)
      for (int c = 0; c < 3; ++c)
        env.at(i, j, c) = 0.1f + 0.02f * static_cast<float>(i) * (c + 1) +
                          ((i > 20 && i < 26 && j > 8 && j < 12) ? 50.0f : 0.0f);
  const std::vector<math::Vec3> dirs = ls_test::fibonacci_directions(12);
  const LightSet base = ls_test::light_set(dirs);
  // Light 3 repeated at the end (the same picture twice): merged.
  std::vector<math::Vec3> with_repeat = dirs;
  with_repeat.push_back(dirs[3]);
  const LightSet repeat = ls_test::light_set(with_repeat);
  REQUIRE(same_direction_groups(repeat).size() == 1);
  CHECK(same_direction_groups(repeat)[0] == std::vector<std::size_t>{3, 12});
  for (const bool rotating : {false, true}) {
    const std::vector<double> angles{0.0, 37.5};
    const Weights w1 = rotating ? weights_rotating_map(env, base, angles, {})
                                : integrate_weights(env, base, angles, {});
    const Weights w2 = rotating ? weights_rotating_map(env, repeat, angles, {})
                                : integrate_weights(env, repeat, angles, {});
    REQUIRE(w2.lights == 13);
    for (int k = 0; k < 2; ++k)
      for (int c = 0; c < 3; ++c) {
        CHECK(w1.at(k, 3, c) > 0.0);
        CHECK(w2.at(k, 3, c) == doctest::Approx(0.5 * w1.at(k, 3, c)));
        CHECK(w2.at(k, 12, c) == doctest::Approx(0.5 * w1.at(k, 3, c)));
        for (int i = 0; i < 12; ++i)
          if (i != 3) CHECK(w2.at(k, i, c) == doctest::Approx(w1.at(k, i, c)));
      }
  }
  // Light 5 skipped: weight 0, its cell goes to its neighbours, the same as the set without it.
  LightSet skipped = base;
  skipped.skipped.assign(12, false);
  skipped.skipped[5] = true;
  std::vector<math::Vec3> without = dirs;
  without.erase(without.begin() + 5);
  const Weights ws = integrate_weights(env, skipped, {0.0, 90.0}, {});
  const Weights wo = integrate_weights(env, ls_test::light_set(without), {0.0, 90.0}, {});
  for (int k = 0; k < 2; ++k)
    for (int c = 0; c < 3; ++c) {
      CHECK(ws.at(k, 5, c) == 0.0);
      for (int i = 0; i < 12; ++i)
        if (i != 5) CHECK(ws.at(k, i, c) == doctest::Approx(wo.at(k, i < 5 ? i : i - 1, c)));
    }
  const CellMap cells = voronoi_cells(skipped, 64, 32);
  CHECK(std::count(cells.cell.begin(), cells.cell.end(), 5) == 0);
}
