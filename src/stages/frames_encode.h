#pragma once
/// Encoding the published frames as they are made (issue 16, item 4): the `frames` stage hands
/// each relit frame to a FrameEncoder, which composes it (background, interleaving) and encodes
/// it on every core in batches: EXR (half or float, ZIP at zlib level 1: lossless, faster to
/// write and smaller than PIZ on half frames, io::ExrCodec::zip_fast), an 8-bit sRGB PNG (Up
/// filter, zlib level 1: io/png_writer.cpp), the video streamed
/// to one ffmpeg process through a pipe in frame order (no PNG is read back), and the contact
/// sheet from tiles shrunk in memory. No frame is read from disk again.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "math/image.h"

namespace relight::stages {

/// 8-bit sRGB codes of linear values, exactly lround(255 srgb_from_linear(v 2^stops)) (the
/// PNG of io::write_display_png) at a table lookup and a comparison or two per value.
class Srgb8Encoder {
 public:
  explicit Srgb8Encoder(double display_stops);
  /// The code of linear value `v` (NaN and values <= 0 give 0, >= 1 after scaling 255).
  std::uint8_t operator()(float v) const;

 private:
  float scale_ = 1.0f;
  std::vector<float> threshold_;      ///< threshold_[n]: smallest scaled value of code >= n
  std::vector<std::uint8_t> start_;   ///< code at the start of each of kBins bins of [0, 1]
};

/// Options of a FrameEncoder (the `frames` stage's params).
struct FrameEncodeOptions {
  bool exr_half = true;       ///< EXR half (else float)
  bool png = true;            ///< write NNNN.png
  double display_stops = 0;   ///< exposure of the PNGs, video and sheet
  bool contact_sheet = true;  ///< write contact_sheet.png
  bool video = false;         ///< stream rotation.mp4 through ffmpeg
  int fps = 30;
  int threads = 0;  ///< 0: the machine's cores
  int batch = 0;    ///< frames encoded at once; 0: 2 per thread
};

/// Fills `rgb` (width * height * 3 floats, interleaved, linear) with frame `k` from the
/// planar frame `planar` (3 planes of width * height floats), e.g. compositing the background.
using FrameComposer = std::function<void(int k, const float* planar, float* rgb)>;

/// Encodes the frames of one frame set into folder `dir`, in order: add() frames 0 .. n - 1,
/// then finish(). Not copyable.
class FrameEncoder {
 public:
  FrameEncoder(std::filesystem::path dir, int width, int height, int frames,
               FrameEncodeOptions options, FrameComposer composer);
  ~FrameEncoder();
  FrameEncoder(const FrameEncoder&) = delete;
  FrameEncoder& operator=(const FrameEncoder&) = delete;

  /// Takes planar frame k (3 * width * height floats; copied). Frames must come in order.
  void add(int k, const float* planar);
  /// Encodes what is left, closes the video (UserError with ffmpeg's message when it failed)
  /// and writes the contact sheet.
  void finish();

 private:
  void flush();
  void open_video();
  void close_video();

  std::filesystem::path dir_;
  int width_, height_, frames_;
  FrameEncodeOptions o_;
  FrameComposer composer_;
  Srgb8Encoder srgb_;
  int threads_ = 1;
  int batch_size_ = 1;
  std::vector<int> batch_k_;
  std::vector<std::vector<float>> planar_;
  std::vector<std::vector<float>> rgb_;
  std::vector<std::vector<std::uint8_t>> display_;
  std::vector<int> sheet_frames_;  ///< frame index of each contact-sheet tile
  std::vector<Image> sheet_tiles_;
  int sheet_factor_ = 1;
  std::FILE* video_ = nullptr;
  std::filesystem::path video_log_;
};

/// The contact sheet's tile of `frame` (box-filtered down by an integer factor to at most
/// `tile_width` pixels wide, as contact_sheet does).
Image contact_sheet_tile(const Image& frame, int tile_width);

/// The reduction factor contact_sheet_tile uses for frames `width` wide.
int contact_sheet_factor(int width, int tile_width);

/// A contact sheet of equally sized `tiles` on a grid of ceil(sqrt(n)) columns with 2-pixel
/// black gutters (`tiles` must not be empty).
Image contact_sheet_from_tiles(const std::vector<Image>& tiles);

}  // namespace relight::stages
