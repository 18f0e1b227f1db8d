// Decoding and checking of capture manifests. Structure first (what the schema says, with the
// same bounds), then meaning (files, sizes, references between conditions).
#include "manifest/capture.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>

#include "base/error.h"
#include "base/files.h"
#include "base/strings.h"
#include "io/exif.h"
#include "manifest/todo.h"
#include "io/image_io.h"
#include "io/input_file.h"
#include "io/number_table.h"
#include "manifest/capture_check.h"
#include "manifest/decode.h"

namespace relight::manifest {

using detail::field_index;
using detail::field_key;
using detail::Reader;
using detail::YType;
using detail::ytype;
namespace fs = std::filesystem;

std::optional<double> camera_fov_deg(const Camera& camera) {
  if (camera.fov_deg) return camera.fov_deg->value;
  if (camera.focal_mm && camera.sensor_mm)
    return 2.0 * std::atan(camera.sensor_mm->value / (2.0 * camera.focal_mm->value)) * 180.0 /
           3.14159265358979323846;
  return std::nullopt;
}

const char* response_name(Response response) {
  switch (response) {
    case Response::linear:
      return "linear";
    case Response::gamma:
      return "gamma";
    case Response::srgb:
      return "srgb";
    case Response::calibrate:
      return "calibrate";
  }
  return "?";
}

const char* role_name(Role role) {
  switch (role) {
    case Role::normal:
      return "normal";
    case Role::reference:
      return "reference";
    case Role::dark_room:
      return "dark_room";
  }
  return "?";
}

const Condition* CaptureManifest::reference() const {
  for (const auto& c : conditions)
    if (c.role.value == Role::reference) return &c;
  return nullptr;
}

const Condition* CaptureManifest::dark_room() const {
  for (const auto& c : conditions)
    if (c.role.value == Role::dark_room) return &c;
  return nullptr;
}

const Condition* CaptureManifest::find_condition(const std::string& id) const {
  for (const auto& c : conditions)
    if (c.id.value == id) return &c;
  return nullptr;
}

namespace {

bool has(const YAML::Node& map, const char* key) { return map.IsMap() && map[key].IsDefined(); }

// The value of `key` in a mapping (undefined node when absent).
YAML::Node at(const YAML::Node& map, const char* key) { return map[key]; }

class CaptureDecoder {
 public:
  CaptureDecoder(Reader& r, CaptureManifest& m) : r_(r), m_(m) {}

  void decode(const YAML::Node& root) {
    if (!r_.mapping(root, "", "a capture manifest")) return;
    r_.keys(root, "",
            {"capture", "description", "camera", "invalid_pixels", "object_mask", "conditions",
             "colour_patches", "mask_sets", "light_stage", "ground_truth", "geometry"},
            {"capture"});
    if (has(root, "capture")) {
      if (auto s = r_.string(at(root, "capture"), "capture")) m_.name = *s;
    }
    if (has(root, "description")) {
      if (auto s = r_.string(at(root, "description"), "description", false)) m_.description = *s;
    }
    if (has(root, "camera")) camera(at(root, "camera"));
    if (has(root, "invalid_pixels")) invalid_pixels(at(root, "invalid_pixels"));
    if (has(root, "object_mask")) m_.object_mask = r_.path(at(root, "object_mask"), "object_mask");
    bool conds = has(root, "conditions"), stage = has(root, "light_stage");
    if (conds == stage)
      r_.problem(root, "",
                 conds ? "expected either 'conditions' or 'light_stage', found both"
                       : "expected 'conditions' (an office-room or free-form capture) or "
                         "'light_stage' (a light-stage capture), found neither");
    if (conds) conditions(at(root, "conditions"));
    if (has(root, "colour_patches")) colour_patches(at(root, "colour_patches"));
    if (has(root, "mask_sets")) mask_sets(at(root, "mask_sets"));
    if (stage) light_stage(at(root, "light_stage"));
    if (has(root, "ground_truth")) ground_truth(at(root, "ground_truth"));
    if (has(root, "geometry")) {
      if (stage)
        r_.problem(at(root, "geometry"), "geometry",
                   "a light stage gives its geometry under 'light_stage' (light_stage.geometry, "
                   "with positions)");
      else
        m_.geometry = near_geometry(at(root, "geometry"), "geometry");
    }
    if (conds) position_lights(root);
  }

