#pragma once
/// The synthetic scene: analytic convex objects (spheres and axis-aligned ellipsoids) with a
/// procedural albedo texture and a specular lobe, seen by the orthographic camera of DESIGN.md
/// (at +z, looking along -z, y up; a pixel's ray is parallel to -z). Decoded from YAML; the
/// contract for the file is schemas/scene.schema.json.
///
/// Reflectance model (the renderer's, see shading.h): Lambert (albedo / pi) plus a normalised
/// Phong lobe around the mirror direction with exponent e = 2 / roughness^2 - 2.
/// Objects are convex and the model ignores shadows and interreflections between them.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "math/vec.h"

namespace relight::synth {

/// Linear RGB reflectance or radiance triple (r, g, b) stored in a Vec3 (x = r, y = g, z = b).
using Rgb = math::Vec3;

/// Analytic shape of an object.
enum class Shape {
  sphere,     ///< all three radii equal
  ellipsoid,  ///< axis-aligned radii (x, y, z)
};

/// Procedural albedo patterns, evaluated in the object's own frame q = (p - centre) / radii
/// (a point on the unit sphere), so the texture sticks to the object.
enum class Pattern {
  constant,  ///< colours[0] everywhere
  checker,   ///< 3-D checkerboard of cells 1 / frequency wide, alternating colours[0], colours[1]
  stripes,   ///< horizontal bands along y, 1 / frequency thick, alternating the two colours
  noise,     ///< value-noise fBm (4 octaves) blending colours[0] -> colours[1], seeded
};

/// Diffuse albedo texture of an object.
struct Albedo {
  Pattern pattern = Pattern::constant;
  Rgb colour_a{0.7, 0.7, 0.7};  ///< first colour (reflectance in [0, 1] per channel)
  Rgb colour_b{0.3, 0.3, 0.3};  ///< second colour (unused by `constant`)
  double frequency = 4.0;       ///< cells, bands or noise features per unit of q
  std::uint64_t seed = 1;       ///< noise seed (the scene seed is mixed in)
};

/// Specular lobe of an object.
struct Specular {
  Rgb colour{0.0, 0.0, 0.0};  ///< specular albedo per channel (what the lobe integrates to)
  double roughness = 0.3;     ///< in [0.05, 1]; exponent = 2 / roughness^2 - 2
  /// Phong exponent of the lobe: 2 / roughness^2 - 2 (0 at roughness 1).
  double exponent() const { return 2.0 / (roughness * roughness) - 2.0; }
};

/// One convex object.
struct SceneObject {
  std::string id;
  Shape shape = Shape::sphere;
  math::Vec3 centre{0.0, 0.0, 0.0};  ///< world units
  math::Vec3 radii{1.0, 1.0, 1.0};   ///< world units, > 0
  Albedo albedo;
  Specular specular;
};

/// The orthographic camera: the image covers the world rectangle of `width` world units
/// centred on (centre_x, centre_y); its height is width * image_height / image_width, so
/// pixels are square. Pixel (i, j) (top row j = 0) sees the ray through
/// x = x_min + (i + 0.5) w / W, y = y_max - (j + 0.5) h / H, travelling along -z.
struct OrthoCamera {
  double centre_x = 0.0;
  double centre_y = 0.0;
  double width = 2.4;  ///< world units, > 0
};

/// A whole scene.
struct Scene {
  std::string name = "scene";  ///< [A-Za-z0-9_.-]+, used in file names
  std::uint64_t seed = 1;      ///< base seed of every random choice made from this scene
  int width = 256;             ///< image width, pixels
  int height = 256;            ///< image height, pixels
  OrthoCamera camera;
  Rgb background{0.0, 0.0, 0.0};  ///< linear radiance of pixels that see no object
  std::vector<SceneObject> objects;
  std::filesystem::path file;  ///< where it was read from ("" for built-in scenes)

  /// Height of the viewed world rectangle (world units).
  double view_height() const { return camera.width * height / width; }
};

/// Decodes a scene from YAML text. `file` names the source in messages. Throws UserError
/// "FILE:LINE:COL: FIELD: expected ..., found ..." for a syntax error, a missing or
/// misspelt key (with a did-you-mean hint), a wrong type or an out-of-range value, and for
/// scenes the renderer cannot represent (overlapping objects, albedo + specular > 1).
Scene parse_scene(std::string_view yaml_text, const std::string& file);

/// Reads and decodes a scene file (see parse_scene). Throws UserError naming the file.
Scene load_scene(const std::filesystem::path& path);

/// The built-in scene used when no --scene is given: a textured, slightly glossy egg
/// (captures/scenes/egg.yaml holds the same text).
Scene default_scene();

/// The YAML text of the built-in scene.
std::string_view default_scene_yaml();

/// Serialises a scene back to YAML that parse_scene reads into an equal scene (numbers are
/// written with round-trip precision). The first line is the schema comment.
std::string scene_to_yaml(const Scene& scene);

/// Checks the invariants parse_scene enforces (sizes, ranges, energy, overlaps) on a scene
/// built in code. Throws UserError whose message starts with `where`.
void check_scene(const Scene& scene, const std::string& where);

/// The diffuse albedo of `object` at world point `p` on its surface (linear, [0, 1]).
Rgb albedo_at(const SceneObject& object, std::uint64_t scene_seed, const math::Vec3& p);

}  // namespace relight::synth
