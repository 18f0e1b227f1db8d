// libFuzzer harness of the image readers: the input is written to a scratch file named
// "input.<RELIGHT_FUZZ_EXT>" (one binary per extension, so formats without a magic number are
// reached through the extension fallback) and read by every entry point of src/io that takes an
// image file: read_image_info, read_image, read_envmap, is_integer_image, envmap_header_warning
// and read_exif. A UserError is the expected answer to a bad file; anything else escaping, a
// sanitizer report, or a result breaking the documented contract is a finding.
#include <cmath>
#include <optional>
#include <string>

#include "base/error.h"
#include "fuzz_util.h"
#include "io/envmap.h"
#include "io/exif.h"
#include "io/image_io.h"

namespace {

using relight::Image;
using relight::UserError;
namespace io = relight::io;
namespace fz = relight::fuzz;

void check_image(const Image& image, const char* reader) {
  const std::string who = reader;
  if (image.width <= 0 || image.height <= 0) fz::invariant_failed(who + ": empty image returned");
  if (image.channels != 1 && image.channels != 3 && image.channels != 4)
    fz::invariant_failed(who + ": channel count not 1, 3 or 4");
  if (image.data.size() != image.pixel_count() * static_cast<std::size_t>(image.channels))
    fz::invariant_failed(who + ": data size differs from width * height * channels");
  for (float v : image.data)
    if (!std::isfinite(v)) fz::invariant_failed(who + ": NaN or Inf returned");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path file = fz::scratch_dir() / ("input." RELIGHT_FUZZ_EXT);
  fz::write_bytes(file, data, size);

  std::optional<io::ImageInfo> info;
  try {
    info = io::read_image_info(file);
  } catch (const UserError&) {
  }
  // A compressed file of a few KiB can legitimately hold an image of gigabytes (RLE, deflate):
  // such inputs are read for their header only, so each run stays fast and within memory.
  // The uncompressed readers check the file size before allocating (see tests/unit/io/
  // fuzz_found_test.cpp), which files whose header read_image_info refuses still exercise.
  constexpr long long kMaxDecodedPixels = 1 << 24;
  if (info && static_cast<long long>(info->width) * info->height > kMaxDecodedPixels) return 0;
  try {
    const Image image = io::read_image(file);
    check_image(image, "read_image");
    // read_image_info promises the size and channels read_image gives (it may accept a file
    // whose pixel data read_image then refuses, not the other way round with other numbers).
    if (!info) fz::invariant_failed("read_image accepted a file read_image_info refused");
    if (info->width != image.width || info->height != image.height ||
        info->channels != image.channels)
      fz::invariant_failed("read_image_info says " + std::to_string(info->width) + " x " +
                           std::to_string(info->height) + " x " + std::to_string(info->channels) +
                           ", read_image gives " + std::to_string(image.width) + " x " +
                           std::to_string(image.height) + " x " + std::to_string(image.channels));
  } catch (const UserError&) {
  }
  try {
    io::EnvMapFixes fixes;
    const Image env = io::read_envmap(file, &fixes);
    check_image(env, "read_envmap");
    if (env.channels != 3) fz::invariant_failed("read_envmap: not 3 channels");
    for (float v : env.data)
      if (v < 0.0f) fz::invariant_failed("read_envmap: negative radiance returned");
  } catch (const UserError&) {
  }
  try {
    (void)io::is_integer_image(file);
    (void)io::envmap_header_warning(file);
  } catch (const UserError&) {
  }
  try {
    const io::ExifExposure exif = io::read_exif(file);
    for (const auto& v : {exif.exposure_time, exif.f_number, exif.iso})
      if (v && (!std::isfinite(*v) || *v <= 0.0))
        fz::invariant_failed("read_exif: a value that is not positive and finite");
  } catch (const UserError&) {
  }
  return 0;
}