 private:
  void camera(const YAML::Node& n) {
    m_.camera.loc = r_.loc(n);
    if (!r_.mapping(n, "camera", "response and its parameters")) return;
    r_.keys(n, "camera",
            {"response", "gamma", "smoothness", "solver", "white_balance", "fov_deg", "focal_mm",
             "sensor_mm"},
            // RAW brackets imply `response: linear`, so a white balance may stand alone.
            has(n, "white_balance") ? std::vector<std::string>{} : std::vector<std::string>{"response"});
    lens(n);
    if (has(n, "white_balance")) white_balance(at(n, "white_balance"));
    if (has(n, "response")) {
      if (auto c = r_.choice(at(n, "response"), "camera.response",
                             {"linear", "gamma", "srgb", "calibrate"}))
        m_.camera.response = {static_cast<Response>(c->value), c->loc};
    }
    if (has(n, "gamma")) {
      if (auto g = r_.number(at(n, "gamma"), "camera.gamma", 0.1, 10)) m_.camera.gamma = *g;
    }
    if (has(n, "smoothness")) {
      if (auto s = r_.number(at(n, "smoothness"), "camera.smoothness", 0, 1e6))
        m_.camera.smoothness = *s;
    }
    if (has(n, "solver")) {
      static const char* const kSolvers[] = {"auto", "debevec_malik", "robertson",
                                             "mitsunaga_nayar"};
      if (auto c = r_.choice(at(n, "solver"), "camera.solver",
                             {kSolvers[0], kSolvers[1], kSolvers[2], kSolvers[3]}))
        m_.camera.solver = {kSolvers[c->value], c->loc};
    }
    if (!m_.camera.response.loc.known()) return;
    Response resp = m_.camera.response.value;
    if (resp == Response::gamma && !has(n, "gamma"))
      r_.problem(n, "camera", "response gamma needs 'gamma: G' (the exponent), found none");
    if (resp != Response::gamma && has(n, "gamma"))
      r_.problem(
          at(n, "gamma"), "camera.gamma",
          fmt::format("only allowed with response gamma, found response {}", response_name(resp)));
    if (resp != Response::calibrate && has(n, "solver"))
      r_.problem(at(n, "solver"), "camera.solver",
                 fmt::format("only allowed with response calibrate, found response {}",
                             response_name(resp)));
    if (resp != Response::calibrate && has(n, "smoothness"))
      r_.problem(at(n, "smoothness"), "camera.smoothness",
                 fmt::format("only allowed with response calibrate, found response {}",
                             response_name(resp)));
  }

  // as_shot | daylight | none | [r, g, b] (positive multipliers).
  void white_balance(const YAML::Node& n) {
    const std::string field = "camera.white_balance";
    if (n.IsSequence()) {
      if (!fixed_list(n, field, 3, "as_shot, daylight, none or multipliers [r, g, b]")) return;
      std::array<double, 3> m{};
      bool ok = true;
      for (std::size_t i = 0; i < 3; ++i) {
        auto v = r_.number(n[i], field_index(field, i), 0, 1e6, true);
        ok = ok && v.has_value();
        if (v) m[i] = v->value;
      }
      if (!ok) return;
      m_.camera.white_balance = {"custom", r_.loc(n)};
      m_.camera.white_balance_multipliers = m;
      return;
    }
    static const char* const kModes[] = {"as_shot", "daylight", "none"};
    if (auto c = r_.choice(n, field, {kModes[0], kModes[1], kModes[2]}))
      m_.camera.white_balance = {kModes[c->value], c->loc};
  }

  void lens(const YAML::Node& n) {
    if (has(n, "fov_deg")) m_.camera.fov_deg = r_.number(at(n, "fov_deg"), "camera.fov_deg", 0.1, 179);
    if (has(n, "focal_mm"))
      m_.camera.focal_mm = r_.number(at(n, "focal_mm"), "camera.focal_mm", 0.1, 10000);
    if (has(n, "sensor_mm"))
      m_.camera.sensor_mm = r_.number(at(n, "sensor_mm"), "camera.sensor_mm", 0.1, 1000);
    if (has(n, "fov_deg") && (has(n, "focal_mm") || has(n, "sensor_mm")))
      r_.problem(at(n, "fov_deg"), "camera.fov_deg",
                 "give the lens either as fov_deg or as focal_mm and sensor_mm, found both");
    else if (has(n, "focal_mm") != has(n, "sensor_mm"))
      r_.problem(n, "camera",
                 fmt::format("focal_mm needs sensor_mm (the sensor width) and the other way round, "
                             "found only {}",
                             has(n, "focal_mm") ? "focal_mm" : "sensor_mm"));
  }

  void invalid_pixels(const YAML::Node& n) {
    m_.invalid_pixels.loc = r_.loc(n);
    if (!r_.mapping(n, "invalid_pixels", "color and/or mask")) return;
    r_.keys(n, "invalid_pixels", {"color", "mask"}, {});
    if (n.size() == 0)
      r_.problem(n, "invalid_pixels", "expected 'color' or 'mask' (or both), found neither");
    if (has(n, "color")) {
      const YAML::Node c = at(n, "color");
      if (fixed_list(c, "invalid_pixels.color", 3, "an 8-bit RGB value [r, g, b]")) {
        std::array<int, 3> rgb{};
        bool ok = true;
        for (std::size_t i = 0; i < 3; ++i) {
          auto v = r_.integer(c[i], field_index("invalid_pixels.color", i), 0, 255);
          ok = ok && v.has_value();
          if (v) rgb[i] = static_cast<int>(v->value);
        }
        if (ok) m_.invalid_pixels.color = Located<std::array<int, 3>>{rgb, r_.loc(c)};
      }
    }
    if (has(n, "mask")) m_.invalid_pixels.mask = r_.path(at(n, "mask"), "invalid_pixels.mask");
  }

