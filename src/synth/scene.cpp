#include "synth/scene.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "base/error.h"
#include "base/files.h"
#include "base/strings.h"
#include "synth/colour.h"
#include "synth/random.h"

namespace relight::synth {
namespace {

constexpr std::string_view kDefaultSceneYaml =
    R"(# yaml-language-server: $schema=../../schemas/scene.schema.json
# A textured egg (thesis 5.3.2: "a very diffuse texture"), slightly glossy, filling most of a
# square frame. Used by `relight-pipeline synth` when no --scene is given.
scene: egg
seed: 7
image: {width: 256, height: 256}
camera: {centre: [0, 0], width: 2.4}
background: [0.0, 0.0, 0.0]
objects:
  - id: egg
    shape: ellipsoid
    centre: [0.0, -0.05, 0.0]
    radii: [0.72, 0.95, 0.72]
    albedo:
      pattern: noise
      colours: [[0.80, 0.64, 0.46], [0.52, 0.38, 0.26]]
      frequency: 3.0
      seed: 11
    specular: {colour: [0.05, 0.05, 0.05], roughness: 0.3}
)";

std::string where(const std::string& file, const YAML::Node& node) {
  const YAML::Mark m = node.Mark();
  if (m.line < 0) return file;
  return fmt::format("{}:{}:{}", file, m.line + 1, m.column + 1);
}

std::string describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "nothing";
    case YAML::NodeType::Scalar:
      return "'" + node.Scalar() + "'";
    case YAML::NodeType::Sequence:
      return fmt::format("a list of {}", node.size());
    case YAML::NodeType::Map:
      return "a mapping";
    default:
      return "an undefined value";
  }
}

/// A YAML mapping whose keys must all be read (a key nobody reads is a typo).
class Fields {
 public:
  Fields(const YAML::Node& node, std::string path, const std::string& file)
      : node_(node), path_(std::move(path)), file_(file) {
    if (!node_.IsMap()) {
      fail("{}: {}: expected a mapping, found {}", where(file_, node_), path_or_top(),
           describe(node_));
    }
  }

  bool has(const std::string& key) const { return static_cast<bool>(node_[key]); }

  YAML::Node get(const std::string& key) {
    read_.insert(key);
    return node_[key];
  }

  YAML::Node require(const std::string& key) {
    YAML::Node n = get(key);
    if (!n) fail("{}: {}: missing required key '{}'", where(file_, node_), path_or_top(), key);
    return n;
  }

  std::string field(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }

  void finish(const std::vector<std::string>& allowed) const {
    for (const auto& kv : node_) {
      const std::string key = kv.first.as<std::string>();
      if (read_.count(key) != 0) continue;
      fail("{}: {}: unknown key '{}'{}", where(file_, kv.first), path_or_top(), key,
           did_you_mean(key, allowed));
    }
  }

 private:
  std::string path_or_top() const { return path_.empty() ? "scene file" : path_; }
  YAML::Node node_;
  std::string path_;
  const std::string& file_;
  std::set<std::string> read_;
};

double number(const YAML::Node& n, const std::string& field, const std::string& file, double lo,
              double hi) {
  double v = 0.0;
  bool ok = n.IsScalar();
  if (ok) {
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      ok = false;
    }
  }
  if (!ok || !std::isfinite(v)) {
    fail("{}: {}: expected a number, found {}", where(file, n), field, describe(n));
  }
  if (v < lo || v > hi) {
    fail("{}: {}: expected a number in [{}, {}], found {}", where(file, n), field, lo, hi, v);
  }
  return v;
}

int integer(const YAML::Node& n, const std::string& field, const std::string& file, int lo,
            int hi) {
  double v = number(n, field, file, lo, hi);
  if (v != std::floor(v)) {
    fail("{}: {}: expected a whole number, found {}", where(file, n), field, v);
  }
  return static_cast<int>(v);
}

std::string text(const YAML::Node& n, const std::string& field, const std::string& file) {
  if (!n.IsScalar()) fail("{}: {}: expected text, found {}", where(file, n), field, describe(n));
  return n.Scalar();
}

std::string identifier(const YAML::Node& n, const std::string& field, const std::string& file) {
  std::string s = text(n, field, file);
  bool ok = !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
  });
  if (!ok) {
    fail("{}: {}: expected a name of letters, digits, '_', '-' or '.', found '{}'", where(file, n),
         field, s);
  }
  return s;
}

