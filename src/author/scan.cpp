#include "author/scan.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <fstream>
#include <system_error>

#include "base/error.h"
#include "io/image_io.h"
#include "io/raw.h"
#include "manifest/capture.h"

namespace relight::author {

namespace fs = std::filesystem;

namespace {

std::string lower_ext(const fs::path& p) {
  std::string e = p.extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

double file_time(const fs::path& p) {
  std::error_code ec;
  const auto t = fs::last_write_time(p, ec);
  if (ec) return 0;
  const auto sys = std::chrono::file_clock::to_sys(t);
  return std::chrono::duration<double>(sys.time_since_epoch()).count();
}

/// Applies a shutter list file of `dir` (see scan_folder) to the pictures without EXIF times.
void apply_shutter_list(const fs::path& dir, std::vector<Picture>& pictures,
                        std::vector<std::string>& warnings) {
  std::vector<Picture*> open;
  for (Picture& p : pictures)
    if (!p.hdr && !p.exif.exposure_time) open.push_back(&p);
  if (open.empty()) return;
  for (const char* name : {"shutter_times.txt", "exposures.txt"}) {
    std::ifstream in(dir / name);
    if (!in) continue;
    std::vector<std::string> lines;
    for (std::string s; std::getline(in, s);) {
      while (!s.empty() && (s.back() == '\r' || s.back() == ' ')) s.pop_back();
      if (!s.empty()) lines.push_back(s);
    }
    if (lines.size() != open.size()) {
      warnings.push_back(fmt::format("{}: {} lines but {} pictures without an EXIF exposure time; "
                                     "not used",
                                     (dir / name).string(), lines.size(), open.size()));
      continue;
    }
    try {
      std::vector<double> t;
      for (const std::string& l : lines) t.push_back(manifest::parse_shutter(l));
      for (std::size_t i = 0; i < open.size(); ++i) {
        open[i]->listed_shutter = t[i];
        open[i]->listed_source = fmt::format("{} line {}", name, i + 1);
      }
      return;
    } catch (const UserError& e) {
      warnings.push_back(fmt::format("{}: not a list of shutter times ({}); not used",
                                     (dir / name).string(), e.what()));
    }
  }
}

}  // namespace

bool is_picture_name(const fs::path& name) {
  static const char* kExt[] = {".jpg", ".jpeg", ".png", ".tif", ".tiff", ".exr",
                               ".hdr", ".pfm",  ".tga"};
  const std::string e = lower_ext(name);
  return io::is_raw_file(name) || std::find(std::begin(kExt), std::end(kExt), e) != std::end(kExt);
}

std::vector<Picture> scan_folder(const fs::path& dir, std::vector<std::string>& warnings) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) fail("{}: not a folder", dir.string());
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file() && is_picture_name(e.path().filename())) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::vector<Picture> out;
  for (const fs::path& f : files) {
    Picture p;
    p.path = f;
    p.name = f.filename().string();
    try {
      const io::ImageInfo info = io::read_image_info(f);
      p.width = info.width;
      p.height = info.height;
      p.channels = info.channels;
      p.format = info.format;
    } catch (const UserError& e) {
      warnings.push_back(fmt::format("{} (skipped)", e.what()));
      continue;
    }
    p.hdr = p.format == "exr" || p.format == "hdr" || p.format == "pfm";
    if (!p.hdr) {
      try {
        p.exif = io::read_exif(f);
        if (auto w = io::exif_library_warning(f, p.exif)) warnings.push_back(*w);
      } catch (const UserError&) {
        // No readable metadata: the exposure stays undecided (a TODO in the manifest).
      }
    }
    if (p.exif.capture_time) {
      p.time = *p.exif.capture_time;
      p.time_source = "EXIF";
    } else {
      p.time = file_time(f);
      p.time_source = "file time";
    }
    out.push_back(std::move(p));
  }
  apply_shutter_list(dir, out, warnings);
  if (out.empty())
    fail("{}: no pictures found (expected JPEG, PNG, TIFF, EXR, HDR, PFM, TGA or camera RAW "
         "files)",
         dir.string());
  return out;
}

}  // namespace relight::author