  // A list of exactly `count` entries.
  bool fixed_list(const YAML::Node& n, const std::string& field, std::size_t count,
                  const std::string& what) {
    if (!n.IsSequence() || n.size() != count) {
      r_.problem(n, field,
                 fmt::format(
                     "expected {}, found {}", what,
                     n.IsSequence() ? fmt::format("a list of {}", n.size()) : detail::describe(n)));
      return false;
    }
    return true;
  }

  std::optional<Located<Rect>> rect(const YAML::Node& n, const std::string& field) {
    if (!fixed_list(n, field, 4, "a rectangle [x, y, w, h] in pixels")) return std::nullopt;
    const char* names[] = {"x", "y", "w", "h"};
    long long v[4] = {0, 0, 0, 0};
    bool ok = true;
    for (std::size_t i = 0; i < 4; ++i) {
      auto x = r_.integer(n[i], fmt::format("{} ({})", field_index(field, i), names[i]),
                          i < 2 ? 0 : 1, 1000000);
      ok = ok && x.has_value();
      if (x) v[i] = x->value;
    }
    if (!ok) return std::nullopt;
    return Located<Rect>{Rect{static_cast<int>(v[0]), static_cast<int>(v[1]),
                              static_cast<int>(v[2]), static_cast<int>(v[3])},
                         r_.loc(n)};
  }

  std::optional<Located<double>> shutter(const YAML::Node& n, const std::string& field) {
    YType t = ytype(n);
    if (t == YType::integer || t == YType::number)
      return r_.number(n, field + " (seconds)", 0, 86400, true);
    if (t == YType::string) {
      try {
        return Located<double>{parse_shutter(n.Scalar()), r_.loc(n)};
      } catch (const UserError& e) {
        r_.problem(n, field, e.what());
        return std::nullopt;
      }
    }
    r_.problem(n, field,
               fmt::format("expected a shutter speed like 1/15, 0.5, 1.3\" or 2s, found {}",
                           detail::describe(n)));
    return std::nullopt;
  }

  std::optional<Located<double>> stops(const YAML::Node& n, const std::string& field) {
    YType t = ytype(n);
    if (t == YType::integer || t == YType::number) return r_.number(n, field, -64, 64);
    if (t == YType::string) {
      try {
        return Located<double>{parse_stops(n.Scalar()), r_.loc(n)};
      } catch (const UserError& e) {
        r_.problem(n, field, e.what());
        return std::nullopt;
      }
    }
    r_.problem(n, field,
               fmt::format("expected an exposure offset in stops like +2/3, -1 or 0, found {}",
                           detail::describe(n)));
    return std::nullopt;
  }

  std::optional<Located<double>> aperture(const YAML::Node& n, const std::string& field) {
    YType t = ytype(n);
    if (t == YType::integer || t == YType::number)
      return r_.number(n, field + " (f-number)", 0, 1000, true);
    if (t == YType::string) {
      try {
        return Located<double>{parse_aperture(n.Scalar()), r_.loc(n)};
      } catch (const UserError& e) {
        r_.problem(n, field, e.what());
        return std::nullopt;
      }
    }
    r_.problem(
        n, field,
        fmt::format("expected an aperture like f/5.6 or 5.6, found {}", detail::describe(n)));
    return std::nullopt;
  }

  // A bracket mapping {image, shutter | stops}.
  std::optional<Bracket> bracket(const YAML::Node& n, const std::string& field) {
    if (!r_.mapping(n, field, "image with shutter or stops")) return std::nullopt;
    r_.keys(n, field, {"image", "shutter", "stops"}, {"image"});
    Bracket b;
    b.loc = r_.loc(n);
    if (has(n, "image")) {
      if (auto p = r_.path(at(n, "image"), field_key(field, "image"))) b.image = *p;
    }
    bool sh = has(n, "shutter"), st = has(n, "stops");
    // Neither: the shutter comes from the picture's EXIF block (exif_shutters, below).
    if (sh && st) r_.problem(n, field, "expected either 'shutter' or 'stops', found both");
    b.shutter_from_exif = !sh && !st;  // filled (or refused) by exif_shutters
    if (sh) b.shutter = shutter(at(n, "shutter"), field_key(field, "shutter"));
    if (st) b.stops = stops(at(n, "stops"), field_key(field, "stops"));
    return b;
  }

  void conditions(const YAML::Node& n) {
    if (!r_.sequence(n, "conditions", "lighting conditions")) return;
    for (std::size_t i = 0; i < n.size(); ++i) condition(n[i], field_index("conditions", i));
    // Roles: exactly one reference, at most one dark room.
    std::vector<std::string> refs, darks;
    const Condition* second_dark = nullptr;
    for (const auto& c : m_.conditions) {
      if (c.role.value == Role::reference) refs.push_back("'" + c.id.value + "'");
      if (c.role.value == Role::dark_room) {
        darks.push_back("'" + c.id.value + "'");
        if (darks.size() == 2) second_dark = &c;
      }
    }
    if (refs.empty())
      r_.problem(n, "conditions",
                 "expected exactly one condition with 'role: reference', found none");
    if (refs.size() > 1)
      r_.problem(n, "conditions",
                 fmt::format("expected exactly one condition with 'role: reference', found {} "
                             "({})",
                             refs.size(), join(refs, ", ")));
    if (second_dark)
      r_.problem(second_dark->role.loc, "conditions",
                 fmt::format("expected at most one condition with 'role: dark_room', found {} "
                             "({})",
                             darks.size(), join(darks, ", ")));
  }