std::vector<double> numbers(const YAML::Node& n, std::size_t count, const std::string& field,
                            const std::string& file, double lo, double hi) {
  if (!n.IsSequence() || n.size() != count) {
    fail("{}: {}: expected a list of {} numbers, found {}", where(file, n), field, count,
         describe(n));
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < count; ++i) {
    out.push_back(number(n[i], fmt::format("{}[{}]", field, i), file, lo, hi));
  }
  return out;
}

math::Vec3 vec3(const YAML::Node& n, const std::string& field, const std::string& file, double lo,
                double hi) {
  auto v = numbers(n, 3, field, file, lo, hi);
  return {v[0], v[1], v[2]};
}

template <typename E>
E choice(const YAML::Node& n, const std::string& field, const std::string& file,
         const std::vector<std::pair<std::string, E>>& table) {
  std::string s = text(n, field, file);
  std::vector<std::string> names;
  for (const auto& [name, value] : table) {
    if (name == s) return value;
    names.push_back(name);
  }
  fail("{}: {}: expected one of {}, found '{}'{}", where(file, n), field, join(names, ", "), s,
       did_you_mean(s, names));
}

constexpr double kBig = 1e6;

Albedo parse_albedo(const YAML::Node& node, const std::string& path, const std::string& file) {
  Albedo a;
  Fields f(node, path, file);
  a.pattern = choice<Pattern>(f.require("pattern"), f.field("pattern"), file,
                              {{"constant", Pattern::constant},
                               {"checker", Pattern::checker},
                               {"stripes", Pattern::stripes},
                               {"noise", Pattern::noise}});
  YAML::Node colours = f.require("colours");
  std::size_t want = a.pattern == Pattern::constant ? 1 : 2;
  if (!colours.IsSequence() || colours.size() != want) {
    fail("{}: {}: expected a list of {} RGB colour{} for pattern '{}', found {}",
         where(file, colours), f.field("colours"), want, want == 1 ? "" : "s",
         text(node["pattern"], "", file), describe(colours));
  }
  a.colour_a = vec3(colours[0], f.field("colours") + "[0]", file, 0.0, 1.0);
  a.colour_b =
      want == 2 ? vec3(colours[1], f.field("colours") + "[1]", file, 0.0, 1.0) : a.colour_a;
  if (f.has("frequency")) {
    a.frequency = number(f.get("frequency"), f.field("frequency"), file, 1e-3, 1e3);
  }
  if (f.has("seed"))
    a.seed =
        static_cast<std::uint64_t>(integer(f.get("seed"), f.field("seed"), file, 0, 2147483647));
  f.finish({"pattern", "colours", "frequency", "seed"});
  return a;
}

SceneObject parse_object(const YAML::Node& node, const std::string& path, const std::string& file) {
  SceneObject o;
  Fields f(node, path, file);
  o.id = identifier(f.require("id"), f.field("id"), file);
  o.shape = choice<Shape>(f.require("shape"), f.field("shape"), file,
                          {{"sphere", Shape::sphere}, {"ellipsoid", Shape::ellipsoid}});
  o.centre = vec3(f.require("centre"), f.field("centre"), file, -kBig, kBig);
  if (o.shape == Shape::sphere) {
    double r = number(f.require("radius"), f.field("radius"), file, 1e-6, kBig);
    o.radii = {r, r, r};
  } else {
    o.radii = vec3(f.require("radii"), f.field("radii"), file, 1e-6, kBig);
  }
  o.albedo = parse_albedo(f.require("albedo"), f.field("albedo"), file);
  if (f.has("specular")) {
    Fields s(f.get("specular"), f.field("specular"), file);
    o.specular.colour = vec3(s.require("colour"), s.field("colour"), file, 0.0, 1.0);
    if (s.has("roughness")) {
      o.specular.roughness = number(s.get("roughness"), s.field("roughness"), file, 0.05, 1.0);
    }
    s.finish({"colour", "roughness"});
  }
  f.finish({"id", "shape", "centre", o.shape == Shape::sphere ? "radius" : "radii", "albedo",
            "specular"});
  return o;
}

// Smooth value noise on the integer lattice, in [0, 1].
double lattice(std::uint64_t seed, int x, int y, int z) {
  std::uint64_t h = hash3(
      seed,
      static_cast<std::uint64_t>(x) * 73856093ULL ^ static_cast<std::uint64_t>(y) * 19349663ULL,
      static_cast<std::uint64_t>(z) * 83492791ULL);
  return uniform_from_hash(h);
}

