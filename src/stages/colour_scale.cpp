#include "stages/colour_scale.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"
#include "stages/params.h"

namespace relight::stages {

std::array<double, 3> patch_mean(const Image& image, PixelRect r) {
  if (r.w <= 0 || r.h <= 0 || r.x < 0 || r.y < 0 || r.x + r.w > image.width ||
      r.y + r.h > image.height)
    fail(
        "colour_scale: patch [{}, {}, {}, {}] must be a non-empty rectangle inside the {}x{} "
        "image",
        r.x, r.y, r.w, r.h, image.width, image.height);
  std::array<double, 3> sum{0.0, 0.0, 0.0};
  for (int y = r.y; y < r.y + r.h; ++y)
    for (int x = r.x; x < r.x + r.w; ++x)
      for (int c = 0; c < 3; ++c) {
        const float v = image.at(x, y, image.channels >= 3 ? c : 0);
        if (!std::isfinite(v)) fail("colour_scale: patch pixel ({}, {}) is not finite", x, y);
        sum[static_cast<std::size_t>(c)] += v;
      }
  const double n = static_cast<double>(r.w) * r.h;
  return {sum[0] / n, sum[1] / n, sum[2] / n};
}

std::array<double, 3> colour_scale_factors(const std::array<double, 3>& reference_mean,
                                           const std::array<double, 3>& tinted_mean) {
  static constexpr const char* kNames[3] = {"red", "green", "blue"};
  std::array<double, 3> alpha{};
  for (std::size_t c = 0; c < 3; ++c) {
    if (!(tinted_mean[c] > 0.0))
      fail(
          "colour_scale: the wall patch of the tinted condition has mean {} in the {} channel; "
          "expected a positive value (is the patch on the lit wall?)",
          tinted_mean[c], kNames[c]);
    if (reference_mean[c] < 0.0)
      fail("colour_scale: the reference patch has a negative {} mean ({})", kNames[c],
           reference_mean[c]);
    alpha[c] = reference_mean[c] / tinted_mean[c];
  }
  return alpha;
}

void scale_channels(Image& image, const std::array<double, 3>& factors) {
  const std::size_t ch = static_cast<std::size_t>(image.channels);
  const float grey = static_cast<float>((factors[0] + factors[1] + factors[2]) / 3.0);
  for (std::size_t p = 0; p < image.pixel_count(); ++p) {
    if (ch < 3) {
      image.data[p * ch] *= grey;
      continue;
    }
    for (std::size_t c = 0; c < 3; ++c) image.data[p * ch + c] *= static_cast<float>(factors[c]);
  }
}

namespace {
constexpr SlotDecl kColourScaleInputs[] = {
    {"tinted", Arity::one, ArtifactType::image},
    {"reference", Arity::one, ArtifactType::image},
    {"targets", Arity::many, ArtifactType::image},
    {"tinted_before", Arity::optional, ArtifactType::image},
};
constexpr OutputDecl kColourScaleOutputs[] = {
    {"scaled", "scaled_{}.exr", ArtifactType::image, false, true},
    {"report", "colour_scale.json", ArtifactType::table},
};
constexpr ParamDecl kColourScaleParams[] = {
    {.name = "rect",
     .type = ParamType::array,
     .doc = "[x, y, w, h] of the white-wall patch, pixels (planner, from colour_patches)."},
    {.name = "patch",
     .type = ParamType::text,
     .user = true,
     .doc = "Name of the colour patch to use (default: the capture's first).",
     .planner = true},
    {.name = "statistic",
     .type = ParamType::choice,
     .default_json = R"("mean")",
     .choices = "mean|median",
     .user = true,
     .doc = "How a patch's pixels are summarised: mean (what the stage computes: eq. 5.1-5.3; the "
            "planner refuses median).",
     .planner = true},
    {.name = "min_direct",
     .type = ParamType::number,
     .default_json = "0.02",
     .lo = 0.0,
     .hi = 1.0,
     .user = true,
     .doc = "With tinted_before: the least share of the patch's light (per channel) that must be "
            "the condition's own direct light for the colour to be measured; below it the "
            "factors are 1 and colour_scale.json says why."},
};
}  // namespace

RELIGHT_STAGE_KIND(colour_scale) = {"colour_scale",     2,
                                    kColourScaleInputs, kColourScaleOutputs,
                                    kColourScaleParams, run_colour_scale};

void run_colour_scale(const StageIO& io) {
  ParamReader p(relight_stage_kind_colour_scale, io.params);
  const nlohmann::json& rect = p.raw("rect");
  const double min_direct = p.number("min_direct");
  p.finish();
  if (!rect.is_array() || rect.size() != 4)
    fail("colour_scale: 'rect' must be [x, y, w, h] in pixels, found {}", rect.dump());
  PixelRect r;
  try {
    r = {rect[0].get<int>(), rect[1].get<int>(), rect[2].get<int>(), rect[3].get<int>()};
  } catch (const nlohmann::json::exception&) {
    fail("colour_scale: 'rect' must hold four integers, found {}", rect.dump());
  }
  const Image tinted = io::read_image(io.input("tinted"));
  const Image reference = io::read_image(io.input("reference"));
  const auto tm = patch_mean(tinted, r), rm = patch_mean(reference, r);
  nlohmann::json table = {{"reference_mean", rm}, {"tinted_mean", tm}};
  // The images are the subtracted ones (direct light only). When the condition's own light
  // does not reach the patch (what is left is noise around 0), its colour cannot be measured
  // there: the factors stay 1 (in probe units, the default, the weights cancel a per-channel
  // scale of image and probe alike), and the report says so.
  // A reference patch without light after subtraction (signed differences) cannot be
  // measured against either.
  bool measurable = rm[0] > 0.0 && rm[1] > 0.0 && rm[2] > 0.0;
  if (!io.input_list("tinted_before").empty()) {
    const auto before = patch_mean(io::read_image(io.input("tinted_before")), r);
    table["tinted_before_mean"] = before;
    for (int c = 0; c < 3; ++c) {
      const auto cc = static_cast<std::size_t>(c);
      if (!(tm[cc] > min_direct * std::abs(before[cc]))) measurable = false;
    }
  }
  std::array<double, 3> alpha{1.0, 1.0, 1.0};
  if (measurable) {
    alpha = colour_scale_factors(rm, tm);
  } else {
    table["unmeasured"] = fmt::format(
        "the condition's direct light holds less than {} of the wall patch's light in some "
        "channel, or the reference's holds none (patch means after subtraction: tinted {:.3g} "
        "{:.3g} {:.3g}, reference {:.3g} {:.3g} {:.3g}): the colour cannot be measured there, "
        "factors 1",
        min_direct, tm[0], tm[1], tm[2], rm[0], rm[1], rm[2]);
    std::fprintf(stderr, "warning: colour_scale: %s\n",
                 table["unmeasured"].get<std::string>().c_str());
  }
  table["factors"] = alpha;
  const auto& targets = io.input_list("targets");
  for (std::size_t k = 0; k < targets.size(); ++k) {
    Image im = io::read_image(targets[k]);
    scale_channels(im, alpha);
    io::write_image(io.output(fmt::format("scaled_{}.exr", k)), im);
  }
  write_file_atomic(io.output("colour_scale.json"), table.dump(2) + "\n");
}

}  // namespace relight::stages
