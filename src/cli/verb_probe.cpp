// `relight-pipeline probe`: light probe (mirror ball or angular map) -> lat-long map (thesis
// 5.3.4), the step the thesis did in HDRShop; also the inverse renders (lat-long -> ball or
// angular image) and energy-preserving lat-long resampling.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/strings.h"
#include "cli/app.h"
#include "io/image_io.h"
#include "math/latlong.h"
#include "math/probe.h"
#include "stages/ball_circle.h"

namespace relight::cli {

namespace {

namespace fs = std::filesystem;

struct ProbeOptions {
  std::string image;
  std::string from;
  std::string to;
  std::string circle;
  std::string out;
  int width = 0;  // 0: default
  int size = 0;   // 0: default
  bool no_png = false;
};

const std::vector<std::string> kFromKinds = {"ball", "angular", "latlong"};
const std::vector<std::string> kToKinds = {"ball", "angular"};

void check_kind(const std::string& option, const std::string& value,
                const std::vector<std::string>& allowed, const std::string& image) {
  if (std::find(allowed.begin(), allowed.end(), value) != allowed.end()) return;
  fail("{}: {} expects one of {}, got '{}'{}", image, option, join(allowed, ", "), value,
       did_you_mean(value, allowed));
}

math::Circle parse_circle(const std::string& text, const std::string& image) {
  math::Circle c;
  double* fields[3] = {&c.cx, &c.cy, &c.r};
  std::size_t start = 0;
  for (int k = 0; k < 3; ++k) {
    const std::size_t comma = text.find(',', start);
    const bool last = k == 2;
    if ((comma == std::string::npos) != last)
      fail("{}: --circle expects CX,CY,R (three numbers in pixels), got '{}'", image, text);
    const std::string part = text.substr(start, last ? std::string::npos : comma - start);
    std::size_t used = 0;
    try {
      *fields[k] = std::stod(part, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != part.size() || !std::isfinite(*fields[k]))
      fail("{}: --circle expects CX,CY,R (three numbers in pixels), got '{}'", image, text);
    start = comma + 1;
  }
  return c;
}

// The best mirror-ball candidate of `input`, printed with its confidence; a UserError
// listing the candidates when none is convincing.
math::Circle found_circle(const Image& input, const std::string& image) {
  const stages::BallCircleChoice choice =
      stages::choose_ball_circle(nlohmann::json(), input, "probe --circle find", image);
  std::printf("probe: found ball at (%.2f, %.2f) r %.2f, confidence %.2f\n", choice.circle.cx,
              choice.circle.cy, choice.circle.r, choice.confidence);
  return choice.circle;
}

// Exposure (stops) that maps the log-average luminance (Reinhard's key) to 0.18, so a preview
// of an HDR map is neither black nor white whatever its absolute scale.
double auto_exposure_stops(const Image& image) {
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t p = 0; p < image.pixel_count(); ++p) {
    const float* v = image.data.data() + p * image.channels;
    const double lum =
        image.channels >= 3 ? 0.2126 * v[0] + 0.7152 * v[1] + 0.0722 * v[2] : double(v[0]);
    if (lum > 0.0) {
      sum += std::log(lum + 1e-6);
      ++n;
    }
  }
  if (n == 0) return 0.0;
  return std::log2(0.18 / std::exp(sum / static_cast<double>(n)));
}

fs::path png_beside(const fs::path& out) {
  fs::path png = out;
  png.replace_extension(".png");
  return png;
}

int run_probe(const ProbeOptions& o) {
  const bool unwrap = !o.from.empty();
  if (unwrap == !o.to.empty())
    fail(
        "{}: give exactly one of --from ball|angular|latlong (unwrap or resample IMAGE) or "
        "--to ball|angular (render a lat-long IMAGE as a probe)",
        o.image);
  if (unwrap) check_kind("--from", o.from, kFromKinds, o.image);
  if (!unwrap) check_kind("--to", o.to, kToKinds, o.image);
  std::string ext = fs::path(o.out).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char ch) { return std::tolower(ch); });
  if (ext != ".exr" && ext != ".hdr" && ext != ".pfm")
    fail("{}: --out expects a float image path ending in .exr, .hdr or .pfm, got '{}'", o.out,
         o.out);
  if (o.width != 0 && (o.width < 4 || o.width % 2 != 0))
    fail("{}: --width expects an even number of pixels >= 4, got {}", o.image, o.width);
  if (o.size != 0 && o.size < 2)
    fail("{}: --size expects a number of pixels >= 2, got {}", o.image, o.size);
  if (unwrap && o.size != 0)
    fail("{}: --size sets the probe image size and only goes with --to; use --width with --from",
         o.image);
  if (!unwrap && o.width != 0)
    fail("{}: --width sets the lat-long width and only goes with --from; use --size with --to",
         o.image);
  if (!o.circle.empty() && (!unwrap || o.from == "latlong"))
    fail(
        "{}: --circle locates the probe in a ball or angular image and only goes with --from "
        "ball|angular",
        o.image);