double value_noise(std::uint64_t seed, const math::Vec3& p) {
  double fx = std::floor(p.x), fy = std::floor(p.y), fz = std::floor(p.z);
  int ix = static_cast<int>(fx), iy = static_cast<int>(fy), iz = static_cast<int>(fz);
  auto smooth = [](double t) { return t * t * (3.0 - 2.0 * t); };
  double tx = smooth(p.x - fx), ty = smooth(p.y - fy), tz = smooth(p.z - fz);
  double c[2][2][2];
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      for (int d = 0; d < 2; ++d) c[a][b][d] = lattice(seed, ix + a, iy + b, iz + d);
  auto lerp = [](double u, double v, double t) { return u + (v - u) * t; };
  double x00 = lerp(c[0][0][0], c[1][0][0], tx), x10 = lerp(c[0][1][0], c[1][1][0], tx);
  double x01 = lerp(c[0][0][1], c[1][0][1], tx), x11 = lerp(c[0][1][1], c[1][1][1], tx);
  return lerp(lerp(x00, x10, ty), lerp(x01, x11, ty), tz);
}

std::string num(double v) { return fmt::format("{}", v); }
std::string rgb(const math::Vec3& v) { return fmt::format("[{}, {}, {}]", v.x, v.y, v.z); }

}  // namespace

Scene parse_scene(std::string_view yaml_text, const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml_text));
  } catch (const YAML::ParserException& e) {
    fail("{}:{}:{}: YAML syntax error: {}", file, e.mark.line + 1, e.mark.column + 1, e.msg);
  }
  Scene s;
  s.objects.clear();
  Fields f(root, "", file);
  s.name = identifier(f.require("scene"), "scene", file);
  if (f.has("seed")) {
    s.seed = static_cast<std::uint64_t>(integer(f.get("seed"), "seed", file, 0, 2147483647));
  }
  {
    Fields img(f.require("image"), "image", file);
    s.width = integer(img.require("width"), "image.width", file, 1, 16384);
    s.height = integer(img.require("height"), "image.height", file, 1, 16384);
    img.finish({"width", "height"});
  }
  if (f.has("camera")) {
    Fields cam(f.get("camera"), "camera", file);
    if (cam.has("centre")) {
      auto c = numbers(cam.get("centre"), 2, "camera.centre", file, -kBig, kBig);
      s.camera.centre_x = c[0];
      s.camera.centre_y = c[1];
    }
    s.camera.width = number(cam.require("width"), "camera.width", file, 1e-6, kBig);
    cam.finish({"centre", "width"});
  }
  if (f.has("background")) s.background = vec3(f.get("background"), "background", file, 0, kBig);
  YAML::Node objects = f.require("objects");
  if (!objects.IsSequence() || objects.size() == 0) {
    fail("{}: objects: expected a list of at least one object, found {}", where(file, objects),
         describe(objects));
  }
  std::set<std::string> ids;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    SceneObject o = parse_object(objects[i], fmt::format("objects[{}]", i), file);
    if (!ids.insert(o.id).second) {
      fail("{}: objects[{}].id: expected a unique id, found '{}' twice", where(file, objects[i]), i,
           o.id);
    }
    s.objects.push_back(std::move(o));
  }
  f.finish({"scene", "seed", "image", "camera", "background", "objects"});
  s.file = file;
  check_scene(s, file);
  return s;
}

Scene load_scene(const std::filesystem::path& path) {
  Scene s = parse_scene(read_file_text(path), path.string());
  s.file = path;
  return s;
}

std::string_view default_scene_yaml() { return kDefaultSceneYaml; }

Scene default_scene() {
  Scene s = parse_scene(kDefaultSceneYaml, "built-in scene 'egg'");
  s.file.clear();
  return s;
}

void check_scene(const Scene& scene, const std::string& at) {
  if (scene.width < 1 || scene.height < 1 || scene.width > 16384 || scene.height > 16384) {
    fail("{}: image: expected a size between 1x1 and 16384x16384, found {}x{}", at, scene.width,
         scene.height);
  }
  if (!(scene.camera.width > 0.0)) {
    fail("{}: camera.width: expected a positive width, found {}", at, scene.camera.width);
  }
  if (scene.objects.empty()) fail("{}: objects: expected at least one object, found none", at);
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const SceneObject& o = scene.objects[i];
    if (!(o.radii.x > 0 && o.radii.y > 0 && o.radii.z > 0)) {
      fail("{}: objects[{}] '{}': expected positive radii, found [{}, {}, {}]", at, i, o.id,
           o.radii.x, o.radii.y, o.radii.z);
    }
    if (!(o.specular.roughness >= 0.05 && o.specular.roughness <= 1.0)) {
      fail("{}: objects[{}] '{}': specular.roughness: expected a number in [0.05, 1], found {}", at,
           i, o.id, o.specular.roughness);
    }
    for (int c = 0; c < 3; ++c) {
      double total = std::max(comp(o.albedo.colour_a, c), comp(o.albedo.colour_b, c)) +
                     comp(o.specular.colour, c);
      if (total > 1.0 + 1e-12) {
        fail(
            "{}: objects[{}] '{}': expected albedo + specular colour <= 1 in every channel "
            "(energy conservation), found {} in channel {}",
            at, i, o.id, total, "rgb"[c]);
      }
    }
    for (std::size_t j = 0; j < i; ++j) {
      const SceneObject& p = scene.objects[j];
      double ri = std::max({o.radii.x, o.radii.y, o.radii.z});
      double rj = std::max({p.radii.x, p.radii.y, p.radii.z});
      if (math::length(o.centre - p.centre) < ri + rj) {
        fail(
            "{}: objects '{}' and '{}': expected objects whose bounding spheres are disjoint "
            "(the renderer has no inter-object visibility), found centres {:.4g} apart with "
            "bounding radii {:.4g} and {:.4g}",
            at, p.id, o.id, math::length(o.centre - p.centre), rj, ri);
      }
    }
  }
}