  void condition(const YAML::Node& n, const std::string& field) {
    if (!r_.mapping(n, field, "a lighting condition")) return;
    r_.keys(n, field,
            {"id", "description", "role", "overlap_of", "brackets", "images", "shutters", "stops",
             "shutter", "aperture", "iso", "probe", "tinted", "lights", "align", "deghost"},
            {"id"});
    Condition c;
    c.loc = r_.loc(n);
    if (has(n, "id")) {
      if (auto s = r_.identifier(at(n, "id"), field_key(field, "id"))) c.id = *s;
    }
    if (has(n, "description")) {
      if (auto s = r_.string(at(n, "description"), field_key(field, "description"), false))
        c.description = *s;
    }
    if (has(n, "role")) {
      if (auto ch = r_.choice(at(n, "role"), field_key(field, "role"),
                              {"normal", "reference", "dark_room"}))
        c.role = {static_cast<Role>(ch->value), ch->loc};
    }
    if (has(n, "overlap_of"))
      c.overlap_of = r_.identifier(at(n, "overlap_of"), field_key(field, "overlap_of"));
    bool br = has(n, "brackets"), im = has(n, "images");
    if (br == im) {
      r_.problem(n, field,
                 br ? "expected either 'brackets' or 'images' (with shutters or stops), found both"
                    : "expected 'brackets' (a list of {image, shutter}) or 'images' with "
                      "'shutters' or 'stops', found neither");
    }
    if (br) {
      if (has(n, "shutters") || has(n, "stops"))
        r_.problem(n, field, "'shutters' and 'stops' lists go with 'images', not with 'brackets'");
      const YAML::Node list = at(n, "brackets");
      std::string f = field_key(field, "brackets");
      if (r_.sequence(list, f, "exposures of the object")) {
        for (std::size_t i = 0; i < list.size(); ++i)
          if (auto b = bracket(list[i], field_index(f, i))) c.brackets.push_back(*b);
      }
    }
    if (im) separate_lists(n, field, c);
    if (!im && (has(n, "shutters") || has(n, "stops")) && !br)
      r_.problem(n, field, "'shutters' and 'stops' lists need an 'images' list");
    if (has(n, "shutter")) c.shutter = shutter(at(n, "shutter"), field_key(field, "shutter"));
    if (has(n, "aperture")) c.aperture = aperture(at(n, "aperture"), field_key(field, "aperture"));
    if (has(n, "iso")) c.iso = r_.number(at(n, "iso"), field_key(field, "iso"), 0, 1e7, true);
    if (has(n, "probe")) c.probe = probe(at(n, "probe"), field_key(field, "probe"));
    if (has(n, "align")) {
      if (auto a = r_.choice(at(n, "align"), field_key(field, "align"), {"none", "mtb"}))
        c.align_mtb = {a->value == 1, a->loc};
    }
    if (has(n, "deghost")) {
      if (auto b = r_.boolean(at(n, "deghost"), field_key(field, "deghost"))) c.deghost = *b;
    }
    if (has(n, "tinted")) {
      if (auto b = r_.boolean(at(n, "tinted"), field_key(field, "tinted"))) c.tinted = *b;
    }
    bool by_position = false;  // as written, even when the position itself is malformed
    if (has(n, "lights")) {
      const YAML::Node list = at(n, "lights");
      std::string f = field_key(field, "lights");
      if (r_.sequence(list, f, "manual light selections")) {
        for (std::size_t i = 0; i < list.size(); ++i) {
          by_position = by_position || (list[i].IsMap() && has(list[i], "position"));
          if (auto l = light(list[i], field_index(f, i))) c.lights.push_back(*l);
        }
      }
    }
    position_written_.push_back({by_position, r_.loc(n)});
    m_.conditions.push_back(std::move(c));
  }

  // Lights given by position (near lights): every condition's or none, with `geometry`.
  void position_lights(const YAML::Node& root) {
    const Loc* first = nullptr;
    const Condition* without = nullptr;
    for (std::size_t k = 0; k < position_written_.size() && k < m_.conditions.size(); ++k) {
      const Condition& c = m_.conditions[k];
      if (!position_written_[k].first) {
        if (without == nullptr) without = &c;
        continue;
      }
      if (first != nullptr) continue;
      first = &position_written_[k].second;
      for (const auto& l : c.lights)
        if (l.kind == LightSelection::Kind::position) {
          first = &l.loc;
          break;
        }
    }
    if (first == nullptr) {
      if (has(root, "geometry"))
        r_.problem(at(root, "geometry"), "geometry",
                   "'geometry' goes with lights given by position (conditions: lights: "
                   "[{position: [x, y, z]}]), found none");
      return;
    }
    if (!has(root, "geometry"))
      r_.problem(*first, "geometry",
                 "a light given by 'position' needs the capture's 'geometry' (where the "
                 "pixels lie: {view_width, centre, plane: {point, normal} or box: {min, "
                 "max}}), found none");
    if (without != nullptr)
      r_.problem(
          without->loc,
          field_index("conditions", static_cast<std::size_t>(without - m_.conditions.data())),
          fmt::format("condition '{}' has no light given by 'position': when one "
                      "condition's light is given by position, every condition's must "
                      "be (near lights)",
                      without->id.value));
  }

