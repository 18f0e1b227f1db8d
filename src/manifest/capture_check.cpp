// Meaning of a capture manifest: checks that need the whole manifest or the files it names
// (ids and references, image files and sizes, probes, masks, patches, light-stage tables), and
// the EXIF exposure times that brackets without a shutter take.
#include "manifest/capture_check.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <vector>
#include <string>

#include "base/error.h"
#include "base/files.h"
#include "base/strings.h"
#include "io/exif.h"
#include "io/raw.h"
#include "io/image_io.h"
#include "io/input_file.h"
#include "io/number_table.h"

namespace relight::manifest::detail {

namespace fs = std::filesystem;

namespace {
// ---------------------------------------------------------------------------------------------
// Meaning: checks that need the whole manifest or the files it names.

// Bounds of light-stage tables, checked where they are read (validate and run alike).
constexpr double kMinDirectionLength = 1e-100, kMaxDirectionLength = 1e100;
constexpr double kMinIntensity = 1e-6, kMaxIntensity = 1e6;
constexpr float kHalfMax = 65504.0f;

std::string size_text(const io::ImageInfo& i) { return fmt::format("{}x{}", i.width, i.height); }

class CaptureChecker {
 public:
  CaptureChecker(Reader& r, const CaptureManifest& m) : r_(r), m_(m) {}

  void check() {
    ids();
    bracket_images();
    probes();
    masks();
    patches();
    light_stage();
    if (m_.ground_truth) readable(m_.ground_truth->scene, "ground_truth.scene");
  }

 private:
  // The header of an image, or nullopt after recording why it cannot be used.
  std::optional<io::ImageInfo> image(const Located<fs::path>& p, const std::string& field) {
    auto it = cache_.find(p.value);
    if (it != cache_.end()) {
      if (!it->second) r_.problem(p.loc, field, errors_.at(p.value));
      return it->second;
    }
    std::error_code ec;
    std::optional<io::ImageInfo> info;
    std::string error;
    if (auto why = io::input_file_problem(p.value, "an image file")) {
      error = *why == "no such file" ? fmt::format("file not found: {}", p.value.string())
                                     : fmt::format("{}: {}", p.value.string(), *why);
    } else {
      try {
        info = io::read_image_info(p.value);
        if (auto big = io::image_size_problem(*info)) {
          error = fmt::format("{}: {}", p.value.string(), *big);
          info.reset();
        }
      } catch (const UserError& e) {
        error = fmt::format("expected a readable image, found: {}", e.what());
      }
    }
    cache_[p.value] = info;
    if (!info) {
      errors_[p.value] = error;
      r_.problem(p.loc, field, error);
    } else {
      saturation_warning(p, field, *info);
    }
    return info;
  }

  // An HDR image with pixels beyond the largest half float makes every relit frame saturate
  // there (at 65504 in half EXR outputs): a warning here, at the input, with the count.
  void saturation_warning(const Located<fs::path>& p, const std::string& field,
                          const io::ImageInfo& info) {
    if (info.format != "exr" && info.format != "pfm" && info.format != "hdr" &&
        info.format != "tiff")
      return;
    std::size_t count = 0;
    float peak = 0;
    try {
      const Image image = io::read_image(p.value);
      const auto ch = static_cast<std::size_t>(image.channels);
      for (std::size_t i = 0; i + ch <= image.data.size(); i += ch) {
        float m = *std::max_element(image.data.begin() + static_cast<std::ptrdiff_t>(i),
                                    image.data.begin() + static_cast<std::ptrdiff_t>(i + ch));
        if (m > kHalfMax) ++count;
        peak = std::max(peak, m);
      }
    } catch (const UserError&) {
      return;  // a decoding error is reported by the stage that reads the pixels
    }
    if (count > 0)
      r_.problems().warn(
          p.loc,
          fmt::format("{}: {}: {} pixel{} above {} (the largest half float; peak {:g}): "
                      "relit frames saturate there in half-float outputs",
                      field, p.value.string(), count, count == 1 ? "" : "s", kHalfMax, peak));
  }

