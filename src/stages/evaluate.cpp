#include "stages/evaluate.h"

#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <cmath>

#include "artifacts/frames.h"
#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"
#include "math/resize.h"
#include "math/sphere.h"
#include "stages/image_scale.h"
#include "stages/params.h"
#include "stages/progress.h"
#include "stages/stack.h"
#include "stages/shared_params.h"

namespace relight::stages {

using artifacts::FrameSet;
using artifacts::LightSet;
using artifacts::read_frame_set;
using artifacts::read_light_set;
using artifacts::Stack;
using artifacts::stack_image;
using artifacts::StackView;

ImageError compare_images(const Image& image, const Image& reference, const Image* mask) {
  assert(image.same_size(reference) && image.channels == reference.channels);
  double se = 0, ref2 = 0, peak = 0;
  std::size_t count = 0;
  for (std::size_t q = 0; q < image.pixel_count(); ++q) {
    if (mask && mask->data[q] <= 0.5f) continue;
    for (int c = 0; c < image.channels; ++c) {
      const double a = image.data[q * image.channels + c];
      const double r = reference.data[q * image.channels + c];
      se += (a - r) * (a - r);
      ref2 += r * r;
      peak = std::max(peak, r);
      ++count;
    }
  }
  ImageError e;
  const double mse = count ? se / static_cast<double>(count) : 0.0;
  e.rmse = std::sqrt(mse);
  e.relative_rmse = ref2 > 0 ? std::sqrt(se / ref2) : e.rmse;
  e.psnr_db = mse > 0 && peak > 0 ? std::min(200.0, 10.0 * std::log10(peak * peak / mse)) : 200.0;
  return e;
}

Image predict_left_out(const StackView& stack, const LightSet& lights, int k,
                       LooInterpolation interpolation, double sigma_rad) {
  assert(stack.images >= 2 && k >= 0 && k < stack.images);
  const std::vector<double> w = left_out_weights(lights, k, interpolation, sigma_rad);
  Image out(stack.width, stack.height, 3, 0.0f);
  for (int j = 0; j < stack.images; ++j) {
    if (w[j] < 1e-12) continue;
    const Image x = stack_image(stack, j);
    for (std::size_t q = 0; q < out.pixel_count(); ++q)
      for (int c = 0; c < 3; ++c)
        out.data[q * 3 + c] += static_cast<float>(
            w[j] * x.data[q * 3 + c] * lights.intensities[k][c] / lights.intensities[j][c]);
  }
  return out;
}

namespace {

nlohmann::json error_json(const ImageError& e) {
  return {{"relative_rmse", e.relative_rmse}, {"psnr_db", e.psnr_db}, {"rmse", e.rmse}};
}

nlohmann::json summary(const std::vector<ImageError>& errors) {
  double rel = 0, psnr = 0, worst = 0;
  for (const auto& e : errors) {
    rel += e.relative_rmse;
    psnr += e.psnr_db;
    worst = std::max(worst, e.relative_rmse);
  }
  const double n = static_cast<double>(std::max<std::size_t>(errors.size(), 1));
  return {{"mean_relative_rmse", rel / n},
          {"mean_psnr_db", psnr / n},
          {"max_relative_rmse", worst},
          {"count", errors.size()}};
}

}  // namespace

namespace {
constexpr SlotDecl kEvaluateInputs[] = {
    {"frames", Arity::optional, ArtifactType::frames},
    {"truth", Arity::any, ArtifactType::image},
    {"mask", Arity::optional, ArtifactType::image},
    {"stack", Arity::optional, ArtifactType::stack},
    {"pixels", Arity::optional, ArtifactType::pixel_list},
    {"lights", Arity::optional, ArtifactType::directions},
};
constexpr OutputDecl kEvaluateOutputs[] = {
    {"metrics", "metrics.json", ArtifactType::table},
};
constexpr ParamDecl kEvaluateParams[] = {
    {.name = "mode",
     .type = ParamType::choice,
     .default_json = R"("truth")",
     .choices = "truth|leave_one_light_out",
     .doc = "Against ground truth, or leave one light out (light stage)."},
    kImageScaleParam,
    {.name = "interpolation",
     .type = ParamType::array,
     .default_json = R"(["nearest", "gaussian"])",
     .user = true,
     .doc = "Leave-one-light-out predictions: nearest and/or gaussian."},
    {.name = "sigma_deg",
     .type = ParamType::number,
     .default_json = R"(10)",
     .lo = 0.0,
     .hi = 180.0,
     .lo_open = true,
     .user = true,
     .doc = "Leave-one-light-out gaussian width, degrees."},
    {.name = "sample_lights",
     .type = ParamType::integer,
     .default_json = R"(64)",
     .lo = 0,
     .hi = 2147483647,
     .user = true,
     .doc = "Leave-one-light-out: lights sampled (0 = every light)."},
    {.name = "sample_pixels",
     .type = ParamType::integer,
     .default_json = R"(4096)",
     .lo = 0,
     .hi = 2147483647,
     .user = true,
     .doc = "Leave-one-light-out: object pixels sampled (0 = every pixel)."},
    {.name = "metrics",
     .type = ParamType::array,
     .default_json = R"(["rmse", "psnr"])",
     .user = true,
     .doc = "Which metrics to compute (every metric is always computed).",
     .planner = true},
};
}  // namespace

RELIGHT_STAGE_KIND(evaluate) = {"evaluate",      3,           kEvaluateInputs, kEvaluateOutputs,
                                kEvaluateParams, run_evaluate};

void run_evaluate(const StageIO& io) {
  ParamReader p(relight_stage_kind_evaluate, io.params);
  const std::string mode = p.choice("mode");
  // The image scale of the relit frames / the stack (render.image_scale): the capture's object
  // mask is reduced to it as the stack's was.
  const double scale = image_scale_param(p);
  nlohmann::json out;
  out["mode"] = mode;
  auto load_mask = [&](int w, int h, double s, const std::string& what) {
    if (io.input_list("mask").empty()) return Image();
    return working_object_mask(io.input("mask"), w, h, s, what);
  };
  if (mode == "truth") {
    p.finish();
    const FrameSet frames = read_frame_set(io.input("frames"));
    // The reference: one image per frame, or another frame set (a folder such as relight's
    // relit/, e.g. the dense method's frames in the simulated office room).
    std::vector<std::filesystem::path> truth = io.input_list("truth");
    if (truth.size() == 1 && std::filesystem::is_directory(truth[0]))
      truth = read_frame_set(truth[0]).files;
    if (truth.size() != frames.files.size())
      fail("evaluate: {} ground-truth images for {} frames", truth.size(), frames.files.size());
    // Frames at the reference's size are compared as they are. Frames at a reduced image scale
    // against a capture-resolution reference (the analytic truth) are compared honestly at the
    // reference's resolution: upsampled bilinearly, so the error includes what the resolution
    // loses (reported in "summary"); the comparison at the frames' own resolution (reference
    // reduced by the area filter) goes in "summary_at_frame_resolution".
    std::vector<ImageError> errors, errors_small;
    Image mask, mask_small;
    bool upsampled = false;
    out["frames"] = nlohmann::json::array();
    for (std::size_t k = 0; k < truth.size(); ++k) {
      const Image a = io::read_image(frames.files[k]);
      Image r = io::read_image(truth[k]);
      const bool reduced = a.width == math::scaled_extent(r.width, scale) &&
                           a.height == math::scaled_extent(r.height, scale);
      if ((!a.same_size(r) && (scale == 1.0 || !reduced)) || a.channels != r.channels)
        fail("{}: ground truth is {}x{}x{}, the frame {} is {}x{}x{}{}", truth[k].string(), r.width,
             r.height, r.channels, frames.files[k].string(), a.width, a.height, a.channels,
             scale == 1.0 ? std::string()
                          : fmt::format(" (expected the truth's size or, at image scale {}, {}x{})",
                                        scale, math::scaled_extent(r.width, scale),
                                        math::scaled_extent(r.height, scale)));
      upsampled = !a.same_size(r);
      if (k == 0 && upsampled) {
        mask = load_mask(r.width, r.height, 1.0, "ground-truth images");
        mask_small = load_mask(a.width, a.height, scale, "relit frames");
      } else if (k == 0) {
        mask = load_mask(a.width, a.height, scale, "relit frames");
      }
      auto j = nlohmann::json::object();
      if (upsampled) {
        errors.push_back(compare_images(math::resize_bilinear(a, r.width, r.height), r,
                                        mask.empty() ? nullptr : &mask));
        errors_small.push_back(compare_images(a, math::resize_area(r, a.width, a.height),
                                              mask_small.empty() ? nullptr : &mask_small));
        j = error_json(errors.back());
        j["at_frame_resolution"] = error_json(errors_small.back());
      } else {
        errors.push_back(compare_images(a, r, mask.empty() ? nullptr : &mask));
        j = error_json(errors.back());
      }
      j["frame"] = k;
      j["angle_deg"] = frames.angles_deg[k];
      out["frames"].push_back(j);
      if (k == 0)
        out["resolution"] = {
            {"frames", {a.width, a.height}},
            {"reference", {r.width, r.height}},
            {"image_scale", scale},
            {"compared_at", upsampled ? "reference (frames upsampled bilinearly)" : "frames"}};
    }
    out["summary"] = summary(errors);
    if (upsampled) out["summary_at_frame_resolution"] = summary(errors_small);
  } else {
    std::vector<std::string> methods = {"nearest", "gaussian"};
    const auto& m = p.raw("interpolation");
    if (!m.is_null()) {
      methods.clear();
      if (!m.is_array() || m.empty())
        fail("evaluate: 'interpolation' must be a list of nearest, gaussian; found {}", m.dump());
      for (const auto& v : m) {
        if (!v.is_string() || (v != "nearest" && v != "gaussian"))
          fail("evaluate: 'interpolation' entries must be nearest or gaussian, found {}", v.dump());
        methods.push_back(v.get<std::string>());
      }
    }
    const double sigma = p.number("sigma_deg") * math::kPi / 180.0;
    LooSampling sampling;
    sampling.lights = p.integer("sample_lights");
    sampling.pixels = p.integer("sample_pixels");
    p.finish();
    const Stack stack = map_stack_input(io);
    const StackView v = stack.view();
    const LightSet lights = read_light_set(io.input("lights"));
    if (static_cast<int>(lights.directions.size()) != v.images)
      fail("{}: {} lights for a stack of {} images", io.input("lights").string(),
           lights.directions.size(), v.images);
    if (v.images < 2) fail("evaluate: leave-one-light-out needs at least 2 lights");
    const Image mask = load_mask(v.width, v.height, scale, "stack's images");
    out["sigma_deg"] = sigma * 180.0 / math::kPi;
    const LooDraw draw = draw_sample(v, mask.empty() ? nullptr : &mask, sampling);
    const bool exhaustive = draw.lights.size() == static_cast<std::size_t>(v.images) &&
                            draw.stored.size() == draw.candidates;
    out["sampling"] = {{"lights", draw.lights.size()},
                       {"lights_total", v.images},
                       {"pixels", draw.stored.size()},
                       {"pixels_total", draw.candidates},
                       {"seed", sampling.seed},
                       {"exhaustive", exhaustive}};
    const LooSample sample(stack, draw);
    for (std::size_t mi = 0; mi < methods.size(); ++mi) {
      const std::string& method = methods[mi];
      const double nm = static_cast<double>(methods.size());
      StepProgress progress(io, draw.lights.size(), method + " light", mi / nm, (mi + 1) / nm);
      const LooEstimate est = estimate_left_out(
          sample.view(), lights, sample.draw(),
          method == "nearest" ? LooInterpolation::nearest : LooInterpolation::gaussian, sigma,
          [&](int, int) { progress.step(); });
      nlohmann::json per = nlohmann::json::array();
      for (const LooLight& l : est.lights)
        per.push_back({{"light", l.light},
                       {"relative_rmse", l.relative_rmse},
                       {"psnr_db", l.psnr_db},
                       {"rmse", l.rmse},
                       {"standard_error", std::sqrt(l.variance)}});
      nlohmann::json sum = {{"mean_relative_rmse", est.mean_relative_rmse},
                            {"mean_psnr_db", est.mean_psnr_db},
                            {"max_relative_rmse", est.max_relative_rmse},
                            {"count", est.lights.size()},
                            {"standard_error", est.standard_error},
                            {"ci95_low", est.mean_relative_rmse - 1.96 * est.standard_error},
                            {"ci95_high", est.mean_relative_rmse + 1.96 * est.standard_error}};
      sum["sample"] =
          exhaustive ? fmt::format("exhaustive: all {} lights, all {} object pixels", v.images,
                                   draw.candidates)
                     : fmt::format("{} of {} lights, {} of {} object pixels (seed {}); mean "
                                   "relative RMSE {:.4f} +- {:.4f} (95%)",
                                   draw.lights.size(), v.images, draw.stored.size(),
                                   draw.candidates, sampling.seed, est.mean_relative_rmse,
                                   1.96 * est.standard_error);
      out["leave_one_light_out"][method] = {{"lights", per}, {"summary", sum}};
    }
  }
  write_file_atomic(io.output("metrics.json"), out.dump(1));
}

}  // namespace relight::stages
