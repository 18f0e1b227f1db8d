#include "edit/edit_page.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string_view>
#include <system_error>
#include <vector>

#include "base/error.h"
#include "base/files.h"
#include "edit/edit_assets.h"
#include "edit/yaml_tree.h"
#include "io/image_io.h"
#include "manifest/capture.h"
#include "math/ball_detect.h"
#include "math/ball_view.h"
#include "math/latlong.h"
#include "math/probe.h"
#include "report/display.h"
#include "report/encode.h"

namespace relight::edit {

namespace {

namespace fs = std::filesystem;
using manifest::CaptureManifest;
using manifest::Condition;
using manifest::LightSelection;
using nlohmann::json;

constexpr int kDefaultWidth = 128;  // pipelines/office_room.yaml's probe_unwrap resolution
constexpr double kDeg = 180.0 / 3.14159265358979323846;

bool linear_format(const std::string& format) {
  return format == "exr" || format == "hdr" || format == "pfm" || format == "raw";
}

// The condition's probe as it is shown: its middle bracket, unwrapped (or resampled) to the
// width x height grid, tone-mapped to 8-bit sRGB. `circle` gets the ball's circle.
std::string probe_uri(const CaptureManifest& m, const Condition& c, int width, int height,
                      std::optional<math::Circle>& circle, std::string& note) {
  const manifest::Probe& probe = *c.probe;
  if (probe.brackets.empty()) fail("{}: condition '{}': its probe lists no image", m.file.string(), c.id.value);
  const fs::path& file = probe.brackets[probe.brackets.size() / 2].image.value;
  const io::ImageInfo info = io::read_image_info(file);
  const Image image = io::read_image(file);
  note = file.filename().string();
  if (probe.brackets.size() > 1)
    note += fmt::format(" (bracket {} of {})", probe.brackets.size() / 2 + 1, probe.brackets.size());
  Image map;
  if (probe.format.value == manifest::ProbeFormat::latlong) {
    map = math::resample_latlong(image, width, height);
  } else {
    math::Circle ball;
    if (probe.circle) {
      ball = {probe.circle->value.cx, probe.circle->value.cy, probe.circle->value.r};
    } else {
      const math::BallSearch found = math::find_mirror_ball(image);
      if (found.candidates.empty() || found.candidates[0].confidence < math::kConvincingBall)
        fail(
            "{}: condition '{}': no convincing mirror ball in {}{}; give its circle as probe: "
            "{{image: ..., circle: [cx, cy, r]}}",
            m.file.string(), c.id.value, file.string(),
            found.candidates.empty()
                ? std::string()
                : fmt::format(" (best candidate [{:.1f}, {:.1f}, {:.1f}], confidence {:.2f})",
                              found.candidates[0].cx, found.candidates[0].cy,
                              found.candidates[0].r, found.candidates[0].confidence));
      ball = {found.candidates[0].cx, found.candidates[0].cy, found.candidates[0].r};
      note += fmt::format(", ball found at ({:.1f}, {:.1f}) r {:.1f}", ball.cx, ball.cy, ball.r);
    }
    circle = ball;
    const std::optional<double> fov = manifest::camera_fov_deg(m.camera);
    map = fov ? math::latlong_from_ball_view(
                    image, math::BallView::perspective(ball, image.width, image.height,
                                                       math::focal_px_from_fov(*fov, image.width)),
                    width)
              : math::latlong_from_ball(image, ball, width);
    if (map.height != height) map = math::resample_latlong(map, width, height);
  }
  const bool linear = linear_format(info.format);
  const report::Rgb8 shown =
      report::to_display(map, linear, linear ? report::auto_exposure(map) : 1.0);
  return report::png_data_uri(report::png_bytes(shown));
}

// A mask image as bits on the grid (pixel (i, j) is in the mask when channel 0 > 0.5, as
// lighting_basis reads it; a mask of another size is sampled at the nearest pixel), MSB first,
// base64.
std::string mask_bits(const fs::path& file, int width, int height) {
  const Image mask = io::read_image(file);
  std::string bytes((static_cast<std::size_t>(width) * height + 7) / 8, '\0');
  for (int j = 0; j < height; ++j) {
    const int mj = std::min(mask.height - 1, static_cast<int>((j + 0.5) * mask.height / height));
    for (int i = 0; i < width; ++i) {
      const int mi = std::min(mask.width - 1, static_cast<int>((i + 0.5) * mask.width / width));
      if (!(mask.at(mi, mj, 0) > 0.5f)) continue;
      const std::size_t p = static_cast<std::size_t>(j) * width + i;
      bytes[p / 8] = static_cast<char>(bytes[p / 8] | (0x80 >> (p % 8)));
    }
  }
  return report::base64(bytes);
}

// The value of `key` in a YAML mapping (a null node when absent or not a mapping).
YAML::Node child(const YAML::Node& map, const std::string& key) {
  if (!map.IsMap()) return YAML::Node();
  for (const auto& kv : map)
    if (kv.first.IsScalar() && kv.first.Scalar() == key) return kv.second;
  return YAML::Node();
}

json light_json(const LightSelection& l, const YAML::Node& item,
                const std::optional<math::Circle>& circle, int width, int height) {
  json out;
  switch (l.kind) {
    case LightSelection::Kind::direction:
      out = {{"kind", "direction"}, {"theta", l.theta * kDeg}, {"phi", l.phi * kDeg}};
      break;
    case LightSelection::Kind::pixel:
      out = {{"kind", "pixel"}, {"x", l.pixel[0]}, {"y", l.pixel[1]}};
      break;
    case LightSelection::Kind::rect:
      out = {{"kind", "rect"}, {"x", l.rect.x}, {"y", l.rect.y}, {"w", l.rect.w}, {"h", l.rect.h}};
      break;
    case LightSelection::Kind::position:
      out = {{"kind", "position"}, {"position", {l.position[0], l.position[1], l.position[2]}}};
      break;
    case LightSelection::Kind::ball_pixel: {
      out = {{"kind", "ball_pixel"}, {"x", l.pixel[0]}, {"y", l.pixel[1]}};
      if (circle) {  // where it lands on the lat-long grid (orthographic view), shown only
        const math::Vec3 d = math::ball_direction(
            math::disk_from_image_coord(*circle, l.pixel[0] + 0.5, l.pixel[1] + 0.5));
        const math::LatLongCoord at = math::latlong_coord_from_direction(d, width, height);
        out["u"] = at.u;
        out["v"] = at.v;
      }
      break;
    }
  }
  // The page writes an unchanged light back from the tree as written (its name too).
  const YAML::Node name = child(item, "name");
  if (name && name.IsScalar()) out["name"] = name.Scalar();
  return out;
}

std::string embed_json(const json& data) {
  std::string text = data.dump(-1, ' ', false, json::error_handler_t::replace);
  // Inside <script>, "</" could close the element: JSON allows "\/" for "/".
  std::string out;
  out.reserve(text.size());
  for (std::size_t k = 0; k < text.size(); ++k) {
    if (text[k] == '<' && k + 1 < text.size() && text[k + 1] == '/') {
      out += "<\\/";
      ++k;
    } else {
      out += text[k];
    }
  }
  return out;
}

}  // namespace

EditPage make_edit_page(const fs::path& capture, const EditPageOptions& options) {
  std::error_code ec;
  if (!fs::exists(capture, ec))
    fail("{}: no such capture manifest (relight-pipeline edit CAPTURE.yaml)", capture.string());
  if (options.width != 0 && (options.width < 4 || options.width % 2 != 0))
    fail("{}: --width expects an even number of pixels >= 4, got {}", capture.string(),
         options.width);
  const CaptureManifest m = manifest::load_capture(capture);
  if (m.light_stage)
    fail(
        "{}: a light-stage capture (light_stage:) has no conditions or probes to edit; the "
        "editor is for office-room and free-form captures",
        capture.string());
  const int with_probe = static_cast<int>(std::count_if(
      m.conditions.begin(), m.conditions.end(), [](const Condition& c) { return c.probe.has_value(); }));
  if (with_probe == 0)
    fail(
        "{}: no condition has a probe image (probe: {{image: ..., circle: [cx, cy, r]}}); the "
        "editor draws masks and lights on each condition's unwrapped probe",
        capture.string());

  // The grid: the masks' size, else --width x --width/2.
  int width = options.width == 0 ? kDefaultWidth : options.width;
  int height = width / 2;
  for (const auto& set : m.mask_sets) {
    if (set.masks.empty()) continue;
    const io::ImageInfo info = io::read_image_info(set.masks.front().image.value);
    if (options.width != 0 && info.width != options.width)
      fail("{}: the masks are {}x{} ({}); leave --width out or give {}", capture.string(),
           info.width, info.height, set.masks.front().image.value.string(), info.width);
    width = info.width;
    height = info.height;
    break;
  }

  const std::string text = read_file_text(capture);
  const YAML::Node root = YAML::Load(text);
  const YAML::Node conditions_node = child(root, "conditions");
  EditPage page;
  page.width = width;
  page.height = height;
  page.conditions = static_cast<int>(m.conditions.size());
  page.probes = with_probe;

  json data;
  data["capture"] = m.name.value;
  data["file"] = capture.string();
  data["file_name"] = capture.filename().string();
  data["width"] = width;
  data["height"] = height;
  data["tree"] = yaml_tree(text, capture);
  data["sections"] = yaml_sections(text, capture);
  json conds = json::array();
  for (std::size_t k = 0; k < m.conditions.size(); ++k) {
    const Condition& c = m.conditions[k];
    json cj;
    cj["id"] = c.id.value;
    cj["description"] = c.description.value;
    cj["role"] = manifest::role_name(c.role.value);
    std::optional<math::Circle> circle;
    std::string note;
    if (c.probe) {
      cj["probe"] = probe_uri(m, c, width, height, circle, note);
    } else {
      cj["probe"] = nullptr;
      note = "no probe";
    }
    cj["note"] = note;
    const YAML::Node items =
        conditions_node.IsSequence() && k < conditions_node.size() ? child(conditions_node[k], "lights") : YAML::Node();
    json lights = json::array();
    for (std::size_t l = 0; l < c.lights.size(); ++l)
      lights.push_back(light_json(c.lights[l],
                                  items.IsSequence() && l < items.size() ? items[l] : YAML::Node(),
                                  circle, width, height));
    cj["lights"] = lights;
    conds.push_back(cj);
  }
  data["conditions"] = conds;
  json sets = json::array();
  const YAML::Node sets_node = child(root, "mask_sets");
  for (const auto& set : m.mask_sets) {
    json sj;
    sj["name"] = set.name.value;
    const YAML::Node entries = child(sets_node, set.name.value);
    json masks = json::array();
    std::string dir;
    for (const auto& mask : set.masks) {
      const YAML::Node written = child(entries, mask.condition.value);
      const std::string path = written && written.IsScalar() ? written.Scalar()
                                                             : mask.image.value.filename().string();
      if (dir.empty()) dir = fs::path(path).parent_path().generic_string();
      masks.push_back({{"condition", mask.condition.value},
                       {"path", path},
                       {"bits", mask_bits(mask.image.value, width, height)}});
      ++page.masks;
    }
    sj["dir"] = dir.empty() ? "masks/" + set.name.value : dir;
    sj["masks"] = masks;
    sets.push_back(sj);
  }
  data["mask_sets"] = sets;

  const std::string title = report::html_escape(m.name.value);
  page.html = fmt::format(
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
      "<title>Masks and lights: {0}</title>\n<style>{1}</style></head>\n<body>\n"
      "<header><h1>Masks and lights of <code>{0}</code></h1>\n"
      "<p class=\"file\">{2} &middot; {3} &middot; lat-long grid {4}x{5} (light pixels, "
      "rectangles and masks are in its pixels)</p></header>\n{6}\n"
      "<script type=\"application/json\" id=\"edit-data\">{7}</script>\n<script>{8}</script>\n"
      "</body></html>\n",
      title, kEditStyle, report::html_escape(capture.string()),
      report::html_escape(m.description.value), width, height, kEditBody, embed_json(data),
      kEditScript);
  return page;
}

}  // namespace relight::edit