  bool readable(const Located<fs::path>& p, const std::string& field) {
    if (auto why = io::input_file_problem(p.value)) {
      r_.problem(p.loc, field,
                 *why == "no such file"
                     ? fmt::format("file not found or unreadable: {}", p.value.string())
                     : fmt::format("{}: {}", p.value.string(), *why));
      return false;
    }
    if (!std::ifstream(p.value)) {
      r_.problem(p.loc, field, fmt::format("file not found or unreadable: {}", p.value.string()));
      return false;
    }
    return true;
  }

  void ids() {
    std::map<std::string, const Condition*> seen;
    std::vector<std::string> all;
    for (const auto& c : m_.conditions) {
      if (!c.id.loc.known()) continue;
      auto [it, fresh] = seen.emplace(c.id.value, &c);
      if (!fresh)
        r_.problem(c.id.loc, "id",
                   fmt::format("duplicate condition id '{}' (first defined at line {})", c.id.value,
                               it->second->id.loc.line));
      else
        all.push_back(c.id.value);
    }
    for (std::size_t i = 0; i < m_.conditions.size(); ++i) {
      const auto& c = m_.conditions[i];
      std::string f = field_key(field_index("conditions", i), "overlap_of");
      if (!c.overlap_of) continue;
      const auto& o = c.overlap_of->value;
      if (o == c.id.value)
        r_.problem(c.overlap_of->loc, f,
                   fmt::format("a condition cannot overlap itself ('{}')", o));
      else if (!seen.count(o))
        r_.problem(c.overlap_of->loc, f,
                   fmt::format("expected the id of another condition, found '{}'{}", o,
                               did_you_mean(o, all)));
    }
    for (const auto& set : m_.mask_sets) {
      for (const auto& mask : set.masks) {
        if (!seen.count(mask.condition.value))
          r_.problem(mask.condition.loc, field_key("mask_sets", set.name.value),
                     fmt::format("expected a condition id, found '{}'{}", mask.condition.value,
                                 did_you_mean(mask.condition.value, all)));
      }
    }
  }

  void bracket_images() {
    std::optional<std::pair<io::ImageInfo, std::string>> first;  // size of the object images
    for (std::size_t i = 0; i < m_.conditions.size(); ++i) {
      const auto& c = m_.conditions[i];
      for (std::size_t j = 0; j < c.brackets.size(); ++j) {
        std::string f = field_index(field_key(field_index("conditions", i), "brackets"), j);
        if (c.brackets[j].loc.line == c.brackets[j].image.loc.line &&
            c.brackets[j].loc.col == c.brackets[j].image.loc.col)
          f = field_index(field_key(field_index("conditions", i), "images"), j);
        else
          f = field_key(f, "image");
        auto info = image(c.brackets[j].image, f);
        if (!info) continue;
        if (!first) {
          first = {{*info, f}};
        } else if (info->width != first->first.width || info->height != first->first.height) {
          r_.problem(c.brackets[j].image.loc, f,
                     fmt::format("expected an image of {} like {}, found {}",
                                 size_text(first->first), first->second, size_text(*info)));
        }
      }
      if (c.tinted.value && m_.colour_patches.empty())
        r_.problem(c.tinted.loc, field_key(field_index("conditions", i), "tinted"),
                   "a tinted condition needs 'colour_patches' (a white-wall rectangle) for its "
                   "colour factor, found none");
    }
    if (first) object_size_ = first->first;
    // A light-stage capture checks its mask against its images in light_stage() (once: a
    // missing mask is one problem, not two).
    if (m_.object_mask && !m_.light_stage) same_size(*m_.object_mask, "object_mask");
    if (m_.invalid_pixels.mask) same_size(*m_.invalid_pixels.mask, "invalid_pixels.mask");
  }

  void same_size(const Located<fs::path>& p, const std::string& field) {
    auto info = image(p, field);
    if (info && object_size_) {
      if (info->width != object_size_->width || info->height != object_size_->height)
        r_.problem(p.loc, field,
                   fmt::format("expected the size of the object images ({}), found {}",
                               size_text(*object_size_), size_text(*info)));
    }
  }