  // `images:` with `shutters:` or `stops:` of the same length.
  void separate_lists(const YAML::Node& n, const std::string& field, Condition& c) {
    const YAML::Node images = at(n, "images");
    std::string fi = field_key(field, "images");
    bool sh = has(n, "shutters"), st = has(n, "stops");
    if (sh == st)
      r_.problem(n, field,
                 sh ? "expected either 'shutters' or 'stops' with 'images', found both"
                    : "expected 'shutters' or 'stops' (one per image) with 'images', found "
                      "neither");
    if (!r_.sequence(images, fi, "bracket images")) return;
    std::vector<std::optional<Located<fs::path>>> paths;
    for (std::size_t i = 0; i < images.size(); ++i)
      paths.push_back(r_.path(images[i], field_index(fi, i)));
    if (sh == st) return;
    const char* key = sh ? "shutters" : "stops";
    const YAML::Node values = at(n, key);
    std::string fv = field_key(field, key);
    if (!r_.sequence(values, fv, sh ? "shutter speeds" : "exposure offsets in stops")) return;
    for (std::size_t i = 0; i < values.size(); ++i) {
      auto v = sh ? shutter(values[i], field_index(fv, i)) : stops(values[i], field_index(fv, i));
      if (i < paths.size() && paths[i] && v) {
        Bracket b;
        b.image = *paths[i];
        b.loc = paths[i]->loc;
        (sh ? b.shutter : b.stops) = v;
        c.brackets.push_back(b);
      }
    }
    if (values.size() != images.size())
      r_.problem(values, fv,
                 fmt::format("expected one value per image ({} images), found {}", images.size(),
                             values.size()));
  }

  std::optional<Probe> probe(const YAML::Node& n, const std::string& field) {
    if (!r_.mapping(n, field, "a mirror ball {image, circle} or {latlong}")) return std::nullopt;
    r_.keys(n, field, {"image", "brackets", "circle", "latlong"}, {});
    Probe p;
    p.loc = r_.loc(n);
    int forms = int(has(n, "image")) + int(has(n, "brackets")) + int(has(n, "latlong"));
    if (forms != 1)
      r_.problem(n, field,
                 fmt::format("expected exactly one of 'image', 'brackets' (a mirror ball) or "
                             "'latlong' (an unwrapped probe), found {}",
                             forms == 0 ? "none" : "several"));
    if (has(n, "image")) {
      if (auto path = r_.path(at(n, "image"), field_key(field, "image"))) {
        Bracket b;
        b.image = *path;
        b.loc = path->loc;
        p.brackets.push_back(b);
      }
    }
    if (has(n, "brackets")) {
      const YAML::Node list = at(n, "brackets");
      std::string f = field_key(field, "brackets");
      if (r_.sequence(list, f, "exposures of the mirror ball")) {
        for (std::size_t i = 0; i < list.size(); ++i)
          if (auto b = bracket(list[i], field_index(f, i))) p.brackets.push_back(*b);
      }
    }
    if (has(n, "latlong")) {
      p.format = {ProbeFormat::latlong, r_.loc(at(n, "latlong"))};
      if (auto path = r_.path(at(n, "latlong"), field_key(field, "latlong"))) {
        Bracket b;
        b.image = *path;
        b.loc = path->loc;
        p.brackets.push_back(b);
      }
      if (has(n, "circle"))
        r_.problem(at(n, "circle"), field_key(field, "circle"),
                   "a lat-long probe has no ball circle (remove 'circle' or use 'image')");
    }  // a mirror ball without 'circle' is found in its picture by the probe stages
    if (has(n, "circle") && !has(n, "latlong")) {
      const YAML::Node c = at(n, "circle");
      std::string f = field_key(field, "circle");
      if (fixed_list(c, f, 3, "a circle [cx, cy, r] in pixels")) {
        auto cx = r_.number(c[0], field_index(f, 0) + " (cx)", 0, 1e6);
        auto cy = r_.number(c[1], field_index(f, 1) + " (cy)", 0, 1e6);
        auto rad = r_.number(c[2], field_index(f, 2) + " (r)", 0, 1e6, true);
        if (cx && cy && rad)
          p.circle = Located<Circle>{{cx->value, cy->value, rad->value}, r_.loc(c)};
      }
    }
    return p;
  }

