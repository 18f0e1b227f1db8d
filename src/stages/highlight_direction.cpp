#include "stages/highlight_direction.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "artifacts/directions.h"
#include "base/error.h"
#include "base/files.h"
#include "io/exif.h"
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

/// The camera's field of view for the ball picture: the planner's fov_deg (the manifest's
/// camera.fov_deg or focal_mm + sensor_mm), else the lens in the EXIF block of the "exif" input
/// (the camera's picture behind a merged ball) or of the ball picture itself (8/16-bit files;
/// a merged float image carries none), else the orthographic model.
math::FieldOfView field_of_view(const StageIO& io, const nlohmann::json& fov,
                                const io::ImageInfo& info, int width, int height) {
  math::ExifLens lens;
  if (fov.is_null()) {
    const bool has_exif_input = !io.input_list("exif").empty();
    const bool camera_file = info.format == "jpeg" || info.format == "tiff" ||
                             info.format == "png" || info.format == "raw";
    if (has_exif_input || camera_file) {
      const auto& picture = has_exif_input ? io.input("exif") : io.input("ball");
      try {
        const io::ExifExposure e = io::read_exif(picture);
        lens = {e.focal_mm, e.focal_35mm, e.sensor_width_mm};
      } catch (const UserError&) {
        // No readable EXIF block: the orthographic default, said in light.json.
      }
    }
  }
  return math::resolve_field_of_view(
      fov.is_number() ? std::optional<double>(fov.get<double>()) : std::nullopt, lens, width,
      height);
}

}  // namespace

math::Vec3 direction_from_ball_pixel(const math::Circle& circle, double px, double py) {
  return math::ball_direction(math::disk_from_image_coord(circle, px + 0.5, py + 0.5));
}

Highlight find_highlight(const Image& image, const math::Circle& circle,
                         const HighlightOptions& o) {
  return find_highlight(image, math::BallView::orthographic(circle), o);
}

Highlight find_highlight(const Image& image, const math::BallView& view,
                         const HighlightOptions& o) {
  const math::Circle& circle = view.circle();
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
      if (!view.sees_ball(x + 0.5, y + 0.5)) continue;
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
        for (int a = 0; a < kc; ++a)
          if (view.sees_ball(x + (a + 0.5) / kc, y + (b + 0.5) / kc)) ++n;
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
        const double px = x + (a + 0.5) / s, py = y + (b + 0.5) / s;
        if (!view.sees_ball(px, py)) continue;
        sum = sum + lum[i] * view.direction_at(px, py);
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
    const math::Vec3 r = view.direction_at(x + 0.5, y + 0.5);
    const double ang = std::acos(std::clamp(math::dot(r, h.direction), -1.0, 1.0));
    spread += lum[i] * ang * ang;
  }
  h.spread_deg = std::sqrt(spread * s * s / wsum) * kRadToDeg;
  view.image_of(h.direction, h.x, h.y);
  if (!view.is_perspective()) {
    const math::DiskPoint at = math::ball_point_from_direction(h.direction);
    const double rho2 = std::min(1.0, at.a * at.a + at.b * at.b);
    const double cos_alpha = std::sqrt(1.0 - rho2);
    h.pixel_deg = cos_alpha > 0.0 ? 2.0 / (circle.r * cos_alpha) * kRadToDeg : 180.0;
  } else {
    // The angle one pixel toward the outline moves the direction, measured on the view.
    double ux = h.x - circle.cx, uy = h.y - circle.cy;
    const double len = std::hypot(ux, uy);
    ux = len > 1e-9 ? ux / len : 1.0, uy = len > 1e-9 ? uy / len : 0.0;
    const math::Vec3 a = view.direction_at(h.x - 0.5 * ux, h.y - 0.5 * uy);
    const math::Vec3 b = view.direction_at(h.x + 0.5 * ux, h.y + 0.5 * uy);
    h.pixel_deg = std::acos(std::clamp(math::dot(a, b), -1.0, 1.0)) * kRadToDeg;
    if (!view.sees_ball(h.x + 0.5 * ux, h.y + 0.5 * uy)) h.pixel_deg = std::max(h.pixel_deg, 90.0);
  }
  h.rim = 1.0 / (1.0 + (h.pixel_deg / 20.0) * (h.pixel_deg / 20.0));
  h.contrast = std::clamp(1.0 - o.min_contrast * h.median / h.peak, 0.0, 1.0);
  h.confidence = h.contrast * h.dominance * h.rim;
  h.found = true;
  return h;
}

