#include "stages/highlight_direction.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "artifacts/directions.h"
#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"
#include "math/response.h"
#include "math/sphere.h"
#include "stages/ball_circle.h"
#include "stages/params.h"

namespace relight::stages {

using artifacts::write_light_record;

namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

double luminance(const Image& im, int x, int y) {
  double v = 0.0;
  if (im.channels >= 3) {
    v = 0.2126 * im.at(x, y, 0) + 0.7152 * im.at(x, y, 1) + 0.0722 * im.at(x, y, 2);
  } else {
    v = im.at(x, y, 0);
  }
  return std::isfinite(v) && v > 0.0 ? v : 0.0;
}

double quantile_of(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(std::clamp(q, 0.0, 1.0) * (values.size() - 1) + 0.5);
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

nlohmann::json vec_json(const math::Vec3& d) { return {d.x, d.y, d.z}; }

math::Circle circle_param(ParamReader& p, const std::string& condition) {
  return parse_ball_circle(p.raw("circle"), fmt::format("highlight_direction (condition {})", condition));
}

std::string override_hint(const std::string& condition) {
  return fmt::format(
      "give the light by hand in the capture manifest, under condition '{}': "
      "'lights: [{{theta: T, phi: P}}]' (degrees) or 'lights: [{{ball_pixel: [x, y]}}]' (the "
      "highlight's pixel in the probe image)",
      condition);
}

}  // namespace

math::Vec3 direction_from_ball_pixel(const math::Circle& circle, double px, double py) {
  return math::ball_direction(math::disk_from_image_coord(circle, px + 0.5, py + 0.5));
}

Highlight find_highlight(const Image& image, const math::Circle& circle,
                         const HighlightOptions& o) {
  Highlight h;
  const int x0 = std::max(0, static_cast<int>(std::floor(circle.cx - circle.r)));
  const int x1 = std::min(image.width, static_cast<int>(std::ceil(circle.cx + circle.r)));
  const int y0 = std::max(0, static_cast<int>(std::floor(circle.cy - circle.r)));
  const int y1 = std::min(image.height, static_cast<int>(std::ceil(circle.cy + circle.r)));
  const int bw = std::max(0, x1 - x0), bh = std::max(0, y1 - y0);
  // Luminance of the pixels whose centres are inside the disk (-1 outside).
  std::vector<double> lum(static_cast<std::size_t>(bw) * bh, -1.0);
  std::vector<double> inside;
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      const math::DiskPoint p = math::disk_from_image_coord(circle, x + 0.5, y + 0.5);
      if (p.a * p.a + p.b * p.b > 1.0) continue;
      const double v = luminance(image, x, y);
      lum[static_cast<std::size_t>(y - y0) * bw + (x - x0)] = v;
      inside.push_back(v);
    }
  }
  if (inside.empty()) {
    h.reason = "the ball's circle holds no pixel centre";
    return h;
  }
  h.peak = *std::max_element(inside.begin(), inside.end());
  h.median = quantile_of(inside, 0.5);
  if (!(h.peak > 0.0) || h.peak < o.min_contrast * h.median) {
    h.reason = h.peak > 0.0 ? fmt::format(
                                  "the ball's brightest pixel is only {:.2f} times its median "
                                  "luminance (a highlight needs {})",
                                  h.peak / h.median, o.min_contrast)
                            : std::string("the ball is black");
    return h;
  }
  h.threshold = std::max(quantile_of(inside, o.quantile), o.peak_fraction * h.peak);

  // The rim's partial pixels: a pixel the silhouette cuts holds cover x the ball's radiance
  // plus (1 - cover) x what is behind the ball. Near the rim the ball crowds tens of degrees
  // of directions into half a pixel (at r = 12 px, the half pixel outside the last pixel
  // centres shows the lights 147-180 degrees from the camera), so leaving those pixels out
  // cuts the lobe of a light from behind and pulls its centroid toward the ball's centre.
  // Unmix them: the ball's luminance is (v - (1 - cover) bg) / cover, bg the median of the
  // pixels just outside the ball; a saturated pixel stays saturated.
  if (o.rim_pixels) {
    constexpr int kc = 8;  // coverage samples per axis
    auto cover_of = [&](int x, int y) {
      int n = 0;
      for (int b = 0; b < kc; ++b)
        for (int a = 0; a < kc; ++a) {
          const math::DiskPoint p =
              math::disk_from_image_coord(circle, x + (a + 0.5) / kc, y + (b + 0.5) / kc);
          if (p.a * p.a + p.b * p.b <= 1.0) ++n;
        }
      return static_cast<double>(n) / (kc * kc);
    };
    std::vector<double> outside;
    const int m = 3;
    for (int y = std::max(0, y0 - m); y < std::min(image.height, y1 + m); ++y)
      for (int x = std::max(0, x0 - m); x < std::min(image.width, x1 + m); ++x) {
        const double dist = std::hypot(x + 0.5 - circle.cx, y + 0.5 - circle.cy);
        if (dist < circle.r + 0.75 || dist > circle.r + 2.5) continue;
        outside.push_back(luminance(image, x, y));
      }
    const double bg = quantile_of(outside, 0.5);
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        const double c = cover_of(x, y);
        if (c >= 1.0 || c < o.min_cover) continue;
        const double v = luminance(image, x, y);
        const double ball =
            v >= 0.98 * h.peak ? v : std::clamp((v - (1.0 - c) * bg) / c, 0.0, h.peak);
        lum[static_cast<std::size_t>(y - y0) * bw + (x - x0)] = ball;
        ++h.rim_pixels;
      }
    h.background = bg;
  }

  // 8-connected components above the threshold.
  std::vector<int> label(lum.size(), -1);
  std::vector<double> energy;
  std::vector<int> stack;
  for (std::size_t i = 0; i < lum.size(); ++i) {
    if (label[i] >= 0 || lum[i] < h.threshold) continue;
    const int id = static_cast<int>(energy.size());
    energy.push_back(0.0);
    label[i] = id;
    stack.assign(1, static_cast<int>(i));
    while (!stack.empty()) {
      const int k = stack.back();
      stack.pop_back();
      energy[static_cast<std::size_t>(id)] += lum[static_cast<std::size_t>(k)];
      const int kx = k % bw, ky = k / bw;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = kx + dx, ny = ky + dy;
          if (nx < 0 || ny < 0 || nx >= bw || ny >= bh) continue;
          const auto n = static_cast<std::size_t>(ny) * bw + nx;
          if (label[n] >= 0 || lum[n] < h.threshold) continue;
          label[n] = id;
          stack.push_back(static_cast<int>(n));
        }
      }
    }
  }
  h.components = static_cast<int>(energy.size());
  const auto best =
      static_cast<int>(std::max_element(energy.begin(), energy.end()) - energy.begin());
  double total = 0.0;
  for (double e : energy) total += e;
  h.dominance = total > 0.0 ? energy[static_cast<std::size_t>(best)] / total : 0.0;

  // Energy centroid on the sphere of the chosen component (s x s samples per pixel).
  const int s = std::max(1, o.subsamples);
  math::Vec3 sum{0, 0, 0};
  double wsum = 0.0;
  for (std::size_t i = 0; i < lum.size(); ++i) {
    if (label[i] != best) continue;
    ++h.pixels;
    const int x = x0 + static_cast<int>(i) % bw, y = y0 + static_cast<int>(i) / bw;
    for (int b = 0; b < s; ++b) {
      for (int a = 0; a < s; ++a) {
        const math::DiskPoint p =
            math::disk_from_image_coord(circle, x + (a + 0.5) / s, y + (b + 0.5) / s);
        if (p.a * p.a + p.b * p.b > 1.0) continue;
        sum = sum + lum[i] * math::ball_direction(p);
        wsum += lum[i];
      }
    }
  }
  if (!(wsum > 0.0) || !(math::length(sum) > 1e-12 * wsum)) {
    h.reason = "the highlight's directions cancel out (a ring around the rim?)";
    return h;
  }
  h.direction = math::normalize(sum);
  double spread = 0.0;
  for (std::size_t i = 0; i < lum.size(); ++i) {
    if (label[i] != best) continue;
    const int x = x0 + static_cast<int>(i) % bw, y = y0 + static_cast<int>(i) / bw;
    const math::Vec3 r =
        math::ball_direction(math::disk_from_image_coord(circle, x + 0.5, y + 0.5));
    const double ang = std::acos(std::clamp(math::dot(r, h.direction), -1.0, 1.0));
    spread += lum[i] * ang * ang;
  }
  h.spread_deg = std::sqrt(spread * s * s / wsum) * kRadToDeg;
  const math::DiskPoint at = math::ball_point_from_direction(h.direction);
  math::image_coord_from_disk(circle, at, h.x, h.y);
  const double rho2 = std::min(1.0, at.a * at.a + at.b * at.b);
  const double cos_alpha = std::sqrt(1.0 - rho2);
  h.pixel_deg = cos_alpha > 0.0 ? 2.0 / (circle.r * cos_alpha) * kRadToDeg : 180.0;
  h.rim = 1.0 / (1.0 + (h.pixel_deg / 20.0) * (h.pixel_deg / 20.0));
  h.contrast = std::clamp(1.0 - o.min_contrast * h.median / h.peak, 0.0, 1.0);
  h.confidence = h.contrast * h.dominance * h.rim;
  h.found = true;
  return h;
}

