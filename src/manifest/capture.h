#pragma once
/// The capture manifest (YAML): what was photographed. Decoded into plain structs whose every
/// value keeps its source location (see located.h). The contract for the file format is
/// schemas/capture.schema.json; this header is its C++ image. Paths are resolved relative to
/// the manifest's folder (absolute paths are kept), lexically normalised.
///
/// Roles: each condition carries `role: reference | dark_room | normal` (default normal).
/// Exactly one condition is the reference; at most one is the dark room.
/// Overlaps (thesis 5.4.3): `overlap_of: X` on a condition says "this condition is the full
/// window whose half is condition X": the subtract stage replaces this condition by
/// (this - X) after exposure scaling.
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "manifest/located.h"
#include "math/near_light.h"

namespace relight::manifest {

/// How the camera maps scene radiance to pixel code values.
enum class Response {
  linear,     ///< code values are proportional to radiance
  gamma,      ///< radiance = code^gamma (Camera::gamma)
  srgb,       ///< the IEC 61966-2-1 sRGB curve
  calibrate,  ///< recover the curve from the brackets (Debevec-Malik, smoothness lambda)
};

/// Name as written in manifests ("linear", "gamma", "srgb", "calibrate").
const char* response_name(Response response);

/// The camera's response model.
struct Camera {
  Located<Response> response{Response::srgb, {}};
  Located<double> gamma{2.2, {}};        ///< exponent for Response::gamma (> 0)
  Located<double> smoothness{50.0, {}};  ///< Debevec-Malik lambda for Response::calibrate (>= 0)
  /// The lens, for seeing a mirror ball in perspective (math/ball_view.h): the horizontal field
  /// of view of the full picture, or the focal length and the sensor width (both mm). None:
  /// the orthographic model (a long lens).
  std::optional<Located<double>> fov_deg;
  std::optional<Located<double>> focal_mm;
  std::optional<Located<double>> sensor_mm;
  /// The brackets are camera RAW files (io/raw.h: read linear), so `response` is linear: set
  /// when the manifest leaves `camera.response` out (another response is refused).
  bool response_from_raw = false;
  /// Solver for Response::calibrate: auto (best held-out fit) | debevec_malik | robertson |
  /// mitsunaga_nayar.
  Located<std::string> solver{"auto", {}};
  /// White balance of camera RAW brackets (io/raw.h): as_shot (the file's multipliers),
  /// daylight (from its colour matrix), none (unit multipliers) or custom (the given R, G, B
  /// multipliers, positive). Refused when no bracket is a RAW file.
  Located<std::string> white_balance{"as_shot", {}};
  std::optional<std::array<double, 3>> white_balance_multipliers;  ///< for custom
  Loc loc;                               ///< the `camera:` mapping
};

/// The camera's horizontal field of view in degrees (fov_deg, or 2 atan(sensor / 2 focal)),
/// none when the manifest gives no lens.
std::optional<double> camera_fov_deg(const Camera& camera);

/// One exposure of a bracket. Exactly one of `shutter` and `stops` is set (a bracket that
/// gives neither takes its shutter from the picture's EXIF exposure time, or the manifest is
/// refused naming the file and field).
struct Bracket {
  Located<std::filesystem::path> image;  ///< resolved path of the picture
  /// Exposure time in seconds (> 0, finite), parsed from "1/15", "0.5", "1.3\"", "2s", 30,
  /// or read from EXIF (shutter_from_exif; its location is the bracket's).
  std::optional<Located<double>> shutter;
  /// The bracket gives neither shutter nor stops: shutter is the picture's
  /// Exif.Photo.ExposureTime (a picture without one makes the manifest invalid).
  bool shutter_from_exif = false;
  /// Exposure offset in stops (factor 2 per stop) from the condition's base exposure
  /// (Condition::shutter when given), parsed from "+2/3", "-1", 0.
  std::optional<Located<double>> stops;
  Loc loc;  ///< the bracket's mapping (or the image's list entry)
};

/// Rectangle in pixels of an image: top-left corner (x, y), width, height (> 0), top row 0.
struct Rect {
  int x = 0;
  int y = 0;
  int w = 0;
  int h = 0;
};

/// Ball circle in pixels of the probe image: centre (cx, cy), radius r (> 0), top row 0.
struct Circle {
  double cx = 0;
  double cy = 0;
  double r = 0;
};

/// How a light probe was recorded.
enum class ProbeFormat {
  mirror_ball,  ///< a photograph of a mirror ball; `circle` gives the ball in the image
  latlong,      ///< an already unwrapped lat-long map (W = 2H, DESIGN conventions)
};

/// The light probe of a condition.
struct Probe {
  Located<ProbeFormat> format{ProbeFormat::mirror_ball, {}};
  /// The probe's exposures: one entry without shutter/stops for a single (HDR or LDR)
  /// image, or a bracket list with exposures like the condition's.
  std::vector<Bracket> brackets;
  std::optional<Located<Circle>> circle;  ///< required for mirror_ball
  Loc loc;
};

/// A manual light selection on a condition's lat-long probe (thesis 5.5.1).
struct LightSelection {
  enum class Kind {
    direction,  ///< theta/phi (written in degrees, stored in radians; DESIGN's spherical frame)
    pixel,      ///< a pixel (x, y) of the lat-long probe, top row 0
    rect,       ///< a rectangle of the lat-long probe
    /// a pixel (x, y) of the mirror-ball probe IMAGE (integer = pixel centre, top row 0): the
    /// highlight of a free-form condition (thesis 6.1.2); the probe needs a circle
    ball_pixel,
    /// the light's position [x, y, z] in world units (a free-form torch given by position:
    /// near lights, math/near_light.h); the capture then needs its top-level `geometry`
    position,
  };
  Kind kind = Kind::direction;
  double theta = 0;               ///< radians from +y, in [0, pi]   (Kind::direction)
  double phi = 0;                 ///< radians, atan2(x, z), in [-pi, pi] (Kind::direction)
  std::array<double, 2> pixel{};  ///< (x, y) pixels (Kind::pixel, Kind::ball_pixel)
  Rect rect;                      ///< (Kind::rect)
  std::array<double, 3> position{};  ///< world units (Kind::position)
  Loc loc;
};

/// What a condition is for.
enum class Role {
  normal,     ///< an ordinary lighting condition
  reference,  ///< the one all exposure and colour scaling factors are relative to (5.4.1)
  dark_room,  ///< all lights off: indirect light, subtracted from every condition (5.4.4)
};

/// Name as written in manifests ("normal", "reference", "dark_room").
const char* role_name(Role role);

/// One lighting condition of an office-room or free-form capture.
struct Condition {
  Located<std::string> id;  ///< unique, [A-Za-z0-9_.-]+
  Located<std::string> description;
  Located<Role> role{Role::normal, {}};
  std::optional<Located<std::string>> overlap_of;  ///< id of this (full) window's half
  std::vector<Bracket> brackets;                   ///< the object's exposures (>= 1)
  std::optional<Located<double>> shutter;          ///< base exposure (s) for `stops` offsets
  std::optional<Located<double>> aperture;         ///< f-number N (> 0), from "f/5.6" or 5.6
  std::optional<Located<double>> iso;              ///< ISO speed (> 0)
  std::optional<Probe> probe;
  Located<bool> tinted{false, {}};     ///< needs a colour scaling factor (5.4.2)
  std::vector<LightSelection> lights;  ///< manual light selections on the probe
  Located<bool> align_mtb{false, {}};  ///< align: mtb (true) | none: translate the brackets
  Located<bool> deghost{false, {}};    ///< moving content from the reference exposure
  Loc loc;                             ///< the condition's list entry
};

/// A colour patch on a white wall, seen in every condition's object image (5.4.2).
struct ColourPatch {
  Located<std::string> name;  ///< optional label ("" when not given)
  Located<Rect> rect;
  Loc loc;
};

/// Pixels that must not be used in HDR assembly (e.g. Debevec's pure-blue border).
struct InvalidPixels {
  /// 8-bit RGB code value marking an invalid pixel in any bracket, e.g. [0, 0, 255].
  std::optional<Located<std::array<int, 3>>> color;
  /// Mask image, same size as the brackets: white (non-zero) = valid, black = invalid.
  std::optional<Located<std::filesystem::path>> mask;
  Loc loc;
};

/// One entry of a mask set: the mask image of one condition.
struct ConditionMask {
  Located<std::string> condition;  ///< a condition id
  Located<std::filesystem::path> image;
};

/// A named set of masks on the lat-long probe (e.g. low_freq, high_freq; thesis 5.6).
struct MaskSet {
  Located<std::string> name;
  std::vector<ConditionMask> masks;
  Loc loc;
};

/// Which way the light-stage directions file points.
enum class DirectionConvention {
  toward_object,  ///< vectors from the light toward the object (negated on load)
  from_object,    ///< vectors from the object toward the light (DESIGN's convention)
};

/// A light-stage capture: one image per directional light (thesis chapter 4).
struct LightStage {
  /// Text file: first line the count N, then N lines "x y z" (camera frame, y up, +z toward
  /// the viewer), one per image index.
  Located<std::filesystem::path> directions;
  /// Optional text file: N lines of one intensity or "r g b" (all lights equal when absent).
  std::optional<Located<std::filesystem::path>> intensities;
  Located<DirectionConvention> convention{DirectionConvention::from_object, {}};
  /// The images in light order: given as a list, or expanded from `pattern` (a path with
  /// "{i}" replaced by start, start+1, ..., start+count-1).
  std::vector<Located<std::filesystem::path>> images;
  std::optional<Located<std::string>> pattern;  ///< as written, when the images came from it
  Located<double> gamma{2.2, {}};               ///< 8-bit images are linearised as (p/255)^gamma
  /// Near lights: `positions: FILE` instead of `directions` (then `directions` holds that
  /// file: N lines "x y z", light positions in world units; `convention` does not apply) and
  /// `geometry`, where the pixels lie (math/near_light.h).
  bool positions = false;
  std::optional<Located<math::NearGeometry>> geometry;
  Loc loc;
};

/// Ground truth of a synthetic capture.
struct GroundTruth {
  Located<std::filesystem::path> scene;  ///< the synth scene file the capture was made from
  Loc loc;
};

/// A decoded capture manifest.
struct CaptureManifest {
  std::filesystem::path file;    ///< the manifest as given
  std::filesystem::path folder;  ///< folder relative paths are resolved from
  Located<std::string> name;     ///< the `capture:` value
  Located<std::string> description;
  Camera camera;
  InvalidPixels invalid_pixels;
  std::optional<Located<std::filesystem::path>> object_mask;  ///< white = object
  std::vector<Condition> conditions;
  std::vector<ColourPatch> colour_patches;
  std::vector<MaskSet> mask_sets;
  std::optional<LightStage> light_stage;
  /// Free-form near lights: where the pixels lie (math/near_light.h), for conditions whose
  /// light is given by `position` (then every condition's is). A light stage gives its own
  /// under light_stage.geometry.
  std::optional<Located<math::NearGeometry>> geometry;
  std::optional<GroundTruth> ground_truth;
  /// Warnings found while checking (e.g. HDR pixels beyond the half-float range); `run` logs
  /// them.
  std::vector<Problem> warnings;

