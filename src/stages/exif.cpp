#include "stages/exif.h"

#include "io/exif.h"

namespace relight::stages {

ExposureSettings read_exif_exposure(const std::filesystem::path& path) {
  const io::ExifExposure e = io::read_exif(path);
  ExposureSettings s;
  s.shutter = e.exposure_time;
  s.aperture = e.f_number;
  s.iso = e.iso;
  return s;
}

}  // namespace relight::stages
