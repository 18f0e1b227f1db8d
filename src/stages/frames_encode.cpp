#include "stages/frames_encode.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cassert>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <thread>
#include <utility>

#include "artifacts/frames.h"
#include "base/error.h"
#include "base/files.h"
#include "io/image_io.h"
#include "stages/frames.h"
#include "stages/parallel.h"

namespace relight::stages {

using artifacts::frame_file_name;

namespace {

constexpr int kBins = 4096;

/// The 8-bit code io::write_display_png gives a scaled value.
int reference_code(float scaled) {
  return static_cast<int>(
      std::lround(std::clamp(static_cast<double>(io::srgb_from_linear(scaled)), 0.0, 1.0) * 255));
}

/// Bits of a non-negative float (monotonic in the value).
std::uint32_t bits_of(float v) {
  std::uint32_t b = 0;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

float float_of(std::uint32_t b) {
  float v = 0;
  std::memcpy(&v, &b, sizeof v);
  return v;
}

}  // namespace

Srgb8Encoder::Srgb8Encoder(double display_stops)
    : scale_(static_cast<float>(std::exp2(display_stops))), threshold_(257), start_(kBins) {
  // threshold_[n]: the smallest float in [0, 1] whose code is >= n (binary search on the bit
  // pattern, monotonic for non-negative floats); above 1 every value is 255.
  threshold_[0] = 0.0f;
  for (int n = 1; n <= 255; ++n) {
    std::uint32_t lo = 0, hi = bits_of(1.0f);
    while (lo < hi) {
      const std::uint32_t mid = lo + (hi - lo) / 2;
      if (reference_code(float_of(mid)) >= n)
        hi = mid;
      else
        lo = mid + 1;
    }
    threshold_[static_cast<std::size_t>(n)] = float_of(lo);
  }
  threshold_[256] = INFINITY;
  for (int b = 0; b < kBins; ++b) {
    const float lo = static_cast<float>(b) / kBins;
    int c = 0;
    while (c < 255 && threshold_[static_cast<std::size_t>(c) + 1] <= lo) ++c;
    start_[static_cast<std::size_t>(b)] = static_cast<std::uint8_t>(c);
  }
}

std::uint8_t Srgb8Encoder::operator()(float v) const {
  const float y = v * scale_;
  if (!(y > 0.0f)) return 0;
  if (y >= 1.0f) return 255;
  int c = start_[static_cast<std::size_t>(std::min(static_cast<int>(y * kBins), kBins - 1))];
  while (y >= threshold_[static_cast<std::size_t>(c) + 1]) ++c;
  return static_cast<std::uint8_t>(c);
}

int contact_sheet_factor(int width, int tile_width) {
  return std::max(1, (width + tile_width - 1) / tile_width);
}

Image contact_sheet_tile(const Image& img, int tile_width) {
  const int factor = contact_sheet_factor(img.width, tile_width);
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

Image contact_sheet_from_tiles(const std::vector<Image>& tiles) {
  assert(!tiles.empty());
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

FrameEncoder::FrameEncoder(std::filesystem::path dir, int width, int height, int frames,
                           FrameEncodeOptions options, FrameComposer composer)
    : dir_(std::move(dir)),
      width_(width),
      height_(height),
      frames_(frames),
      o_(options),
      composer_(std::move(composer)),
      srgb_(options.display_stops) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads_ = std::clamp(o_.threads > 0 ? o_.threads : cores, 1, 64);
  batch_size_ = std::clamp(o_.batch > 0 ? o_.batch : 2 * threads_, 1, std::max(frames, 1));
  // Evenly spaced frames for the sheet: frame k is tile t when k = floor(t n / tiles).
  if (o_.contact_sheet) {
    const int tiles = std::min(frames, 36);
    for (int t = 0; t < tiles; ++t)
      sheet_frames_.push_back(static_cast<int>(static_cast<long long>(t) * frames / tiles));
    sheet_tiles_.resize(sheet_frames_.size());
  }
  if (o_.video) open_video();
}

FrameEncoder::~FrameEncoder() {
  if (video_ != nullptr) {
    pclose(video_);
    std::error_code ec;
    std::filesystem::remove(video_log_, ec);
  }
}

void FrameEncoder::open_video() {
  // Frames go to ffmpeg as raw 8-bit RGB on its stdin, as they are made (the sRGB bytes of the
  // PNGs); H.264 (libx264, yuv420p, even size) or MPEG-4 part 2 when libx264 is missing.
  const bool x264 = std::system(
                        "ffmpeg -hide_banner -loglevel error -encoders 2>/dev/null | grep -q "
                        "' libx264 '") == 0;
  video_log_ = temporary_path_beside(dir_ / "rotation.mp4").string() + ".log";
  const std::string cmd = fmt::format(
      "ffmpeg -nostdin -y -loglevel error -f rawvideo -pix_fmt rgb24 -s {}x{} -framerate {} -i "
      "pipe:0 -vf 'scale=trunc(iw/2)*2:trunc(ih/2)*2' -c:v {} -pix_fmt yuv420p -r {} '{}' "
      ">'{}' 2>&1",
      width_, height_, o_.fps, x264 ? "libx264 -preset superfast -crf 20" : "mpeg4 -q:v 3",
      o_.fps, (dir_ / "rotation.mp4").string(), video_log_.string());
  // "-nostdin" only stops ffmpeg reading keyboard commands; pipe:0 is still its input.
  std::signal(SIGPIPE, SIG_IGN);  // a dead ffmpeg is reported by pclose, not by a signal
  video_ = popen(cmd.c_str(), "w");
  if (video_ == nullptr)
    fail("{}: cannot start ffmpeg: {}", (dir_ / "rotation.mp4").string(), std::strerror(errno));
}

void FrameEncoder::close_video() {
  if (video_ == nullptr) return;
  const int rc = pclose(video_);
  video_ = nullptr;
  std::string output;
  if (rc != 0) {
    try {
      output = read_file_text(video_log_);
    } catch (const UserError&) {
    }
  }
  std::error_code ec;
  std::filesystem::remove(video_log_, ec);
  if (rc != 0)
    fail("{}: ffmpeg failed to encode the frames: {}", (dir_ / "rotation.mp4").string(), output);
}

void FrameEncoder::add(int k, const float* planar) {
  const std::size_t n = static_cast<std::size_t>(width_) * height_ * 3;
  const std::size_t slot = batch_k_.size();
  if (planar_.size() <= slot) {
    planar_.emplace_back(n);
    rgb_.emplace_back(n);
    display_.emplace_back(n);
  }
  std::copy(planar, planar + n, planar_[slot].begin());
  batch_k_.push_back(k);
  if (static_cast<int>(batch_k_.size()) >= batch_size_) flush();
}

void FrameEncoder::flush() {
  const int count = static_cast<int>(batch_k_.size());
  if (count == 0) return;
  const std::size_t n = static_cast<std::size_t>(width_) * height_ * 3;
  io::WriteOptions wo;
  wo.exr_pixel = o_.exr_half ? io::ExrPixelType::half : io::ExrPixelType::float32;
  wo.exr_codec = io::ExrCodec::zip_fast;
  wo.atomic = false;  // our own output folder: the executor flushes and commits it
  std::atomic<int> next{0};
  on_threads(std::min(threads_, count), [&](int) {
    for (int b = next++; b < count; b = next++) {
      const int k = batch_k_[static_cast<std::size_t>(b)];
      std::vector<float>& rgb = rgb_[static_cast<std::size_t>(b)];
      composer_(k, planar_[static_cast<std::size_t>(b)].data(), rgb.data());
      Image img;  // takes the slot's buffer: no 3WH allocation per frame
      img.width = width_;
      img.height = height_;
      img.channels = 3;
      img.data.swap(rgb);
      io::write_image(dir_ / frame_file_name(k, ".exr"), img, wo);
      std::vector<std::uint8_t>& d = display_[static_cast<std::size_t>(b)];
      for (std::size_t i = 0; i < n; ++i) d[i] = srgb_(img.data[i]);
      if (o_.png)
        io::write_rgb8_png(dir_ / frame_file_name(k, ".png"), d.data(), width_, height_, 1,
                           false);
      const auto t = std::find(sheet_frames_.begin(), sheet_frames_.end(), k);
      if (t != sheet_frames_.end())
        sheet_tiles_[static_cast<std::size_t>(t - sheet_frames_.begin())] =
            contact_sheet_tile(img, 256);
      img.data.swap(rgb);
    }
  });
  if (video_ != nullptr)
    for (int b = 0; b < count; ++b)
      if (std::fwrite(display_[static_cast<std::size_t>(b)].data(), 1, n, video_) != n) {
        close_video();  // reports ffmpeg's message
        fail("{}: ffmpeg stopped reading frames", (dir_ / "rotation.mp4").string());
      }
  batch_k_.clear();
}

void FrameEncoder::finish() {
  flush();
  close_video();
  if (o_.contact_sheet && !sheet_tiles_.empty())
    io::write_display_png(dir_ / artifacts::kContactSheetFile,
                          contact_sheet_from_tiles(sheet_tiles_), o_.display_stops);
}

}  // namespace relight::stages