std::string scene_to_yaml(const Scene& s) {
  std::ostringstream out;
  out << "# yaml-language-server: $schema=https://relight-pipeline.invalid/schemas/"
         "scene.schema.json\n";
  out << "scene: " << s.name << "\n";
  out << "seed: " << s.seed << "\n";
  out << "image: {width: " << s.width << ", height: " << s.height << "}\n";
  out << "camera: {centre: [" << num(s.camera.centre_x) << ", " << num(s.camera.centre_y)
      << "], width: " << num(s.camera.width) << "}\n";
  out << "background: " << rgb(s.background) << "\n";
  out << "objects:\n";
  const char* patterns[] = {"constant", "checker", "stripes", "noise"};
  for (const SceneObject& o : s.objects) {
    out << "  - id: " << o.id << "\n";
    out << "    shape: " << (o.shape == Shape::sphere ? "sphere" : "ellipsoid") << "\n";
    out << "    centre: " << rgb(o.centre) << "\n";
    if (o.shape == Shape::sphere) {
      out << "    radius: " << num(o.radii.x) << "\n";
    } else {
      out << "    radii: " << rgb(o.radii) << "\n";
    }
    out << "    albedo:\n";
    out << "      pattern: " << patterns[static_cast<int>(o.albedo.pattern)] << "\n";
    if (o.albedo.pattern == Pattern::constant) {
      out << "      colours: [" << rgb(o.albedo.colour_a) << "]\n";
    } else {
      out << "      colours: [" << rgb(o.albedo.colour_a) << ", " << rgb(o.albedo.colour_b)
          << "]\n";
    }
    out << "      frequency: " << num(o.albedo.frequency) << "\n";
    out << "      seed: " << o.albedo.seed << "\n";
    out << "    specular: {colour: " << rgb(o.specular.colour)
        << ", roughness: " << num(o.specular.roughness) << "}\n";
  }
  return out.str();
}

Rgb albedo_at(const SceneObject& o, std::uint64_t scene_seed, const math::Vec3& p) {
  const math::Vec3 q{(p.x - o.centre.x) / o.radii.x, (p.y - o.centre.y) / o.radii.y,
                     (p.z - o.centre.z) / o.radii.z};
  const Albedo& a = o.albedo;
  auto parity = [](double v) { return static_cast<long long>(std::floor(v)) & 1LL; };
  double t = 0.0;
  switch (a.pattern) {
    case Pattern::constant:
      return a.colour_a;
    case Pattern::checker:
      t = static_cast<double>(
          (parity(a.frequency * q.x) + parity(a.frequency * q.y) + parity(a.frequency * q.z)) &
          1LL);
      break;
    case Pattern::stripes:
      t = static_cast<double>(parity(a.frequency * q.y));
      break;
    case Pattern::noise: {
      std::uint64_t seed = hash3(scene_seed, a.seed, 0xa1bed0);
      double sum = 0.0, amp = 0.5, norm = 0.0, f = a.frequency;
      for (int octave = 0; octave < 4; ++octave) {
        // Offsetting by 17.3 keeps the lattice origin away from the object's centre.
        sum += amp * value_noise(seed + static_cast<std::uint64_t>(octave),
                                 {q.x * f + 17.3, q.y * f + 17.3, q.z * f + 17.3});
        norm += amp;
        amp *= 0.5;
        f *= 2.0;
      }
      t = std::clamp(sum / norm, 0.0, 1.0);
      break;
    }
  }
  return a.colour_a * (1.0 - t) + a.colour_b * t;
}

}  // namespace relight::synth
