#include "stages/frames.h"

#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <optional>

#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"
#include "stages/background.h"
#include "stages/frames_encode.h"
#include "stages/image_scale.h"
#include "stages/params.h"
#include "stages/relight.h"
#include "stages/shared_params.h"
#include "stages/stack.h"

namespace relight::stages {

using artifacts::frame_file_name;
using artifacts::FrameSet;
using artifacts::read_frame_scales;
using artifacts::read_frame_set;
using artifacts::write_frame_set_index;

Image contact_sheet(const std::vector<Image>& frames, int tile_width) {
  assert(!frames.empty());
  std::vector<Image> tiles;
  for (const auto& f : frames) tiles.push_back(contact_sheet_tile(f, tile_width));
  return contact_sheet_from_tiles(tiles);
}

bool ffmpeg_available() { return std::system("command -v ffmpeg >/dev/null 2>&1") == 0; }

namespace {
// Either the product's inputs (stack, weights, angles: relit here, fused with the encoding)
// or `relit`, a frame set a relighting stage wrote already (a fitted basis: relight_basis).
constexpr SlotDecl kFramesInputs[] = {
    {"stack", Arity::optional, ArtifactType::stack},
    {"pixels", Arity::optional, ArtifactType::pixel_list},
    {"weights", Arity::optional, ArtifactType::weights},
    {"angles", Arity::optional, ArtifactType::angles},
    {"relit", Arity::optional, ArtifactType::frames},
    {"envmap", Arity::optional, ArtifactType::envmap},
    {"background", Arity::optional, ArtifactType::background_table},
    {"mask", Arity::optional, ArtifactType::image},
};
constexpr OutputDecl kFramesOutputs[] = {
    {"frames", "frames/", ArtifactType::frames},
};
constexpr ParamDecl kFramesParams[] = {
    kNormaliseParam,
    kExposureStopsParam,
    kImageScaleParam,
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

namespace {

/// What the composer of one frame needs: the env map, the table and the mask at frame size.
struct Backdrop {
  Image env;
  BackgroundTable table;
  Image mask;
  bool enabled() const { return !mask.empty(); }
};

Backdrop read_backdrop(const StageIO& io, int width, int height, double image_scale) {
  Backdrop b;
  const bool env = !io.input_list("envmap").empty(), table = !io.input_list("background").empty(),
             mask = !io.input_list("mask").empty();
  if (!env && !table && !mask) return b;
  if (!(env && table && mask))
    fail("frames: the background needs inputs envmap, background and mask together");
  b.env = io::read_image(io.input("envmap"));
  if (b.env.channels != 3)
    fail("{}: expected an RGB env map, found {} channels", io.input("envmap").string(),
         b.env.channels);
  b.table = read_background_table(io.input("background"));
  if (b.table.width != width || b.table.height != height || b.table.env_width != b.env.width ||
      b.table.env_height != b.env.height)
    fail(
        "{}: the background table is for {}x{} frames and a {}x{} map, but the frames are {}x{} "
        "and the map {}x{}",
        io.input("background").string(), b.table.width, b.table.height, b.table.env_width,
        b.table.env_height, width, height, b.env.width, b.env.height);
  b.mask = working_object_mask(io.input("mask"), width, height, image_scale, "relit frames");
  return b;
}

}  // namespace

void run_frames(const StageIO& io) {
  ParamReader p(relight_stage_kind_frames, io.params);
  RelightOptions ro;
  ro.normalise =
      p.choice("normalise") == "none" ? Normalisation::none : Normalisation::max_channel_sum;
  ro.exposure_stops = p.number("exposure_stops");
  const double image_scale = image_scale_param(p);
  FrameEncodeOptions eo;
  eo.exr_half = p.choice("exr") == "half";
  eo.png = p.boolean("png");
  eo.display_stops = p.number("display_stops");
  eo.contact_sheet = p.boolean("contact_sheet");
  const std::string video = p.choice("video");
  eo.fps = p.integer("fps");
  p.finish();
  // The frames' source: the fused product, or a relit frame set read frame by frame.
  const bool from_set = !io.input_list("relit").empty();
  if (from_set == !io.input_list("stack").empty())
    fail("frames: give either the inputs stack, weights and angles, or relit");
  std::optional<artifacts::Stack> stack;
  artifacts::StackView v;
  artifacts::Weights w;
  FrameWeights fw;
  FrameSet relit_set;
  int width = 0, height = 0;
  if (from_set) {
    relit_set = read_frame_set(io.input("relit"));
    w.angles_deg = relit_set.angles_deg;
    fw.frames = static_cast<int>(relit_set.files.size());
    // The relighting stage applied the normalisation and exposure: its scales pass through.
    fw.scale = read_frame_scales(io.input("relit"), relit_set.files.size());
    if (fw.frames > 0) {
      const io::ImageInfo info = io::read_image_info(relit_set.files[0]);
      width = info.width;
      height = info.height;
    }
  } else {
    release_free_heap();
    stack = map_stack_input(io);
    v = stack->view();
    w = artifacts::read_weights(io.input("weights"), io.input("angles"));
    if (w.lights != v.images)
      fail("{}: weights are for {} lights but the stack {} holds {} images",
           io.input("weights").string(), w.lights, io.input("stack").string(), v.images);
    fw = frame_weights(w, ro);
    width = v.width;
    height = v.height;
  }
  const int n = fw.frames;
  const bool have_ffmpeg = video != "no" && ffmpeg_available();
  if (video == "yes" && !have_ffmpeg)
    fail("frames: video: yes, but no ffmpeg was found on PATH (scripts/setup installs it)");
  eo.video = have_ffmpeg && (video == "yes" || n >= 2);
  const Backdrop bd = read_backdrop(io, width, height, image_scale);
  const auto dir = io.output("frames");
  std::filesystem::create_directories(dir);
  const std::size_t pixels = static_cast<std::size_t>(width) * height;
  // Frame k: planar relit values interleaved, and where the mask is below 1 blended with the
  // env map rotated by the frame's angle, times the frame's weight scale (the same units as
  // the object whatever the normalisation and exposure).
  // The relit frames may hold negative values (signed subtraction, issue 14): the outputs, and
  // only they, are clamped at 0, and how much is said in clamped.json. The composer may run on
  // several threads at once, one frame each: per-frame counters.
  std::vector<std::size_t> negative(static_cast<std::size_t>(n), 0);
  std::vector<double> negative_sum(static_cast<std::size_t>(n), 0.0),
      total_sum(static_cast<std::size_t>(n), 0.0);
  FrameComposer compose = [&](int k, const float* planar, float* rgb) {
    // The background goes straight into the frame's buffer (background_at_rotation writes
    // only where the mask is below 1), then each pixel takes its relit value, blended over
    // that background where the mask is below 1: no second frame-sized buffer.
    const float* mask = bd.enabled() ? bd.mask.data.data() : nullptr;
    if (mask != nullptr)
      background_at_rotation(bd.table, bd.env, w.angles_deg[static_cast<std::size_t>(k)],
                             static_cast<float>(fw.scale[static_cast<std::size_t>(k)]), mask,
                             rgb);
    std::size_t neg = 0;
    double neg_sum = 0.0, sum = 0.0;
    for (std::size_t q = 0; q < pixels; ++q) {
      const float m = mask != nullptr ? mask[q] : 1.0f;
      for (int c = 0; c < 3; ++c) {
        float value = planar[c * pixels + q];
        sum += std::abs(value);
        if (value < 0.0f) {
          ++neg;
          neg_sum -= value;
          value = 0.0f;
        }
        float& out = rgb[q * 3 + c];
        out = m >= 1.0f ? value : m * value + (1.0f - m) * out;
      }
    }
    const auto kk = static_cast<std::size_t>(k);
    negative[kk] = neg;
    negative_sum[kk] = neg_sum;
    total_sum[kk] = sum;
  };
  FrameEncoder enc(dir, width, height, n, eo, compose);
  if (from_set) {
    std::vector<float> planar(pixels * 3);
    for (int k = 0; k < n; ++k) {
      const Image img = io::read_image(relit_set.files[static_cast<std::size_t>(k)]);
      if (img.width != width || img.height != height || img.channels < 3)
        fail("{}: frame is {}x{} with {} channels, expected {}x{} RGB",
             relit_set.files[static_cast<std::size_t>(k)].string(), img.width, img.height,
             img.channels, width, height);
      const auto ch = static_cast<std::size_t>(img.channels);
      for (std::size_t q = 0; q < pixels; ++q)
        for (std::size_t c = 0; c < 3; ++c) planar[c * pixels + q] = img.data[q * ch + c];
      enc.add(k, planar.data());
      io.report(static_cast<double>(k + 1) / (n + 1), fmt::format("frame {}/{}", k + 1, n));
    }
  } else {
    relight_frames(v, fw, default_block_bytes(v), [&](int first, int count, const float* frames) {
      for (int b = 0; b < count; ++b) {
        enc.add(first + b, frames + static_cast<std::size_t>(b) * v.row_elements());
        io.report(static_cast<double>(first + b + 1) / (n + 1),
                  fmt::format("frame {}/{}", first + b + 1, n));
      }
    });
  }
  enc.finish();
  write_frame_set_index(dir, w.angles_deg, fw.scale);
  std::size_t clamped_values = 0;
  double clamped_sum = 0.0, sum = 0.0;
  for (int k = 0; k < n; ++k) {
    const auto kk = static_cast<std::size_t>(k);
    clamped_values += negative[kk];
    clamped_sum += negative_sum[kk];
    sum += total_sum[kk];
  }
  const double values = 3.0 * static_cast<double>(pixels) * n;
  const nlohmann::json clamped = {
      {"clamped_values", clamped_values},
      {"clamped_fraction", values > 0 ? static_cast<double>(clamped_values) / values : 0.0},
      {"clamped_energy_fraction", sum > 0.0 ? clamped_sum / sum : 0.0},
      {"clamped_values_per_frame", negative},
      {"what", "negative colour values of the relit frames set to 0 in these outputs"}};
  write_file_atomic(dir / "clamped.json", clamped.dump(1) + "\n");
}

}  // namespace relight::stages