namespace {
constexpr SlotDecl kHighlightDirectionInputs[] = {
    {"ball", Arity::optional, ArtifactType::image},
    // The camera's own picture of the ball when "ball" is a merge of it (no EXIF in the EXR):
    // where the lens's EXIF focal length is read when fov_deg is not given.
    {"exif", Arity::optional, ArtifactType::image},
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
    {.name = "fov_deg",
     .type = ParamType::number,
     .lo = 0.01,
     .hi = 179.99,
     .doc = "Horizontal field of view of the ball's picture (planner, camera.fov_deg); none: "
            "the picture's EXIF lens, else orthographic."},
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
    {.name = "on_uncertain",
     .type = ParamType::choice,
     .default_json = R"("fail")",
     .choices = "fail|skip",
     .user = true,
     .doc = "A picture without a certain highlight: fail the run, or skip the picture."},
};
}  // namespace

RELIGHT_STAGE_KIND(highlight_direction) = {"highlight_direction",     3,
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
  std::optional<math::BallView> view;  // detect mode: how the camera sees the ball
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
    const nlohmann::json fov = p.raw("fov_deg");
    const std::string on_uncertain = p.choice("on_uncertain");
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
    if (!fov.is_null() && !(fov.is_number() && fov.get<double>() > 0 && fov.get<double>() < 180))
      fail("highlight_direction (condition {}): fov_deg must be a number in (0, 180), found {}",
           condition, fov.dump());
    const math::FieldOfView lens = field_of_view(io, fov, info, img.width, img.height);
    view = !lens.fov_deg ? math::BallView::orthographic(*circle)
                         : math::BallView::perspective(*circle, img.width, img.height,
                                                       math::focal_px_from_fov(*lens.fov_deg, img.width));
    out["camera"] = {{"fov_deg", lens.fov_deg ? nlohmann::json(*lens.fov_deg) : nlohmann::json()},
                     {"fov_source", math::fov_source_name(lens.source)},
                     {"guessed", lens.guessed()}};
    if (view->is_perspective()) out["camera"]["ball_toward_camera"] = vec_json(view->toward_camera());
    const Highlight h = find_highlight(img, *view, o);
    std::string uncertain;  // why the highlight is not certain enough (empty: it is)
    if (!h.found)
      uncertain = fmt::format("no highlight found on the mirror ball in {}: {}", path.string(),
                              h.reason);
    else if (h.confidence < min_confidence)
      uncertain = fmt::format(
          "the highlight on the mirror ball in {} is uncertain (confidence {:.3f} < "
          "min_confidence {}: contrast {:.2f}, dominance {:.2f} of {} bright regions, rim {:.2f})",
          path.string(), h.confidence, min_confidence, h.contrast, h.dominance, h.components,
          h.rim);
    if (!uncertain.empty() && on_uncertain == "fail")
      fail("condition '{}': {}; {}, lower highlight_direction.min_confidence, or skip such "
           "pictures with a warning (stages.highlight_direction.on_uncertain: skip)",
           condition, uncertain, override_hint(condition));
    if (!uncertain.empty()) {
      // on_uncertain: skip. The picture keeps its place in the stack but owns no cell
      // (collect_directions marks it skipped); its best guess is kept for the record.
      std::fprintf(stderr, "warning: highlight_direction: condition '%s' skipped: %s\n",
                   condition.c_str(), uncertain.c_str());
      out["skipped"] = true;
      out["skip_reason"] = uncertain;
    }
    d = h.found ? h.direction : math::Vec3{0, 0, 1};
    confidence = h.found ? h.confidence : 0.0;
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
    (view ? *view : math::BallView::orthographic(*circle)).image_of(d, x, y);
    out["ball_pixel"] = {x - 0.5, y - 0.5};
  }
  write_light_record(io.output("light.json"), out);
}

}  // namespace relight::stages
