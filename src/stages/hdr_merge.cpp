#include "stages/hdr_merge.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"
#include "stages/params.h"

namespace relight::stages {

namespace {

int colour_channels(const Image& im) { return im.channels >= 3 ? 3 : 1; }

void check_brackets(std::span<const HdrBracket> brackets, const HdrMergeOptions& options) {
  if (brackets.empty()) fail("hdr_merge: no brackets were given; expected at least one image");
  const Image& first = *brackets[0].image;
  for (std::size_t k = 0; k < brackets.size(); ++k) {
    const Image& im = *brackets[k].image;
    if (im.empty()) fail("hdr_merge: bracket {} is an empty image", k);
    if (!im.same_size(first) || im.channels != first.channels)
      fail("hdr_merge: bracket {} is {}x{} with {} channels; bracket 0 is {}x{} with {}", k,
           im.width, im.height, im.channels, first.width, first.height, first.channels);
    const double e = brackets[k].exposure;
    if (!(e > 0.0) || !std::isfinite(e))
      fail("hdr_merge: bracket {} has exposure {}; expected a positive finite value", k, e);
  }
  if (options.valid_mask != nullptr && !options.valid_mask->same_size(first))
    fail("hdr_merge: the valid-pixel mask is {}x{}; the brackets are {}x{}",
         options.valid_mask->width, options.valid_mask->height, first.width, first.height);
  if (!(options.low >= 0.0 && options.low < options.high && options.high <= 1.0))
    fail("hdr_merge: thresholds must satisfy 0 <= low < high <= 1, found low {} high {}",
         options.low, options.high);
}

// True when bracket pixel `px` (colour channels `ch`) must be left out.
bool is_invalid(const float* px, int ch, const HdrMergeOptions& options) {
  if (!options.invalid_colour || ch < 3) return false;
  const auto& c = *options.invalid_colour;
  constexpr float tol = 0.5f / 255.0f;
  return std::abs(px[0] - c[0]) <= tol && std::abs(px[1] - c[1]) <= tol &&
         std::abs(px[2] - c[2]) <= tol;
}

bool mask_valid(const HdrMergeOptions& options, int x, int y) {
  return options.valid_mask == nullptr || options.valid_mask->at(x, y, 0) > 0.5f;
}

double finite_radiance(double v) {
  if (!std::isfinite(v)) return v > 0 ? FLT_MAX : 0.0;
  return std::clamp(v, 0.0, static_cast<double>(FLT_MAX));
}

}  // namespace

nlohmann::json HdrMergeResult::summary() const {
  return {{"pixels", radiance.pixel_count()},
          {"saturated_everywhere", saturated},
          {"dark_everywhere", dark},
          {"some_bracket_excluded", excluded},
          {"invalid_everywhere", invalid}};
}

HdrMergeResult merge_hdr(std::span<const HdrBracket> brackets, const HdrMergeOptions& options) {
  check_brackets(brackets, options);
  const Image& first = *brackets[0].image;
  const int w = first.width, h = first.height, ch = colour_channels(first);
  const std::size_t nb = brackets.size();
  // Shortest and longest exposure: fallbacks for pixels no bracket exposes well.
  std::vector<std::size_t> order(nb);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return brackets[a].exposure < brackets[b].exposure;
  });
  HdrMergeResult r;
  r.radiance = Image(w, h, ch, 0.0f);
  r.confidence = Image(w, h, 1, 0.0f);
  r.flags = Image(w, h, 1, 0.0f);
  std::vector<char> valid(nb);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      int flags = 0;
      std::size_t n_valid = 0;
      const bool mask_ok = mask_valid(options, x, y);
      for (std::size_t k = 0; k < nb; ++k) {
        valid[k] = mask_ok && !is_invalid(brackets[k].image->pixel(x, y), ch, options);
        n_valid += valid[k] ? 1 : 0;
      }
      if (n_valid < nb) flags |= kHdrExcluded;
      if (n_valid == 0) {
        flags |= kHdrInvalid;
        r.flags.at(x, y) = static_cast<float>(flags);
        ++r.invalid;
        ++r.excluded;
        continue;
      }
      double confidence = 1.0;
      for (int c = 0; c < ch; ++c) {
        double sum_w = 0.0, sum = 0.0;
        for (std::size_t k = 0; k < nb; ++k) {
          if (!valid[k]) continue;
          const double z = brackets[k].image->at(x, y, c);
          const double wt = math::hat_weight(z, options.low, options.high);
          if (wt <= 0.0) continue;
          const double lin = options.response.linear(z, c);
          if (!(lin > 0.0) || !std::isfinite(lin)) continue;
          sum_w += wt;
          sum += options.domain == HdrDomain::log
                     ? wt * (std::log(lin) - std::log(brackets[k].exposure))
                     : wt * (lin / brackets[k].exposure);
        }
        double value = 0.0;
        if (sum_w > 0.0) {
          value = options.domain == HdrDomain::log ? std::exp(sum / sum_w) : sum / sum_w;
        } else {
          // No well-exposed sample: saturated (shortest valid exposure still clipped) or dark.
          std::size_t shortest = nb, longest = nb;
          for (std::size_t k : order)
            if (valid[k]) {
              if (shortest == nb) shortest = k;
              longest = k;
            }
          const double zs = brackets[shortest].image->at(x, y, c);
          if (zs >= options.high) {
            flags |= kHdrSaturated;
            value = options.response.linear(zs, c) / brackets[shortest].exposure;
          } else {
            flags |= kHdrDark;
            // The longest exposure that is not clipped bounds the radiance best.
            std::size_t pick = longest;
            for (std::size_t k : order)
              if (valid[k] && brackets[k].image->at(x, y, c) < options.high) pick = k;
            value = options.response.linear(brackets[pick].image->at(x, y, c), c) /
                    brackets[pick].exposure;
          }
        }
        r.radiance.at(x, y, c) = static_cast<float>(finite_radiance(value));
        confidence = std::min(confidence, std::min(1.0, sum_w));
      }
      if (flags & kHdrSaturated) ++r.saturated;
      if (flags & kHdrDark) ++r.dark;
      if (flags & kHdrExcluded) ++r.excluded;
      r.confidence.at(x, y) = static_cast<float>(confidence);
      r.flags.at(x, y) = static_cast<float>(flags);
    }
  return r;
}

