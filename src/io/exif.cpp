#include "io/exif.h"

#include <fmt/format.h>

#include <cmath>
#include <ctime>
#include <mutex>
#include <optional>
#include <set>
#include <string>

#include "base/strings.h"
#include "io/input_file.h"
#include "io/raw.h"

// exiv2 0.27's API hands out std::auto_ptr, deprecated since C++11.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
#include <exiv2/exiv2.hpp>

#include "base/error.h"

namespace relight::io {

namespace {

/// exiv2's log of the read under way on this thread (the handler is process-wide).
thread_local std::vector<std::string>* t_log = nullptr;

void collect_log(int level, const char* text) {
  if (t_log == nullptr || level < Exiv2::LogMsg::warn) return;
  std::string s = text == nullptr ? std::string() : std::string(text);
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  const char* prefix = level >= Exiv2::LogMsg::error ? "Error: " : "Warning: ";
  t_log->push_back(prefix + s);
}

/// Installs collect_log once; from then on exiv2 prints nothing itself.
void install_log_handler() {
  static std::once_flag once;
  std::call_once(once, [] {
    Exiv2::LogMsg::setLevel(Exiv2::LogMsg::warn);
    Exiv2::LogMsg::setHandler(collect_log);
  });
}

std::optional<double> positive(const Exiv2::ExifData& data, const char* key) {
  const auto it = data.findKey(Exiv2::ExifKey(key));
  if (it == data.end() || it->count() == 0) return std::nullopt;
  const Exiv2::Rational r = it->toRational(0);
  double v =
      r.second != 0 ? static_cast<double>(r.first) / r.second : static_cast<double>(it->toFloat(0));
  if (!(v > 0.0) || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::string trim(std::string s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  const auto e = s.find_last_not_of(" \t\r\n");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

std::string text(const Exiv2::ExifData& data, const char* key) {
  const auto it = data.findKey(Exiv2::ExifKey(key));
  return it == data.end() ? std::string() : trim(it->toString());
}

/// "2026:12:17 06:21:09" as seconds since 1970 (the camera's clock, taken as UTC).
std::optional<double> exif_time(const std::string& s) {
  std::tm tm{};
  if (std::sscanf(s.c_str(), "%d:%d:%d %d:%d:%d", &tm.tm_year, &tm.tm_mon, &tm.tm_mday,
                  &tm.tm_hour, &tm.tm_min, &tm.tm_sec) != 6 || tm.tm_year < 1900)
    return std::nullopt;
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  return static_cast<double>(timegm(&tm));
}

ExifExposure from_raw(const std::filesystem::path& path) {
  const RawMetadata m = read_raw_metadata(path);
  ExifExposure s;
  s.exposure_time = m.shutter;
  s.f_number = m.aperture;
  s.iso = m.iso;
  s.capture_time = m.timestamp;
  s.camera = m.camera;
  return s;
}

}  // namespace

ExifExposure read_exif(const std::filesystem::path& path) {
  if (auto why = input_file_problem(path, "an image file"))
    fail("{}: cannot read EXIF data: {}", path.string(), *why);
  if (is_raw_file(path)) return from_raw(path);
  install_log_handler();
  ExifExposure s;
  t_log = &s.library_messages;
  struct Reset {
    ~Reset() { t_log = nullptr; }
  } reset;
  try {
    Exiv2::Image::AutoPtr image = Exiv2::ImageFactory::open(path.string());
    if (image.get() == nullptr) fail("{}: exiv2 cannot open this file", path.string());
    image->readMetadata();
    const Exiv2::ExifData& data = image->exifData();
    if (data.empty()) return s;
    s.exposure_time = positive(data, "Exif.Photo.ExposureTime");
    s.f_number = positive(data, "Exif.Photo.FNumber");
    s.iso = positive(data, "Exif.Photo.ISOSpeedRatings");
    std::string when = text(data, "Exif.Photo.DateTimeOriginal");
    if (when.empty()) when = text(data, "Exif.Image.DateTime");
    s.capture_time = exif_time(when);
    const std::string make = text(data, "Exif.Image.Make"), model = text(data, "Exif.Image.Model");
    s.camera = trim(model.rfind(make, 0) == 0 ? model : trim(make + " " + model));
    s.focal_mm = positive(data, "Exif.Photo.FocalLength");
    s.focal_35mm = positive(data, "Exif.Photo.FocalLengthIn35mmFilm");
    if (const auto xres = positive(data, "Exif.Photo.FocalPlaneXResolution")) {
      std::optional<double> width = positive(data, "Exif.Photo.PixelXDimension");
      if (!width && image->pixelWidth() > 0) width = static_cast<double>(image->pixelWidth());
      const auto unit = positive(data, "Exif.Photo.FocalPlaneResolutionUnit");
      const double mm_per_unit = !unit || *unit == 2 ? 25.4 : *unit == 3 ? 10.0 : *unit == 4 ? 1.0 : 0.0;
      if (width && mm_per_unit > 0) s.sensor_width_mm = *width / *xres * mm_per_unit;
    }
    return s;
  } catch (const Exiv2::AnyError& e) {
    fail("{}: cannot read EXIF data: {}", path.string(), e.what());
  }
}

math::ExposureSettings read_exif_exposure(const std::filesystem::path& path) {
  const ExifExposure e = read_exif(path);
  return {e.exposure_time, e.f_number, e.iso};
}

std::optional<std::string> exif_library_warning(const std::filesystem::path& path,
                                                const ExifExposure& exif) {
  if (exif.library_messages.empty()) return std::nullopt;
  static std::mutex mutex;
  static std::set<std::string> warned;
  {
    const std::lock_guard<std::mutex> lock(mutex);
    if (!warned.insert(std::filesystem::absolute(path).lexically_normal().string()).second)
      return std::nullopt;
  }
  std::vector<std::string> read;
  if (exif.exposure_time) read.push_back(fmt::format("exposure time {} s", *exif.exposure_time));
  if (exif.f_number) read.push_back(fmt::format("f/{}", *exif.f_number));
  if (exif.iso) read.push_back(fmt::format("ISO {}", *exif.iso));
  const std::size_t n = exif.library_messages.size();
  return fmt::format(
      "{}: the EXIF reader (exiv2) reported {} problem{} in this file's metadata, first: \"{}\"; "
      "read anyway: {}",
      path.string(), n, n == 1 ? "" : "s", exif.library_messages.front(),
      read.empty() ? std::string("no exposure data") : join(read, ", "));
}

}  // namespace relight::io
#pragma GCC diagnostic pop
