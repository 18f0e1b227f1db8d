#include "stages/frames.h"

#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"
#include "stages/params.h"

namespace relight::stages {

using artifacts::frame_file_name;
using artifacts::FrameSet;
using artifacts::read_frame_set;
using artifacts::write_frame_set_index;

namespace {

/// Box-filtered reduction of `img` (RGB) by an integer factor.
Image shrink(const Image& img, int factor) {
  if (factor <= 1) return img;
  const int w = std::max(1, img.width / factor), h = std::max(1, img.height / factor);
  Image out(w, h, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) {
        double s = 0;
        int n = 0;
        for (int dy = 0; dy < factor && y * factor + dy < img.height; ++dy)
          for (int dx = 0; dx < factor && x * factor + dx < img.width; ++dx, ++n)
            s += img.at(x * factor + dx, y * factor + dy, c);
        out.at(x, y, c) = static_cast<float>(s / std::max(n, 1));
      }
  return out;
}

}  // namespace

Image contact_sheet(const std::vector<Image>& frames, int tile_width) {
  assert(!frames.empty());
  const int factor = std::max(1, (frames[0].width + tile_width - 1) / tile_width);
  std::vector<Image> tiles;
  for (const auto& f : frames) tiles.push_back(shrink(f, factor));
  const int n = static_cast<int>(tiles.size());
  const int cols = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  const int rows = (n + cols - 1) / cols;
  const int tw = tiles[0].width, th = tiles[0].height, gutter = 2;
  Image sheet(cols * tw + (cols + 1) * gutter, rows * th + (rows + 1) * gutter, 3, 0.0f);
  for (int t = 0; t < n; ++t) {
    const int ox = gutter + (t % cols) * (tw + gutter), oy = gutter + (t / cols) * (th + gutter);
    for (int y = 0; y < th; ++y)
      for (int x = 0; x < tw; ++x)
        for (int c = 0; c < 3; ++c) sheet.at(ox + x, oy + y, c) = tiles[t].at(x, y, c);
  }
  return sheet;
}

bool ffmpeg_available() { return std::system("command -v ffmpeg >/dev/null 2>&1") == 0; }

void encode_video(const std::string& png_pattern, const std::filesystem::path& video, int fps) {
  const auto log = temporary_path_beside(video).string() + ".log";
  auto run = [&](const char* codec) {
    const std::string cmd = fmt::format(
        "ffmpeg -nostdin -y -loglevel error -framerate {} -i '{}' -vf "
        "'scale=trunc(iw/2)*2:trunc(ih/2)*2' -c:v {} -pix_fmt yuv420p -r {} '{}' >'{}' 2>&1",
        fps, png_pattern, codec, fps, video.string(), log);
    return std::system(cmd.c_str()) == 0;
  };
  const bool ok = run("libx264") || run("mpeg4");
  std::string output;
  if (!ok) {
    try {
      output = read_file_text(log);
    } catch (const UserError&) {
    }
  }
  std::error_code ec;
  std::filesystem::remove(log, ec);
  if (!ok) fail("{}: ffmpeg failed to encode the frames: {}", video.string(), output);
}

namespace {
constexpr SlotDecl kFramesInputs[] = {
    {"frames", Arity::one, ArtifactType::frames},
};
constexpr OutputDecl kFramesOutputs[] = {
    {"frames", "frames/", ArtifactType::frames},
};
constexpr ParamDecl kFramesParams[] = {
    {.name = "exr",
     .type = ParamType::choice,
     .default_json = R"("half")",
     .choices = "half|float",
     .doc = "EXR storage of the frames (outputs.exr)."},
    {.name = "png",
     .type = ParamType::boolean,
     .default_json = R"(true)",
     .doc = "Write a tone-mapped PNG per frame (outputs.png)."},
    {.name = "display_stops",
     .type = ParamType::number,
     .default_json = R"(0)",
     .lo = -30.0,
     .hi = 30.0,
     .doc = "Exposure of the PNGs, stops."},
    {.name = "contact_sheet",
     .type = ParamType::boolean,
     .default_json = R"(true)",
     .doc = "Write the contact sheet (outputs.contact_sheet)."},
    {.name = "video",
     .type = ParamType::choice,
     .default_json = R"("auto")",
     .choices = "auto|yes|no",
     .doc = "Encode a video (outputs.video)."},
    {.name = "fps",
     .type = ParamType::integer,
     .default_json = R"(30)",
     .lo = 1,
     .hi = 240,
     .user = true,
     .doc = "Frames per second of the video."},
    {.name = "tone_map",
     .type = ParamType::choice,
     .default_json = R"("srgb")",
     .choices = "srgb|reinhard",
     .user = true,
     .doc = "srgb (clamp + sRGB curve); the frames are always srgb, whatever this says.",
     .planner = true},
};
}  // namespace

RELIGHT_STAGE_KIND(frames) = {"frames",      2,         kFramesInputs, kFramesOutputs,
                              kFramesParams, run_frames};

void run_frames(const StageIO& io) {
  ParamReader p(relight_stage_kind_frames, io.params);
  const bool half = p.choice("exr") == "half";
  const bool png = p.boolean("png");
  const double stops = p.number("display_stops");
  const bool sheet = p.boolean("contact_sheet");
  const std::string video = p.choice("video");
  const int fps = p.integer("fps");
  p.finish();
  const FrameSet in = read_frame_set(io.input("frames"));
  const int n = static_cast<int>(in.files.size());
  const bool have_ffmpeg = video != "no" && ffmpeg_available();
  if (video == "yes" && !have_ffmpeg)
    fail("frames: video: yes, but no ffmpeg was found on PATH (scripts/setup installs it)");
  const bool make_video = have_ffmpeg && (video == "yes" || n >= 2);
  const auto dir = io.output("frames");
  std::filesystem::create_directories(dir);
  // The video needs PNGs; when they are not wanted as outputs they go to a temporary folder.
  const auto png_dir = png ? dir : temporary_path_beside(dir / "png");
  if (make_video) std::filesystem::create_directories(png_dir);
  std::vector<Image> sheet_frames;
  const int sheet_tiles = std::min(n, 36);
  io::WriteOptions wo;
  wo.exr_pixel = half ? io::ExrPixelType::half : io::ExrPixelType::float32;
  // The relit frames may hold negative values (signed subtraction, issue 14): the outputs, and
  // only they, are clamped at 0, and how much is said in clamped.json.
  std::size_t negative = 0, values = 0;
  double negative_sum = 0.0, total_sum = 0.0;
  nlohmann::json per_frame = nlohmann::json::array();
  for (int k = 0; k < n; ++k) {
    Image img = io::read_image(in.files[k]);
    std::size_t frame_negative = 0;
    const std::size_t ch = static_cast<std::size_t>(img.channels);
    const std::size_t colour = ch == 4 ? 3 : ch;
    for (std::size_t q = 0; q < img.pixel_count(); ++q)
      for (std::size_t c = 0; c < colour; ++c) {
        float& v = img.data[q * ch + c];
        total_sum += std::abs(v);
        ++values;
        if (v < 0.0f) {
          ++frame_negative;
          negative_sum -= v;
          v = 0.0f;
        }
      }
    negative += frame_negative;
    per_frame.push_back(frame_negative);
    io::write_image(dir / frame_file_name(k, ".exr"), img, wo);
    if (png || make_video) io::write_display_png(png_dir / frame_file_name(k, ".png"), img, stops);
    // Evenly spaced frames for the sheet: frame k is tile t when k = floor(t n / tiles).
    if (sheet) {
      const int t = static_cast<int>(sheet_frames.size());
      if (t < sheet_tiles && k == static_cast<int>(static_cast<long long>(t) * n / sheet_tiles))
        sheet_frames.push_back(img);
    }
    io.report(static_cast<double>(k + 1) / (n + 1), fmt::format("frame {}/{}", k + 1, n));
  }
  if (sheet)
    io::write_display_png(dir / artifacts::kContactSheetFile, contact_sheet(sheet_frames, 256), stops);
  if (make_video) {
    encode_video((png_dir / "%04d.png").string(), dir / "rotation.mp4", fps);
    if (!png) std::filesystem::remove_all(png_dir);
  }
  // Each frame's scale (the relit set's normalisation x exposure) passes through, so a reader
  // of the frames can compare them with unnormalised truth (bench office's change at 2 deg).
  write_frame_set_index(dir, in.angles_deg,
                        artifacts::read_frame_scales(io.input("frames"), in.files.size()));
  const nlohmann::json clamped = {
      {"clamped_values", negative},
      {"clamped_fraction", values > 0 ? static_cast<double>(negative) / values : 0.0},
      {"clamped_energy_fraction", total_sum > 0.0 ? negative_sum / total_sum : 0.0},
      {"clamped_values_per_frame", per_frame},
      {"what", "negative colour values of the relit frames set to 0 in these outputs"}};
  write_file_atomic(dir / "clamped.json", clamped.dump(1) + "\n");
}

}  // namespace relight::stages