math::CameraResponse calibrate_response(std::span<const HdrBracket> brackets,
                                        const HdrMergeOptions& options, int samples, double lambda,
                                        std::uint64_t seed) {
  check_brackets(brackets, options);
  if (brackets.size() < 2)
    fail("hdr_merge: calibrating a response needs at least 2 brackets, found {}", brackets.size());
  const Image& first = *brackets[0].image;
  const int ch = colour_channels(first);
  std::vector<std::size_t> candidates;
  for (int y = 0; y < first.height; ++y)
    for (int x = 0; x < first.width; ++x) {
      bool ok = mask_valid(options, x, y);
      for (const auto& b : brackets) ok = ok && !is_invalid(b.image->pixel(x, y), ch, options);
      if (ok) candidates.push_back(static_cast<std::size_t>(y) * first.width + x);
    }
  if (candidates.empty())
    fail("hdr_merge: no pixel is valid in every bracket; cannot calibrate the response");
  std::mt19937_64 rng(seed);
  std::shuffle(candidates.begin(), candidates.end(), rng);
  candidates.resize(std::min(candidates.size(), static_cast<std::size_t>(std::max(samples, 1))));
  std::vector<double> log_t;
  for (const auto& b : brackets) log_t.push_back(std::log(b.exposure));
  math::CameraResponse resp;
  resp.curve = math::ResponseCurve::table;
  for (int c = 0; c < 3; ++c) {
    if (c >= ch) {
      resp.log_table[static_cast<std::size_t>(c)] = resp.log_table[0];
      continue;
    }
    std::vector<std::uint8_t> codes;
    codes.reserve(candidates.size() * brackets.size());
    for (std::size_t p : candidates)
      for (const auto& b : brackets) {
        const float v = b.image->data[p * static_cast<std::size_t>(b.image->channels) +
                                      static_cast<std::size_t>(c)];
        codes.push_back(static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)));
      }
    resp.log_table[static_cast<std::size_t>(c)] =
        math::solve_debevec_malik(codes, static_cast<int>(candidates.size()), log_t, lambda);
  }
  return resp;
}

