// The simulate stage (thesis 6.2): a dense capture relit under an office probe.
#include "stages/simulate.h"

#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>

#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"
#include "math/latlong.h"
#include "stages/evaluate.h"
#include "stages/light_directions.h"
#include "stages/stack.h"
#include "stages/voronoi.h"

using namespace relight;
using namespace relight::stages;
using namespace relight::artifacts;
namespace fs = std::filesystem;

namespace {

constexpr int kW = 32, kH = 16;  // probe size
constexpr int kIw = 8, kIh = 6;  // image size

/// Lights through the centres of chosen pixels of a kW x kH map, with unequal intensities.
LightSet pixel_lights(const std::vector<std::array<int, 2>>& pixels) {
  LightSet s;
  for (std::size_t k = 0; k < pixels.size(); ++k) {
    s.directions.push_back(math::latlong_pixel_direction(pixels[k][0], pixels[k][1], kW, kH));
    s.intensities.push_back({1.0 + 0.5 * k, 2.0 - 0.3 * k, 0.7 + 0.1 * k});
  }
  return s;
}

const std::vector<std::array<int, 2>> kPixels = {{3, 2}, {10, 5}, {17, 8}, {25, 11}, {30, 14}};

Stack random_stack(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.05f, 1.0f);
  Stack s = Stack::in_memory(n, kIw, kIh, io::DType::f32);
  for (int i = 0; i < n; ++i) {
    Image img(kIw, kIh, 3);
    for (float& v : img.data) v = u(rng);
    s.set_image(i, img);
  }
  return s;
}

/// A black probe but for one pixel, whose radiance x solid angle equals `energy` per channel.
Image one_pixel_probe(int i, int j, const std::array<double, 3>& energy) {
  Image p(kW, kH, 3);
  const double omega = math::latlong_pixel_solid_angle(j, kW, kH);
  for (int c = 0; c < 3; ++c) p.at(i, j, c) = static_cast<float>(energy[c] / omega);
  return p;
}