  const Image input = io::read_image(o.image);
  if (input.channels != 1 && input.channels != 3 && input.channels != 4)
    fail("{}: expected a 1, 3 or 4 channel image, found {} channels", o.image, input.channels);

  Image result;
  std::string what;
  if (unwrap && o.from != "latlong") {
    if (o.circle == "find" && o.from != "ball")
      fail("{}: --circle find looks for a mirror ball and only goes with --from ball", o.image);
    const math::Circle circle = o.circle.empty()    ? math::centred_circle(input.width, input.height)
                                : o.circle == "find" ? found_circle(input, o.image)
                                                     : parse_circle(o.circle, o.image);
    if (!math::circle_inside_image(circle, input.width, input.height))
      fail(
          "{}: --circle {},{},{} does not fit inside the {}x{} image (it spans x {} to {}, y {} "
          "to {}; the radius must be > 0 and the circle may overhang an edge by half a pixel at "
          "most)",
          o.image, circle.cx, circle.cy, circle.r, input.width, input.height, circle.cx - circle.r,
          circle.cx + circle.r, circle.cy - circle.r, circle.cy + circle.r);
    // Default: twice the probe's diameter, so the map's equator has about as many pixels as the
    // ball has around its 90-degree ring and the centre of the ball is not under-sampled.
    const int width =
        o.width != 0 ? o.width : 2 * std::max(2, static_cast<int>(std::lround(2.0 * circle.r)));
    result = o.from == "ball" ? math::latlong_from_ball(input, circle, width)
                              : math::latlong_from_angular(input, circle, width);
    result.attributes["relight:projection"] = "latlong";
    result.attributes["relight:source"] = o.image;
    result.attributes["relight:source_projection"] = o.from;
    result.attributes["relight:circle"] = fmt::format("{},{},{}", circle.cx, circle.cy, circle.r);
    what = fmt::format("{} probe, circle {},{},{}", o.from, circle.cx, circle.cy, circle.r);
  } else if (unwrap) {
    const int width = o.width != 0 ? o.width : input.width;
    result = math::resample_latlong(input, width, width / 2);
    result.attributes["relight:projection"] = "latlong";
    result.attributes["relight:source"] = o.image;
    what = fmt::format("lat-long {}x{}, energy-preserving resample", input.width, input.height);
  } else {
    const int size = o.size != 0 ? o.size : input.height;
    result = o.to == "ball" ? math::ball_from_latlong(input, size)
                            : math::angular_from_latlong(input, size);
    result.attributes["relight:projection"] = o.to;
    result.attributes["relight:source"] = o.image;
    what = fmt::format("lat-long {}x{} rendered as {}", input.width, input.height, o.to);
  }
  io::write_image(o.out, result);
  std::string png_note;
  if (!o.no_png) {
    const fs::path png = png_beside(o.out);
    io::write_display_png(png, result, auto_exposure_stops(result));
    png_note = fmt::format(" (preview {})", png.string());
  }
  std::printf("probe: %s (%s) -> %s %dx%d%s\n", o.image.c_str(), what.c_str(), o.out.c_str(),
              result.width, result.height, png_note.c_str());
  return 0;
}

}  // namespace

void add_probe_verb(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<ProbeOptions>();
  CLI::App* verb = app.add_subcommand(
      "probe",
      "Unwrap a light probe (mirror-ball photo or Debevec angular map) into a lat-long "
      "environment map, writing float EXR/HDR/PFM plus a tone-mapped PNG beside it");
  verb->add_option("IMAGE", options->image, "Input image (EXR, HDR, PFM, PNG, TIFF, ...)")
      ->required();
  verb->add_option("--from", options->from,
                   "What IMAGE is: ball (mirror-ball crop), angular (Debevec probe) or latlong "
                   "(resample it to --width, preserving energy)");
  verb->add_option("--to", options->to,
                   "Instead render the lat-long IMAGE as a probe image: ball or angular");
  verb->add_option("--circle", options->circle,
                   "CX,CY,R: the probe's circle in IMAGE pixels (x right, y down, pixel (x,y) "
                   "covers [x,x+1)), or 'find' (--from ball: detect the mirror ball); default: the "
                   "largest centred circle");
  verb->add_option("--out", options->out, "Output path (.exr float, .hdr or .pfm)")->required();
  verb->add_option("--width", options->width,
                   "Lat-long width W (height W/2); default 2x the probe diameter (--from "
                   "latlong: the input width)");
  verb->add_option("--size", options->size,
                   "With --to: probe image size in pixels (square); default the map's height");
  verb->add_flag("--no-png", options->no_png, "Do not write the tone-mapped PNG preview");
  verb->callback([options, &exit_code] { exit_code = run_probe(*options); });
}

}  // namespace relight::cli