  /// The condition with Role::reference, or nullptr (a valid manifest has exactly one when it
  /// has conditions).
  const Condition* reference() const;
  /// The condition with Role::dark_room, or nullptr.
  const Condition* dark_room() const;
  /// The condition called `id`, or nullptr.
  const Condition* find_condition(const std::string& id) const;
};

/// Parses a shutter speed as written on a camera: "1/15" (fraction), "0.5", "1.3\"" (a
/// double quote means seconds, as cameras show long exposures), "2s", "30" (seconds).
/// Returns seconds. Throws UserError saying what was expected and what was found when the
/// text is not one of these forms or the value is not positive and finite ("0", "-1/30",
/// "1/0", "abc", "nan", "inf").
double parse_shutter(std::string_view text);

/// Parses an exposure offset in stops: "+2/3", "-1", "0", "1.5". Returns stops (finite).
/// Throws UserError saying what was expected and what was found.
double parse_stops(std::string_view text);

/// Parses an aperture: "f/5.6", "F5.6", "5.6". Returns the f-number (> 0, finite).
/// Throws UserError saying what was expected and what was found.
double parse_aperture(std::string_view text);

/// Decodes and checks the capture manifest at `path`: structure (as the schema says), then
/// meaning (files exist and are images, exposures, roles, ids, overlaps, mask sizes, ball
/// circles). Every problem is added to `problems`; returns the manifest when none was found.
/// Never throws for user errors (an unreadable file or YAML syntax error is a problem too).
std::optional<CaptureManifest> check_capture(const std::filesystem::path& path, Problems& problems);

/// Like check_capture, but throws UserError listing every problem when there is any.
CaptureManifest load_capture(const std::filesystem::path& path);

}  // namespace relight::manifest
