#include "synth/capture_util.h"

#include <fmt/format.h>

#include <system_error>

#include "base/files.h"
#include "io/image_io.h"

namespace relight::synth::detail {

std::string schema_comment(const std::filesystem::path& out) {
  const std::filesystem::path schema =
      std::filesystem::path(RELIGHT_SOURCE_DIR) / "schemas" / "capture.schema.json";
  std::error_code ec;
  const std::filesystem::path abs_out = std::filesystem::absolute(out, ec);
  std::filesystem::path rel;
  if (!ec) rel = std::filesystem::relative(schema, abs_out, ec);
  const std::string where = (ec || rel.empty()) ? schema.string() : rel.generic_string();
  return "# yaml-language-server: $schema=" + where + "\n";
}

void write_png8(const std::filesystem::path& path, const Image& codes) {
  io::WriteOptions o;
  o.png_bit_depth = 8;
  io::write_image(path, codes, o);
}

void write_exr(const std::filesystem::path& path, const Image& linear) {
  io::WriteOptions o;
  o.exr_pixel = io::ExrPixelType::float32;
  io::write_image(path, linear, o);
}

void write_text(const std::filesystem::path& path, const std::string& text) {
  write_file_atomic(path, text);
}

std::string write_truth_scene(const Scene& scene, const std::filesystem::path& out) {
  write_text(out / "truth" / "scene.yaml", scene_to_yaml(scene));
  return "truth/scene.yaml";
}

std::optional<PixelRect> free_corner(const SurfaceBuffer& s, int side, int margin,
                                     bool bottom_right_first) {
  if (side + 2 * margin > s.width || side + 2 * margin > s.height) return std::nullopt;
  const int xl = margin, xr = s.width - margin - side;
  const int yt = margin, yb = s.height - margin - side;
  std::vector<PixelRect> tries = {
      {xl, yt, side, side}, {xr, yt, side, side}, {xl, yb, side, side}, {xr, yb, side, side}};
  if (bottom_right_first) std::swap(tries[0], tries[3]);
  for (const PixelRect& r : tries) {
    bool free = true;
    // One pixel of clearance around the square keeps anti-aliasing-free edges apart.
    for (int y = std::max(0, r.y - 1); free && y < std::min(s.height, r.y + r.h + 1); ++y) {
      for (int x = std::max(0, r.x - 1); x < std::min(s.width, r.x + r.w + 1); ++x) {
        if (s.hit(static_cast<std::size_t>(y) * s.width + x)) {
          free = false;
          break;
        }
      }
    }
    if (free) return r;
  }
  return std::nullopt;
}

std::string yaml_quote(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

std::string num(double v) { return fmt::format("{}", v); }

double mean_object_depth(const SurfaceBuffer& surface) {
  double sum = 0.0;
  std::size_t hits = 0;
  for (std::size_t p = 0; p < surface.pixel_count(); ++p)
    if (surface.hit(p)) {
      sum += surface.depth[p];
      ++hits;
    }
  return hits > 0 ? sum / static_cast<double>(hits) : 0.0;
}

std::string near_plane_geometry_yaml(const Scene& scene, double plane_z) {
  return fmt::format(
      "{{view_width: {}, centre: [{}, {}], plane: {{point: [{}, {}, {:.6f}], normal: [0, 0, 1]}}}}",
      scene.camera.width, scene.camera.centre_x, scene.camera.centre_y, scene.camera.centre_x,
      scene.camera.centre_y, plane_z);
}

}  // namespace relight::synth::detail
