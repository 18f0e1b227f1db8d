#include "io/raw.h"

#include <libraw/libraw.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <memory>
#include <string>

#include "base/error.h"
#include "io/codecs.h"

namespace relight::io {

namespace {

constexpr const char* kRawExtensions[] = {".dng", ".cr2", ".cr3", ".nef", ".nrw", ".arw",
                                          ".srf", ".sr2", ".raf", ".orf", ".rw2", ".pef",
                                          ".srw", ".rwl", ".3fr", ".iiq", ".x3f", ".erf",
                                          ".kdc", ".mrw", ".raw", ".mos", ".dcr"};

std::optional<double> positive(double v) {
  if (!(v > 0.0) || !std::isfinite(v)) return std::nullopt;
  return v;
}

/// A LibRaw processor opened on `path` with the linear settings of the file comment.
std::unique_ptr<LibRaw> open_raw(const std::filesystem::path& path) {
  auto raw = std::make_unique<LibRaw>(LIBRAW_OPIONS_NO_DATAERR_CALLBACK | LIBRAW_OPIONS_NO_MEMERR_CALLBACK);
  libraw_output_params_t& p = raw->imgdata.params;
  p.output_bps = 16;
  p.gamm[0] = 1.0;  // linear: no gamma curve, no toe
  p.gamm[1] = 1.0;
  p.no_auto_bright = 1;
  p.use_camera_wb = 1;
  p.use_camera_matrix = 1;
  p.output_color = 1;  // sRGB primaries (linear)
  p.user_flip = 0;
  p.highlight = 0;  // clip
  p.user_qual = 3;  // AHD
  const int rc = raw->open_file(path.string().c_str());
  if (rc != LIBRAW_SUCCESS)
    fail("{}: cannot read this camera RAW file: {}", path.string(), libraw_strerror(rc));
  return raw;
}

// R, G, B multipliers with green 1, or nullopt when any is not positive.
std::optional<std::array<double, 3>> green_one(const float* m) {
  std::array<double, 3> out{m[0], m[1], m[2]};
  if (!(out[0] > 0 && out[1] > 0 && out[2] > 0) || !std::isfinite(out[0] + out[1] + out[2]))
    return std::nullopt;
  const double g = out[1];
  for (double& v : out) v /= g;
  return out;
}

// Daylight: from the colour matrix (pre_mul); unit multipliers when the file has none.
std::array<double, 3> daylight_multipliers(const LibRaw& raw) {
  return green_one(raw.imgdata.color.pre_mul).value_or(std::array<double, 3>{1, 1, 1});
}

std::array<double, 3> as_shot_multipliers(const LibRaw& raw) {
  if (auto m = green_one(raw.imgdata.color.cam_mul)) return *m;
  return daylight_multipliers(raw);
}

}  // namespace

bool is_raw_file(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return std::find(std::begin(kRawExtensions), std::end(kRawExtensions), ext) !=
         std::end(kRawExtensions);
}

RawMetadata read_raw_metadata(const std::filesystem::path& path) {
  const auto raw = open_raw(path);
  const auto& d = raw->imgdata;
  RawMetadata m;
  m.width = d.sizes.width;
  m.height = d.sizes.height;
  m.shutter = positive(d.other.shutter);
  m.aperture = positive(d.other.aperture);
  m.iso = positive(d.other.iso_speed);
  if (d.other.timestamp > 0) m.timestamp = static_cast<double>(d.other.timestamp);
  m.camera = std::string(d.idata.make) + (d.idata.make[0] ? " " : "") + d.idata.model;
  m.black = d.color.black;
  m.white = d.color.maximum;
  m.as_shot = as_shot_multipliers(*raw);
  m.daylight = daylight_multipliers(*raw);
  return m;
}

std::array<double, 3> raw_white_balance(const RawMetadata& m, const RawOptions& options,
                                        const std::string& what) {
  if (!options.white_balance) return options.daylight ? m.daylight : m.as_shot;
  std::array<double, 3> wb = *options.white_balance;
  if (!(wb[0] > 0 && wb[1] > 0 && wb[2] > 0) || !std::isfinite(wb[0] + wb[1] + wb[2]))
    fail("{}: white balance multipliers must be positive, found [{}, {}, {}]", what, wb[0],
         wb[1], wb[2]);
  const double g = wb[1];
  for (double& v : wb) v /= g;
  return wb;
}

Image read_raw(const std::filesystem::path& path, const RawOptions& options) {
  const std::string name = path.string();
  const auto raw = open_raw(path);
  detail::check_dimensions(name, raw->imgdata.sizes.width, raw->imgdata.sizes.height);
  if (options.white_balance || options.daylight) {
    const std::array<double, 3> wb =
        options.white_balance ? raw_white_balance({}, options, name) : daylight_multipliers(*raw);
    auto& p = raw->imgdata.params;
    p.use_camera_wb = 0;
    for (int c = 0; c < 3; ++c) p.user_mul[c] = static_cast<float>(wb[static_cast<size_t>(c)]);
    p.user_mul[3] = static_cast<float>(wb[1]);
  }
  int rc = raw->unpack();
  if (rc == LIBRAW_SUCCESS) rc = raw->dcraw_process();
  if (rc != LIBRAW_SUCCESS)
    fail("{}: cannot decode this camera RAW file: {}", name, libraw_strerror(rc));
  std::unique_ptr<libraw_processed_image_t, void (*)(libraw_processed_image_t*)> img(
      raw->dcraw_make_mem_image(&rc), LibRaw::dcraw_clear_mem);
  if (!img || rc != LIBRAW_SUCCESS)
    fail("{}: cannot decode this camera RAW file: {}", name, libraw_strerror(rc));
  if (img->type != LIBRAW_IMAGE_BITMAP || img->bits != 16 || (img->colors != 3 && img->colors != 1))
    fail("{}: LibRaw gave an unexpected image ({} colours, {} bits)", name, img->colors, img->bits);
  Image out(img->width, img->height, 3);
  const auto* v = reinterpret_cast<const std::uint16_t*>(img->data);
  const std::size_t n = static_cast<std::size_t>(img->width) * img->height;
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c)
      out.data[i * 3 + static_cast<std::size_t>(c)] =
          static_cast<float>(v[i * img->colors + (img->colors == 3 ? c : 0)]) / 65535.0f;
  return out;
}

}  // namespace relight::io