void run_hdr_merge(const StageIO& io) {
  ParamReader p("hdr_merge", io.params);
  const nlohmann::json& exposures_json = p.raw("exposures");
  const auto& files = io.input_list("brackets");
  if (!exposures_json.is_array() || exposures_json.size() != files.size())
    fail(
        "hdr_merge: 'exposures' must list one relative exposure per bracket ({} brackets), "
        "found {}",
        files.size(), exposures_json.dump());
  HdrMergeOptions options;
  const std::string response =
      p.choice("response", "srgb", {"linear", "gamma", "srgb", "calibrate"});
  options.response.gamma = p.number_in("gamma", 2.2, 0.1, 10.0);
  const double lambda = p.number_in("smoothness", 50.0, 0.0, 1e6);
  const int samples = p.integer_in("samples", 200, 2, 100000);
  const auto seed = static_cast<std::uint64_t>(p.integer_in("seed", 1, 0, 2147483647));
  options.low = p.number_in("low", 0.5 / 255.0, 0.0, 1.0);
  options.high = p.number_in("high", 254.5 / 255.0, 0.0, 1.0);
  options.domain =
      p.choice("domain", "log", {"log", "linear"}) == "log" ? HdrDomain::log : HdrDomain::linear;
  const nlohmann::json& invalid = p.raw("invalid_colour");
  if (!invalid.is_null()) {
    if (!invalid.is_array() || invalid.size() != 3 || !invalid[0].is_number() ||
        !invalid[1].is_number() || !invalid[2].is_number())
      fail("hdr_merge: 'invalid_colour' must be [r, g, b] 8-bit codes, found {}", invalid.dump());
    options.invalid_colour =
        std::array<float, 3>{invalid[0].get<float>() / 255.0f, invalid[1].get<float>() / 255.0f,
                             invalid[2].get<float>() / 255.0f};
  }
  p.finish();
  std::vector<Image> images;
  images.reserve(files.size());
  for (const auto& f : files) images.push_back(io::read_image(f));
  std::vector<HdrBracket> brackets;
  for (std::size_t k = 0; k < images.size(); ++k) {
    if (!exposures_json[k].is_number())
      fail("hdr_merge: exposure {} must be a number, found {}", k, exposures_json[k].dump());
    brackets.push_back({&images[k], exposures_json[k].get<double>()});
  }
  Image mask;
  if (!io.input_list("valid_mask").empty()) {
    mask = io::read_image(io.input("valid_mask"));
    options.valid_mask = &mask;
  }
  nlohmann::json table;
  if (response == "calibrate") {
    options.response = calibrate_response(brackets, options, samples, lambda, seed);
    table["curve"] = {options.response.log_table[0], options.response.log_table[1],
                      options.response.log_table[2]};
  } else {
    options.response.curve = response == "linear"  ? math::ResponseCurve::linear
                             : response == "gamma" ? math::ResponseCurve::gamma
                                                   : math::ResponseCurve::srgb;
  }
  io.report(0.1, "merging");
  const HdrMergeResult r = merge_hdr(brackets, options);
  io::write_image(io.output("radiance.exr"), r.radiance);
  io::write_image(io.output("confidence.exr"), r.confidence);
  io::write_image(io.output("flags.exr"), r.flags);
  table["response"] = response;
  table["flags"] = r.summary();
  write_file_atomic(io.output("hdr_merge.json"), table.dump(2) + "\n");
}

namespace {
constexpr SlotDecl kHdrMergeInputs[] = {
    {"brackets", Arity::many, ArtifactType::image},
    {"valid_mask", Arity::optional, ArtifactType::image},
};
constexpr OutputDecl kHdrMergeOutputs[] = {
    {"radiance", "radiance.exr", ArtifactType::image},
    {"confidence", "confidence.exr", ArtifactType::image},
    {"flags", "flags.exr", ArtifactType::image},
    {"report", "hdr_merge.json", ArtifactType::table},
};
constexpr ParamDecl kHdrMergeParams[] = {
    {.name = "exposures",
     .type = ParamType::array,
     .doc = "Exposure of each bracket relative to the reference (planner)."},
    {.name = "response",
     .type = ParamType::choice,
     .default_json = R"("srgb")",
     .choices = "linear|gamma|srgb|calibrate",
     .doc = "Camera response curve (capture.camera.response)."},
    {.name = "gamma",
     .type = ParamType::number,
     .default_json = R"(2.2)",
     .lo = 0.1,
     .hi = 10.0,
     .doc = "Exponent of the gamma response."},
    {.name = "smoothness",
     .type = ParamType::number,
     .default_json = R"(50)",
     .lo = 0.0,
     .hi = 1000000.0,
     .doc = "Debevec-Malik smoothness lambda (response calibrate)."},
    {.name = "samples",
     .type = ParamType::integer,
     .default_json = R"(200)",
     .lo = 2,
     .hi = 100000,
     .user = true,
     .doc = "Pixels sampled for the Debevec-Malik solve."},
    {.name = "seed",
     .type = ParamType::integer,
     .default_json = R"(1)",
     .lo = 0,
     .hi = 2147483647,
     .doc = "Seed of the calibration's pixel sampling."},
    {.name = "low",
     .type = ParamType::number,
     .default_json = R"(0.00196078431372549)",
     .lo = 0.0,
     .hi = 1.0,
     .doc = "Code value at or below which a pixel is too dark."},
    {.name = "high",
     .type = ParamType::number,
     .default_json = R"(0.9980392156862745)",
     .lo = 0.0,
     .hi = 1.0,
     .doc = "Code value at or above which a pixel is saturated."},
    {.name = "domain",
     .type = ParamType::choice,
     .default_json = R"("log")",
     .choices = "log|linear",
     .user = true,
     .doc = "Whether the weighted mean is over log radiances or radiances."},
    {.name = "invalid_colour",
     .type = ParamType::array,
     .doc = "RGB code value of pixels the camera marks invalid (capture.invalid_pixels.color)."},
};
}  // namespace

RELIGHT_STAGE_KIND(hdr_merge) = {
    "hdr_merge", 1, kHdrMergeInputs, kHdrMergeOutputs, kHdrMergeParams, run_hdr_merge};

}  // namespace relight::stages