  std::optional<LightSelection> light(const YAML::Node& n, const std::string& field) {
    if (!r_.mapping(n, field, "{theta, phi}, {pixel}, {rect}, {ball_pixel} or {position}"))
      return std::nullopt;
    r_.keys(n, field, {"name", "theta", "phi", "pixel", "rect", "ball_pixel", "position"}, {});
    LightSelection l;
    l.loc = r_.loc(n);
    if (has(n, "name")) r_.string(at(n, "name"), field_key(field, "name"), false);
    bool dir = has(n, "theta") || has(n, "phi");
    int forms = int(dir) + int(has(n, "pixel")) + int(has(n, "rect")) + int(has(n, "ball_pixel")) +
                int(has(n, "position"));
    if (forms != 1) {
      r_.problem(n, field,
                 fmt::format("expected exactly one of theta/phi (degrees), 'pixel', 'rect', "
                             "'ball_pixel' or 'position', found {}",
                             forms == 0 ? "none" : "several"));
      return std::nullopt;
    }
    if (dir) {
      if (!has(n, "theta") || !has(n, "phi")) {
        r_.problem(n, field,
                   fmt::format("a direction needs both 'theta' and 'phi', found only '{}'",
                               has(n, "theta") ? "theta" : "phi"));
        return std::nullopt;
      }
      auto t = r_.number(at(n, "theta"), field_key(field, "theta") + " (degrees)", 0, 180);
      auto p = r_.number(at(n, "phi"), field_key(field, "phi") + " (degrees)", -180, 180);
      if (!t || !p) return std::nullopt;
      l.kind = LightSelection::Kind::direction;
      l.theta = t->value * std::numbers::pi / 180.0;
      l.phi = p->value * std::numbers::pi / 180.0;
    } else if (has(n, "ball_pixel")) {
      const YAML::Node px = at(n, "ball_pixel");
      std::string f = field_key(field, "ball_pixel");
      if (!fixed_list(px, f, 2, "a pixel [x, y] of the mirror-ball probe image"))
        return std::nullopt;
      auto x = r_.number(px[0], field_index(f, 0), 0, 1e6);
      auto y = r_.number(px[1], field_index(f, 1), 0, 1e6);
      if (!x || !y) return std::nullopt;
      l.kind = LightSelection::Kind::ball_pixel;
      l.pixel = {x->value, y->value};
    } else if (has(n, "position")) {
      const YAML::Node pos = at(n, "position");
      std::string f = field_key(field, "position");
      if (!fixed_list(pos, f, 3, "the light's position [x, y, z] in world units"))
        return std::nullopt;
      for (std::size_t k = 0; k < 3; ++k) {
        auto v = r_.number(pos[k], field_index(f, k), -1e12, 1e12);
        if (!v) return std::nullopt;
        l.position[k] = v->value;
      }
      l.kind = LightSelection::Kind::position;
    } else if (has(n, "pixel")) {
      const YAML::Node px = at(n, "pixel");
      std::string f = field_key(field, "pixel");
      if (!fixed_list(px, f, 2, "a pixel [x, y] of the lat-long probe")) return std::nullopt;
      auto x = r_.number(px[0], field_index(f, 0), 0, 1e6);
      auto y = r_.number(px[1], field_index(f, 1), 0, 1e6);
      if (!x || !y) return std::nullopt;
      l.kind = LightSelection::Kind::pixel;
      l.pixel = {x->value, y->value};
    } else {
      auto rc = rect(at(n, "rect"), field_key(field, "rect"));
      if (!rc) return std::nullopt;
      l.kind = LightSelection::Kind::rect;
      l.rect = rc->value;
    }
    return l;
  }

  void colour_patches(const YAML::Node& n) {
    if (!r_.sequence(n, "colour_patches", "white-wall rectangles")) return;
    for (std::size_t i = 0; i < n.size(); ++i) {
      std::string f = field_index("colour_patches", i);
      const YAML::Node e = n[i];
      if (!r_.mapping(e, f, "{rect: [x, y, w, h]}")) continue;
      r_.keys(e, f, {"name", "rect"}, {"rect"});
      ColourPatch p;
      p.loc = r_.loc(e);
      if (has(e, "name")) {
        if (auto s = r_.string(at(e, "name"), field_key(f, "name"), false)) p.name = *s;
      }
      if (has(e, "rect")) {
        auto rc = rect(at(e, "rect"), field_key(f, "rect"));
        if (!rc) continue;
        p.rect = *rc;
        m_.colour_patches.push_back(p);
      }
    }
  }

  void mask_sets(const YAML::Node& n) {
    if (!r_.mapping(n, "mask_sets", "set name -> {condition id: mask image}")) return;
    if (n.size() == 0) r_.problem(n, "mask_sets", "expected at least one mask set, found none");
    r_.keys(n, "mask_sets", key_names(n), {});  // duplicates only
    for (auto it = n.begin(); it != n.end(); ++it) {
      auto name = r_.identifier(it->first, "mask_sets");
      if (!name) continue;
      std::string f = field_key("mask_sets", name->value);
      MaskSet set;
      set.name = *name;
      set.loc = r_.loc(it->second);
      if (!r_.mapping(it->second, f, "condition id -> mask image")) continue;
      if (it->second.size() == 0)
        r_.problem(it->second, f, "expected at least one mask, found none");
      r_.keys(it->second, f, key_names(it->second), {});
      for (auto jt = it->second.begin(); jt != it->second.end(); ++jt) {
        auto cond = r_.identifier(jt->first, f);
        if (!cond) continue;
        auto img = r_.path(jt->second, field_key(f, cond->value));
        if (img) set.masks.push_back({*cond, *img});
      }
      m_.mask_sets.push_back(std::move(set));
    }
  }

  static std::vector<std::string> key_names(const YAML::Node& map) {
    std::vector<std::string> out;
    for (auto it = map.begin(); it != map.end(); ++it)
      if (it->first.IsScalar()) out.push_back(it->first.Scalar());
    return out;
  }