namespace {
constexpr SlotDecl kHighlightDirectionInputs[] = {
    {"ball", Arity::optional, ArtifactType::image},
};
constexpr OutputDecl kHighlightDirectionOutputs[] = {
    {"light", "light.json", ArtifactType::light},
};
constexpr ParamDecl kHighlightDirectionParams[] = {
    {.name = "condition",
     .type = ParamType::text,
     .default_json = R"("?")",
     .doc = "Id of the condition, for messages (planner)."},
    {.name = "mode",
     .type = ParamType::choice,
     .default_json = R"("detect")",
     .choices = "detect|direction|ball_pixel",
     .doc = "Detect the highlight, or take a manual direction or ball pixel."},
    {.name = "direction",
     .type = ParamType::array,
     .doc = "mode direction: the light direction [x, y, z]."},
    {.name = "circle",
     .type = ParamType::array,
     .doc = "[cx, cy, r] of the mirror ball, pixels; null in detect mode: find the ball."},
    {.name = "ball_pixel",
     .type = ParamType::array,
     .doc = "mode ball_pixel: [x, y] of the highlight on the ball image."},
    {.name = "response",
     .type = ParamType::choice,
     .default_json = R"("gamma")",
     .choices = "linear|gamma|srgb",
     .doc = "Response of the ball image (linear after an HDR merge)."},
    {.name = "gamma",
     .type = ParamType::number,
     .default_json = R"(2.2)",
     .lo = 0.01,
     .hi = 10.0,
     .doc = "Exponent of the gamma response."},
    {.name = "quantile",
     .type = ParamType::number,
     .default_json = R"(0.99)",
     .lo = 0.5,
     .hi = 0.99999,
     .user = true,
     .doc = "Quantile of the ball's luminance in the threshold."},
    {.name = "peak_fraction",
     .type = ParamType::number,
     .default_json = R"(0.5)",
     .lo = 0.01,
     .hi = 1.0,
     .user = true,
     .doc = "Share of the peak below which pixels are not the highlight."},
    {.name = "min_contrast",
     .type = ParamType::number,
     .default_json = R"(4)",
     .lo = 1.0,
     .hi = 1000000.0,
     .user = true,
     .doc = "Least peak over the ball's median luminance."},
    {.name = "subsamples",
     .type = ParamType::integer,
     .default_json = R"(4)",
     .lo = 1,
     .hi = 16,
     .user = true,
     .doc = "Per-axis samples per pixel."},
    {.name = "rim_pixels",
     .type = ParamType::boolean,
     .default_json = R"(true)",
     .user = true,
     .doc = "Include the ball's partial rim pixels."},
    {.name = "min_cover",
     .type = ParamType::number,
     .default_json = R"(0.2)",
     .lo = 0.01,
     .hi = 1.0,
     .user = true,
     .doc = "Least cover of a partial rim pixel."},
    {.name = "min_confidence",
     .type = ParamType::number,
     .default_json = R"(0.01)",
     .lo = 0.0,
     .hi = 1.0,
     .user = true,
     .doc = "Least confidence of a detected highlight."},
};
}  // namespace