  void probes() {
    for (std::size_t i = 0; i < m_.conditions.size(); ++i) {
      const auto& c = m_.conditions[i];
      if (!c.probe) continue;
      std::string f = field_key(field_index("conditions", i), "probe");
      std::optional<io::ImageInfo> size;
      for (std::size_t j = 0; j < c.probe->brackets.size(); ++j) {
        const auto& b = c.probe->brackets[j];
        // A probe given by `image:` or `latlong:` has one entry with no exposure.
        std::string fb = field_key(f, "image");
        if (b.shutter || b.stops)
          fb = field_key(field_index(field_key(f, "brackets"), j), "image");
        else if (c.probe->format.value == ProbeFormat::latlong)
          fb = field_key(f, "latlong");
        auto info = image(b.image, fb);
        if (!info) continue;
        if (!size) {
          size = info;
        } else if (info->width != size->width || info->height != size->height) {
          r_.problem(b.image.loc, fb,
                     fmt::format("expected an image of {} like the first probe bracket, found {}",
                                 size_text(*size), size_text(*info)));
        }
      }
      if (!size) continue;
      if (c.probe->format.value == ProbeFormat::latlong && size->width != 2 * size->height)
        r_.problem(c.probe->brackets.front().image.loc, field_key(f, "latlong"),
                   fmt::format("expected a lat-long image with width = 2 x height, found {}",
                               size_text(*size)));
      if (c.probe->circle) {
        const Circle& k = c.probe->circle->value;
        if (k.cx - k.r < 0 || k.cy - k.r < 0 || k.cx + k.r > size->width ||
            k.cy + k.r > size->height)
          r_.problem(c.probe->circle->loc, field_key(f, "circle"),
                     fmt::format("expected a circle inside the {} probe image, found [{}, {}, {}] "
                                 "(spans x {}..{}, y {}..{})",
                                 size_text(*size), k.cx, k.cy, k.r, k.cx - k.r, k.cx + k.r,
                                 k.cy - k.r, k.cy + k.r));
      }
    }
  }

  void masks() {
    for (const auto& set : m_.mask_sets) {
      std::optional<std::pair<io::ImageInfo, std::string>> first;
      for (const auto& mask : set.masks) {
        std::string f = field_key(field_key("mask_sets", set.name.value), mask.condition.value);
        auto info = image(mask.image, f);
        if (!info) continue;
        if (!first) {
          first = {{*info, mask.condition.value}};
        } else if (info->width != first->first.width || info->height != first->first.height) {
          r_.problem(mask.image.loc, f,
                     fmt::format("expected a mask of {} like the mask of '{}', found {}",
                                 size_text(first->first), first->second, size_text(*info)));
        }
      }
    }
  }

  void patches() {
    if (!object_size_) return;
    for (std::size_t i = 0; i < m_.colour_patches.size(); ++i) {
      const Rect& rc = m_.colour_patches[i].rect.value;
      if (rc.x + rc.w > object_size_->width || rc.y + rc.h > object_size_->height)
        r_.problem(m_.colour_patches[i].rect.loc,
                   field_key(field_index("colour_patches", i), "rect"),
                   fmt::format("expected a rectangle inside the {} object images, found [{}, {}, "
                               "{}, {}]",
                               size_text(*object_size_), rc.x, rc.y, rc.w, rc.h));
    }
  }

  // A light-stage table read with the stage's grammar; records a problem and returns nullopt
  // when the file is unreadable or malformed.
  std::optional<std::vector<io::NumberLine>> light_table(
      const Located<fs::path>& p, const std::string& field, bool single_values_allowed,
      std::optional<std::size_t> expected = std::nullopt) {
    if (!readable(p, field)) return std::nullopt;
    try {
      const std::string source = p.value.string();
      return io::strip_count(io::number_lines(read_file_text(p.value), source), source,
                             single_values_allowed, expected);
    } catch (const UserError& e) {
      r_.problem(p.loc, field, e.what());
      return std::nullopt;
    }
  }