  void light_stage(const YAML::Node& n) {
    if (!r_.mapping(n, "light_stage", "directions, images and convention")) return;
    r_.keys(
        n, "light_stage",
        {"directions", "positions", "geometry", "intensities", "convention", "images", "pattern",
         "count", "start", "gamma"},
        {});
    LightStage ls;
    ls.loc = r_.loc(n);
    if (has(n, "directions") == has(n, "positions"))
      r_.problem(n, "light_stage",
                 has(n, "directions")
                     ? "expected either 'directions' (distant lights) or 'positions' (near "
                       "lights), found both"
                     : "expected 'directions' (a file of light directions) or 'positions' (a "
                       "file of light positions, with 'geometry'), found neither");
    if (has(n, "directions")) {
      if (auto p = r_.path(at(n, "directions"), "light_stage.directions")) ls.directions = *p;
    } else if (has(n, "positions")) {
      ls.positions = true;
      if (auto p = r_.path(at(n, "positions"), "light_stage.positions")) ls.directions = *p;
      if (!has(n, "geometry"))
        r_.problem(n, "light_stage",
                   "'positions' needs 'geometry' (where the pixels lie: {view_width, centre, "
                   "plane: {point, normal} or box: {min, max}}), found none");
    }
    if (has(n, "geometry")) {
      if (!has(n, "positions"))
        r_.problem(at(n, "geometry"), "light_stage.geometry",
                   "'geometry' goes with 'positions' (near lights)");
      else
        ls.geometry = near_geometry(at(n, "geometry"), "light_stage.geometry");
    }
    if (has(n, "intensities"))
      ls.intensities = r_.path(at(n, "intensities"), "light_stage.intensities");
    if (has(n, "convention")) {
      if (auto c = r_.choice(at(n, "convention"), "light_stage.convention",
                             {"toward_object", "from_object"}))
        ls.convention = {static_cast<DirectionConvention>(c->value), c->loc};
    }
    if (has(n, "gamma")) {
      if (auto g = r_.number(at(n, "gamma"), "light_stage.gamma", 0.01, 10)) ls.gamma = *g;
    }
    bool im = has(n, "images"), pat = has(n, "pattern");
    if (im == pat)
      r_.problem(n, "light_stage",
                 im ? "expected either 'images' or 'pattern', found both"
                    : "expected 'images' (a list) or 'pattern' with 'count', found neither");
    if (!pat && (has(n, "count") || has(n, "start")))
      r_.problem(n, "light_stage", "'count' and 'start' go with 'pattern'");
    if (im) {
      const YAML::Node list = at(n, "images");
      if (r_.sequence(list, "light_stage.images", "one image per light")) {
        for (std::size_t i = 0; i < list.size(); ++i)
          if (auto p = r_.path(list[i], field_index("light_stage.images", i)))
            ls.images.push_back(*p);
      }
    }
    if (pat) {
      auto text = r_.string(at(n, "pattern"), "light_stage.pattern");
      if (text && text->value.find("{i}") == std::string::npos) {
        r_.problem(at(n, "pattern"), "light_stage.pattern",
                   fmt::format("expected a path containing '{{i}}', found '{}'", text->value));
        text.reset();
      }
      std::optional<Located<long long>> count, start;
      if (!has(n, "count"))
        r_.problem(n, "light_stage", "'pattern' needs 'count' (the number of images), found none");
      else
        count = r_.integer(at(n, "count"), "light_stage.count", 1, 100000);
      if (has(n, "start")) start = r_.integer(at(n, "start"), "light_stage.start", 0, 1000000000);
      if (text && count) {
        ls.pattern = text;
        long long first = start ? start->value : 0;
        for (long long i = 0; i < count->value; ++i) {
          std::string p = text->value;
          std::string index = std::to_string(first + i);
          for (auto pos = p.find("{i}"); pos != std::string::npos; pos = p.find("{i}", pos))
            p.replace(pos, 3, index);
          fs::path path(p);
          if (path.is_relative()) path = m_.folder / path;
          ls.images.push_back({path.lexically_normal(), text->loc});
        }
      }
    }
    m_.light_stage = std::move(ls);
  }