RELIGHT_STAGE_KIND(highlight_direction) = {"highlight_direction",     2,
                                           kHighlightDirectionInputs, kHighlightDirectionOutputs,
                                           kHighlightDirectionParams, run_highlight_direction};

void run_highlight_direction(const StageIO& io) {
  ParamReader p(relight_stage_kind_highlight_direction, io.params);
  const std::string condition = p.text("condition");
  const std::string mode = p.choice("mode");
  nlohmann::json out;
  out["condition"] = condition;
  math::Vec3 d{0, 0, 1};
  double confidence = 1.0;
  std::optional<math::Circle> circle;
  if (mode == "direction") {
    const nlohmann::json& v = p.raw("direction");
    if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() ||
        !v[2].is_number())
      fail("highlight_direction (condition {}): direction must be [x, y, z], found {}", condition,
           v.dump());
    d = {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
    if (!(math::length(d) > 1e-12) || !std::isfinite(math::length(d)))
      fail("highlight_direction (condition {}): direction must be a non-zero vector, found {}",
           condition, v.dump());
    d = math::normalize(d);
    out["source"] = "manual direction";
    p.finish();
  } else if (mode == "ball_pixel") {
    circle = circle_param(p, condition);
    const nlohmann::json& v = p.raw("ball_pixel");
    if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
      fail("highlight_direction (condition {}): ball_pixel must be [x, y], found {}", condition,
           v.dump());
    const double px = v[0].get<double>(), py = v[1].get<double>();
    const math::DiskPoint dp = math::disk_from_image_coord(*circle, px + 0.5, py + 0.5);
    if (dp.a * dp.a + dp.b * dp.b > 1.0 + 1e-9)
      fail(
          "condition '{}': lights[].ball_pixel [{}, {}] lies outside the ball's circle [{}, {}, "
          "{}]; expected a pixel on the ball",
          condition, px, py, circle->cx, circle->cy, circle->r);
    d = direction_from_ball_pixel(*circle, px, py);
    out["source"] = "manual ball pixel";
    p.finish();
  } else {
    const nlohmann::json circle_json = p.raw("circle");
    const std::string response = p.choice("response");
    const double gamma = p.number("gamma");
    HighlightOptions o;
    o.quantile = p.number("quantile");
    o.peak_fraction = p.number("peak_fraction");
    o.min_contrast = p.number("min_contrast");
    o.subsamples = p.integer("subsamples");
    o.rim_pixels = p.boolean("rim_pixels");
    o.min_cover = p.number("min_cover");
    const double min_confidence = p.number("min_confidence");
    p.finish();
    const auto& path = io.input("ball");
    const io::ImageInfo info = io::read_image_info(path);
    Image img = io::read_image(path);
    const BallCircleChoice choice =
        choose_ball_circle(circle_json, img, fmt::format("highlight_direction (condition {})", condition),
                           path.filename().string());
    circle = choice.circle;
    if (choice.found) out["probe"] = choice.record;
    if (!math::circle_inside_image(*circle, img.width, img.height))
      fail("condition '{}': the probe circle [{}, {}, {}] does not lie inside {} ({}x{})",
           condition, circle->cx, circle->cy, circle->r, path.string(), img.width, img.height);
    const bool integer = info.format == "png" || info.format == "tga" || info.format == "jpeg" ||
                         info.format == "tiff";
    if (integer && response != "linear") {
      math::CameraResponse cr;
      cr.curve = response == "gamma" ? math::ResponseCurve::gamma : math::ResponseCurve::srgb;
      cr.gamma = gamma;
      const int ch = img.channels;
      for (std::size_t i = 0; i < img.data.size(); ++i)
        img.data[i] =
            static_cast<float>(cr.linear(img.data[i], std::min(2, static_cast<int>(i % ch))));
    }
    const Highlight h = find_highlight(img, *circle, o);
    if (!h.found)
      fail("condition '{}': no highlight found on the mirror ball in {}: {}; {}", condition,
           path.string(), h.reason, override_hint(condition));
    if (h.confidence < min_confidence)
      fail(
          "condition '{}': the highlight on the mirror ball in {} is uncertain (confidence {:.3f} "
          "< min_confidence {}: contrast {:.2f}, dominance {:.2f} of {} bright regions, rim "
          "{:.2f}); {}, or lower highlight_direction.min_confidence",
          condition, path.string(), h.confidence, min_confidence, h.contrast, h.dominance,
          h.components, h.rim, override_hint(condition));
    d = h.direction;
    confidence = h.confidence;
    out["source"] = "detected";
    out["image"] = path.filename().string();
    out["detector"] = {
        {"contrast", h.contrast},     {"dominance", h.dominance},   {"rim", h.rim},
        {"spread_deg", h.spread_deg}, {"threshold", h.threshold},   {"peak", h.peak},
        {"median", h.median},         {"pixels", h.pixels},         {"components", h.components},
        {"pixel_deg", h.pixel_deg},   {"rim_pixels", h.rim_pixels}, {"background", h.background}};
  }
  const math::SphericalAngles a = math::angles_from_direction(d);
  out["direction"] = vec_json(d);
  out["theta_deg"] = a.theta * kRadToDeg;
  out["phi_deg"] = a.phi * kRadToDeg;
  out["confidence"] = confidence;
  if (circle) {
    double x = 0, y = 0;
    math::image_coord_from_disk(*circle, math::ball_point_from_direction(d), x, y);
    out["ball_pixel"] = {x - 0.5, y - 0.5};
  }
  write_light_record(io.output("light.json"), out);
}

}  // namespace relight::stages