  void light_stage() {
    if (!m_.light_stage) return;
    const LightStage& ls = *m_.light_stage;
    std::optional<std::size_t> lights;
    if (ls.directions.loc.known()) {
      // The light_directions stage's own grammar (io/number_table.h): '#' comments, blank
      // lines, commas, CRLF and an optional count line.
      const std::string field = ls.positions ? "light_stage.positions" : "light_stage.directions";
      if (auto rows = light_table(ls.directions, field, false)) {
        bool ok = true;
        for (const auto& row : *rows) {
          std::string why;
          if (row.values.size() != 3) {
            why = fmt::format("expected three numbers 'x y z' (a {}), found {}",
                              ls.positions ? "position" : "direction", row.values.size());
          } else if (ls.positions) {
            if (!std::all_of(row.values.begin(), row.values.end(),
                             [](double v) { return std::abs(v) <= 1e12; }))
              why = "expected a position with coordinates within +-1e12 world units";
          } else {
            // The stage normalises each direction: its length must survive squaring.
            double len = std::hypot(row.values[0], row.values[1], row.values[2]);
            if (!(len >= kMinDirectionLength && len <= kMaxDirectionLength))
              why = fmt::format(
                  "expected a direction of length in [{:g}, {:g}] (it is normalised), "
                  "found length {}",
                  kMinDirectionLength, kMaxDirectionLength, len);
          }
          if (why.empty()) continue;
          r_.problem(ls.directions.loc, field,
                     fmt::format("{}:{}: {}", ls.directions.value.string(), row.line, why));
          ok = false;
          break;
        }
        if (ok) lights = rows->size();
      }
    }
    if (ls.intensities) {
      if (auto rows = light_table(*ls.intensities, "light_stage.intensities", true, lights)) {
        bool ok = true;
        for (const auto& row : *rows) ok = ok && (row.values.size() == 1 || row.values.size() == 3);
        for (const auto& row : *rows) {
          auto bad = std::find_if(row.values.begin(), row.values.end(), [](double v) {
            return !(v >= kMinIntensity && v <= kMaxIntensity);
          });
          if (bad == row.values.end()) continue;
          r_.problem(
              ls.intensities->loc, "light_stage.intensities",
              fmt::format("{}:{}: expected intensities in [{:g}, {:g}] (the relighting weights "
                          "are divided by them: outside this range they leave the range "
                          "of the half-float frames), found {}",
                          ls.intensities->value.string(), row.line, kMinIntensity, kMaxIntensity,
                          *bad));
          break;
        }
        if (!ok || (lights && rows->size() != *lights))
          r_.problem(ls.intensities->loc, "light_stage.intensities",
                     fmt::format("expected {} lines of 'i' or 'r g b' (one per light) in {}, "
                                 "found {} lines",
                                 lights ? std::to_string(*lights) : "N",
                                 ls.intensities->value.string(), rows->size()));
      }
    }
    if (lights && !ls.images.empty() && ls.images.size() != *lights)
      r_.problem(ls.pattern ? ls.pattern->loc : ls.images.front().loc, "light_stage",
                 fmt::format("expected one image per light ({} directions), found {} image{}",
                             *lights, ls.images.size(), ls.images.size() == 1 ? "" : "s"));
    std::optional<io::ImageInfo> first;
    for (std::size_t i = 0; i < ls.images.size(); ++i) {
      std::string f = ls.pattern ? fmt::format("light_stage.pattern (image {})", i)
                                 : field_index("light_stage.images", i);
      auto info = image(ls.images[i], f);
      if (!info) continue;
      if (!first) {
        first = info;
        object_size_ = info;
      } else if (info->width != first->width || info->height != first->height) {
        r_.problem(ls.images[i].loc, f,
                   fmt::format("expected an image of {} like the first, found {}",
                               size_text(*first), size_text(*info)));
      }
    }
    if (m_.object_mask) same_size(*m_.object_mask, "object_mask");
  }