  /// A near-light geometry at field `f` (light_stage.geometry, or the free-form capture's
  /// geometry): {view_width, centre: [x, y], plane: {point: [x, y, z], normal} or
  /// box: {min: [x, y, z], max: [x, y, z]}}.
  std::optional<Located<math::NearGeometry>> near_geometry(const YAML::Node& n,
                                                           const std::string& f) {
    if (!r_.mapping(n, f, "{view_width, centre, plane: {point, normal} or box: {min, max}}"))
      return std::nullopt;
    r_.keys(n, f, {"view_width", "centre", "plane", "box"}, {"view_width"});
    math::NearGeometry g;
    bool ok = true;
    // A missing view_width is reported by keys() above (it is required).
    if (!has(n, "view_width"))
      ok = false;
    else if (auto w = r_.number(at(n, "view_width"), field_key(f, "view_width"), 0, 1e12, true))
      g.view_width = w->value;
    else
      ok = false;
    auto numbers = [&](const YAML::Node& list, const std::string& field, std::size_t count,
                       const std::string& what, double* out) {
      if (!fixed_list(list, field, count, what)) return false;
      bool good = true;
      for (std::size_t i = 0; i < count; ++i) {
        if (auto v = r_.number(list[i], field_index(field, i), -1e12, 1e12))
          out[i] = v->value;
        else
          good = false;
      }
      return good;
    };
    if (has(n, "centre")) {
      double c[2] = {0, 0};
      ok = numbers(at(n, "centre"), field_key(f, "centre"), 2,
                   "the image centre [x, y] in world units", c) && ok;
      g.centre_x = c[0];
      g.centre_y = c[1];
    }
    if (has(n, "plane")) {
      const YAML::Node pl = at(n, "plane");
      const std::string pf = field_key(f, "plane");
      if (r_.mapping(pl, pf, "{point: [x, y, z], normal: [x, y, z]}")) {
        r_.keys(pl, pf, {"point", "normal"}, {});
        double v[3] = {0, 0, 0};
        if (has(pl, "point")) {
          ok = numbers(at(pl, "point"), field_key(pf, "point"), 3, "a point [x, y, z]", v) && ok;
          g.point = {v[0], v[1], v[2]};
        }
        if (has(pl, "normal")) {
          ok = numbers(at(pl, "normal"), field_key(pf, "normal"), 3, "a normal [x, y, z]", v) &&
               ok;
          g.normal = math::normalize({v[0], v[1], v[2]});
        }
      } else {
        ok = false;
      }
    }
    if (has(n, "plane") && has(n, "box")) {
      r_.problem(at(n, "box"), field_key(f, "box"),
                 "expected either 'plane' or 'box' (where the pixels lie), found both");
      ok = false;
    }
    if (has(n, "box")) {
      const YAML::Node bx = at(n, "box");
      const std::string bf = field_key(f, "box");
      if (r_.mapping(bx, bf, "{min: [x, y, z], max: [x, y, z]}")) {
        r_.keys(bx, bf, {"min", "max"}, {"min", "max"});
        double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
        // A missing min or max is reported by keys() above (both are required).
        const bool got_lo = has(bx, "min") && numbers(at(bx, "min"), field_key(bf, "min"), 3,
                                                      "the box's corner [x, y, z]", lo);
        const bool got_hi = has(bx, "max") && numbers(at(bx, "max"), field_key(bf, "max"), 3,
                                                      "the box's corner [x, y, z]", hi);
        ok = got_lo && got_hi && ok;
        g.box = math::Box{{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}};
      } else {
        ok = false;
      }
    }
    if (!ok) return std::nullopt;
    const std::string why = math::near_geometry_problem(g);
    if (!why.empty()) {
      if (g.box)
        r_.problem(at(n, "box"), field_key(f, "box"), why);
      else
        r_.problem(n, f, why);
      return std::nullopt;
    }
    return Located<math::NearGeometry>{g, r_.loc(n)};
  }

  void ground_truth(const YAML::Node& n) {
    if (!r_.mapping(n, "ground_truth", "{scene: file}")) return;
    r_.keys(n, "ground_truth", {"scene"}, {"scene"});
    GroundTruth g;
    g.loc = r_.loc(n);
    if (has(n, "scene")) {
      auto p = r_.path(at(n, "scene"), "ground_truth.scene");
      if (!p) return;
      g.scene = *p;
    }
    m_.ground_truth = g;
  }

  Reader& r_;
  CaptureManifest& m_;
  /// Per decoded condition: whether its lights give a `position` key, and where it is.
  std::vector<std::pair<bool, Loc>> position_written_;
};

}  // namespace

namespace detail {

/// Decodes and checks a capture from an already loaded YAML root (validate and tests use it).
std::optional<CaptureManifest> check_capture_node(const YAML::Node& root, const fs::path& path,
                                                  Problems& problems) {
  CaptureManifest m;
  m.file = path;
  m.folder = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  Reader reader(path.string(), m.folder, problems);
  std::size_t before = problems.items.size();
  // Values init left undecided: reported alone (the checks below would only repeat them).
  if (report_todos(root, path, reader) > 0) return std::nullopt;
  CaptureDecoder(reader, m).decode(root);
  // Meaning is checked even after structural problems, so one run reports everything; the
  // checks skip values that failed to decode.
  check_capture_meaning(reader, m);
  if (problems.items.size() != before) return std::nullopt;
  return m;
}

}  // namespace detail

std::optional<CaptureManifest> check_capture(const fs::path& path, Problems& problems) {
  auto root = detail::load_yaml_file(path, problems);
  if (!root) return std::nullopt;
  const std::size_t warnings_before = problems.warnings.size();
  auto m = detail::check_capture_node(*root, path, problems);
  if (m)
    m->warnings.assign(problems.warnings.begin() + static_cast<std::ptrdiff_t>(warnings_before),
                       problems.warnings.end());
  return m;
}

CaptureManifest load_capture(const fs::path& path) {
  Problems problems;
  auto m = check_capture(path, problems);
  if (!m) {
    problems.sort();
    throw UserError(problems.str());
  }
  return *m;
}

}  // namespace relight::manifest