double max_abs_diff(const Image& a, const Image& b) {
  REQUIRE(a.same_size(b));
  REQUIRE(a.channels == b.channels);
  double m = 0;
  for (std::size_t q = 0; q < a.data.size(); ++q)
    m = std::max(m, static_cast<double>(std::abs(a.data[q] - b.data[q])));
  return m;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() /
                     ("relight_sim_" + name + "_" + std::to_string(std::random_device{}()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

}  // namespace

TEST_CASE("simulate: a probe lit only along light j's direction reproduces light j's image") {
  const LightSet lights = pixel_lights(kPixels);
  const Stack stack = random_stack(static_cast<int>(lights.directions.size()), 7);
  const StackView v = stack.view();
  for (IntegrationKind kind : {IntegrationKind::point, IntegrationKind::gaussian_angular}) {
    IntegrateOptions o;
    o.kind = kind;
    for (int j = 0; j < v.images; ++j) {
      CAPTURE(j);
      CAPTURE(static_cast<int>(kind));
      const auto& px = kPixels[static_cast<std::size_t>(j)];
      // Radiance x solid angle = the light's intensity: exactly the light-stage light.
      const Image probe = one_pixel_probe(px[0], px[1], lights.intensities[j]);
      const Image sim = simulate_under_probe(v, lights, probe, o);
      Image want = stack_image(v, j);
      if (kind != IntegrationKind::point) {
        // The Gaussian keeps each cell's energy (integrate.h): it weights the cell's radiance
        // by a kernel of mean 1 over the cell, so a light on its own direction, where the
        // kernel peaks, counts more than once: image j times one factor s > 1.
        double num = 0.0, den = 0.0;
        for (std::size_t q = 0; q < want.data.size(); ++q) {
          num += static_cast<double>(sim.data[q]) * want.data[q];
          den += static_cast<double>(want.data[q]) * want.data[q];
        }
        const double s = num / den;
        CHECK(s > 1.0);
        for (float& x : want.data) x = static_cast<float>(x * s);
      }
      CHECK(max_abs_diff(sim, want) < 1e-5 * (kind == IntegrationKind::point ? 1.0 : 50.0));
      // Twice the light gives twice the image; another light's image is not it.
      std::array<double, 3> twice = lights.intensities[j];
      for (double& x : twice) x *= 2.0;
      const Image sim2 = simulate_under_probe(v, lights, one_pixel_probe(px[0], px[1], twice), o);
      CHECK(compare_images(sim2, want, nullptr).relative_rmse ==
            doctest::Approx(1.0).epsilon(1e-4));
      const Image other = stack_image(v, (j + 1) % v.images);
      CHECK(compare_images(sim, other, nullptr).relative_rmse > 0.2);
    }
  }
}

TEST_CASE("simulate: linear in the probe, and a uniform probe sums every light's share") {
  const LightSet lights = pixel_lights(kPixels);
  const Stack stack = random_stack(static_cast<int>(lights.directions.size()), 11);
  const StackView v = stack.view();
  IntegrateOptions o;
  const Image a = one_pixel_probe(3, 2, {1.0, 2.0, 3.0});
  const Image b = one_pixel_probe(25, 11, {0.5, 0.25, 4.0});
  Image ab(kW, kH, 3);
  for (std::size_t q = 0; q < ab.data.size(); ++q) ab.data[q] = 2.0f * a.data[q] + b.data[q];
  const Image sa = simulate_under_probe(v, lights, a, o);
  const Image sb = simulate_under_probe(v, lights, b, o);
  const Image sab = simulate_under_probe(v, lights, ab, o);
  Image want(kIw, kIh, 3);
  for (std::size_t q = 0; q < want.data.size(); ++q) want.data[q] = 2.0f * sa.data[q] + sb.data[q];
  CHECK(max_abs_diff(sab, want) < 1e-5);

  // A uniform probe of radiance L: every light gets L x its cell's solid angle / I.
  Image uniform(kW, kH, 3);
  for (float& x : uniform.data) x = 0.25f;
  const Image su = simulate_under_probe(v, lights, uniform, o);
  const CellMap cells = voronoi_cells(lights.directions, kW, kH);
  std::vector<double> omega(lights.directions.size(), 0.0);
  for (int j = 0; j < kH; ++j)
    for (int i = 0; i < kW; ++i)
      omega[static_cast<std::size_t>(cells.at(i, j))] += math::latlong_pixel_solid_angle(j, kW, kH);
  Image expect(kIw, kIh, 3);
  for (int l = 0; l < v.images; ++l) {
    const Image img = stack_image(v, l);
    for (std::size_t q = 0; q < expect.data.size(); ++q)
      expect.data[q] +=
          static_cast<float>(0.25 * omega[static_cast<std::size_t>(l)] /
                             lights.intensities[static_cast<std::size_t>(l)][q % 3] * img.data[q]);
  }
  CHECK(compare_images(su, expect, nullptr).relative_rmse < 1e-5);
}

TEST_CASE("simulate: the stage writes one image per probe and names bad inputs") {
  const fs::path dir = fresh_dir("stage");
  const LightSet lights = pixel_lights(kPixels);
  const Stack stack = random_stack(static_cast<int>(lights.directions.size()), 3);
  write_stack(dir / "stack.rla", stack);
  write_file_atomic(dir / "directions.json", light_set_to_json(lights).dump());
  // Probe 0 along light 1; probe 1 along light 4, grey (1 channel), half its intensity.
  io::write_image(dir / "p0.exr",
                  one_pixel_probe(kPixels[1][0], kPixels[1][1], lights.intensities[1]));
  {
    const double energy =
        0.5 * (lights.intensities[4][0] + lights.intensities[4][1] + lights.intensities[4][2]) /
        3.0;
    Image grey(kW, kH, 1);
    grey.at(kPixels[4][0], kPixels[4][1], 0) =
        static_cast<float>(energy / math::latlong_pixel_solid_angle(kPixels[4][1], kW, kH));
    io::write_image(dir / "p1.exr", grey);
  }
  StageIO io;
  io.params = {{"conditions", {"window", "lamp"}}};
  io.inputs = {{"stack", {dir / "stack.rla"}},
               {"lights", {dir / "directions.json"}},
               {"probes", {dir / "p0.exr", dir / "p1.exr"}}};
  io.output_dir = dir / "out";
  fs::create_directories(io.output_dir);
  run_simulate(io);
  const StackView v = stack.view();
  const Image s0 = io::read_image(io.output(simulated_image_name(0)));
  CHECK(max_abs_diff(s0, stack_image(v, 1)) < 1e-5);
  const Image s1 = io::read_image(io.output(simulated_image_name(1)));
  Image want1 = stack_image(v, 4);
  const double mean_i =
      (lights.intensities[4][0] + lights.intensities[4][1] + lights.intensities[4][2]) / 3.0;
  for (std::size_t q = 0; q < want1.data.size(); ++q)
    want1.data[q] *= static_cast<float>(0.5 * mean_i / lights.intensities[4][q % 3]);
  CHECK(compare_images(s1, want1, nullptr).relative_rmse < 1e-5);
  const auto report = nlohmann::json::parse(read_file_text(io.output("simulate.json")));
  REQUIRE(report["conditions"].size() == 2);
  CHECK(report["conditions"][0]["id"] == "window");
  CHECK(report["conditions"][1]["image"] == simulated_image_name(1));
  CHECK(report["lights"] == 5);

  // Bad inputs: a probe that is not lat-long, a condition list of the wrong length.
  Image square(kH, kH, 3);
  io::write_image(dir / "square.exr", square);
  StageIO bad = io;
  bad.inputs["probes"] = {dir / "square.exr"};
  bad.params = nlohmann::json::object();
  CHECK_THROWS_WITH_AS(run_simulate(bad), doctest::Contains("square.exr"), UserError);
  bad = io;
  bad.params = {{"conditions", {"only_one"}}};
  CHECK_THROWS_WITH_AS(run_simulate(bad), doctest::Contains("one id per probe"), UserError);
  fs::remove_all(dir);
}