  Reader& r_;
  const CaptureManifest& m_;
  std::optional<io::ImageInfo> object_size_;
  std::map<fs::path, std::optional<io::ImageInfo>> cache_;
  std::map<fs::path, std::string> errors_;
};

}  // namespace

namespace {

// Brackets that give neither 'shutter' nor 'stops' take the picture's EXIF exposure time; a
// picture without one is a problem naming the bracket's field and the file.
void exif_shutters(Reader& r, CaptureManifest& m) {
  auto fill = [&](Bracket& b, const std::string& field, bool base_shutter) {
    if (!b.shutter_from_exif || b.shutter || b.stops || b.image.value.empty()) return;
    std::error_code ec;
    if (!fs::exists(b.image.value, ec)) return;  // the checker reports the missing file
    std::optional<double> t;
    std::string why = "has no EXIF exposure time (Exif.Photo.ExposureTime)";
    try {
      const io::ExifExposure e = io::read_exif(b.image.value);
      t = e.exposure_time;
      if (auto w = io::exif_library_warning(b.image.value, e)) r.problems().warn(b.loc, *w);
    } catch (const UserError& e) {
      why = fmt::format("has no readable EXIF block ({})", e.what());
    }
    if (!t) {
      // The picture as seen from the manifest's folder (how the manifest names it).
      fs::path shown = fs::absolute(b.image.value)
                           .lexically_normal()
                           .lexically_relative(fs::absolute(m.folder).lexically_normal());
      if (shown.empty()) shown = b.image.value;
      if (base_shutter) {  // a condition's one picture at its 'shutter'
        b.shutter_from_exif = false;
        return;
      }
      r.problem(b.loc, field_key(field, "shutter"),
                fmt::format("expected 'shutter' (like 1/15) or 'stops' (like +2/3), or a picture "
                            "carrying its exposure time in EXIF; found neither: {} {}",
                            shown.string(), why));
      return;
    }
    b.shutter = Located<double>{*t, b.loc};
    b.shutter_from_exif = true;
  };
  for (std::size_t i = 0; i < m.conditions.size(); ++i) {
    Condition& c = m.conditions[i];
    const std::string f = field_key(field_index("conditions", i), "brackets");
    // Without EXIF, a condition's single picture may take the condition's own 'shutter'.
    const bool base = c.shutter.has_value() && c.brackets.size() == 1;
    for (std::size_t j = 0; j < c.brackets.size(); ++j)
      fill(c.brackets[j], field_index(f, j), base);
    // A probe given as one picture (image:, latlong:) has no exposure: only bracket lists.
    if (c.probe && c.probe->brackets.size() > 1)
      for (std::size_t j = 0; j < c.probe->brackets.size(); ++j)
        fill(
            c.probe->brackets[j],
            field_index(field_key(field_key(field_index("conditions", i), "probe"), "brackets"), j),
            false);
  }
}

/// An HDR picture by its extension (EXR, Radiance, PFM): linear whatever the response says.
bool is_float_image_name(const fs::path& p) {
  std::string ext = p.extension().string();
  for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return ext == ".exr" || ext == ".hdr" || ext == ".pfm" || ext == ".pic";
}

/// Camera RAW brackets are read linear (io/raw.h): `camera.response: linear` is implied, any
/// other response is refused, and RAW brackets mixed with 8/16-bit ones (whose response is
/// not linear) are refused too.
void raw_response(Reader& r, CaptureManifest& m) {
  const Bracket* raw = nullptr;
  const Bracket* coded = nullptr;
  auto look = [&](const std::vector<Bracket>& brackets) {
    for (const Bracket& b : brackets) {
      if (io::is_raw_file(b.image.value)) {
        if (raw == nullptr) raw = &b;
      } else if (coded == nullptr && !is_float_image_name(b.image.value)) {
        coded = &b;
      }
    }
  };
  for (const Condition& c : m.conditions) {
    look(c.brackets);
    if (c.probe && c.probe->brackets.size() > 1) look(c.probe->brackets);
  }
  if (raw == nullptr) {
    if (m.camera.white_balance.loc.known())
      r.problem(m.camera.white_balance.loc, "camera.white_balance",
                "only for camera RAW brackets (DNG, CR2, NEF, ...), found none");
    return;
  }
  if (coded != nullptr) {
    r.problem(coded->image.loc, "image",
              fmt::format("mixes camera RAW pictures ({}) with 8/16-bit ones ({}): RAW files are "
                          "read linear and one camera response applies to all; convert them to "
                          "one kind",
                          raw->image.value.filename().string(),
                          coded->image.value.filename().string()));
    return;
  }
  if (!m.camera.response.loc.known()) {
    m.camera.response.value = Response::linear;
    m.camera.response_from_raw = true;
    return;
  }
  if (m.camera.response.value != Response::linear)
    r.problem(m.camera.response.loc, "camera.response",
              fmt::format("the brackets are camera RAW files ({}), read linear: expected "
                          "'linear' or no camera.response, found '{}'",
                          raw->image.value.filename().string(),
                          response_name(m.camera.response.value)));
}

}  // namespace

void check_capture_meaning(Reader& r, CaptureManifest& m) {
  raw_response(r, m);
  exif_shutters(r, m);
  CaptureChecker(r, m).check();
}

}  // namespace relight::manifest::detail
