#pragma once
/// A mirror ball as a camera sees it: orthographic (probe.h's convention, the limit of a long
/// lens) or through a pinhole camera of known focal length, where a ball off the image centre
/// is seen along its own axis (the ray from the camera to the ball's centre) and its outline is
/// an ellipse elongated toward the image edge.
///
/// Perspective model (camera frame = DESIGN.md's world frame: x right, y up, camera at the
/// origin looking along -z; principal point at the image centre; square pixels):
///  - pixel position (x, y) (continuous, pixel (i, j) covers [i, i+1) x [j, j+1)) is the ray
///    q = normalize((x - W/2) / f, -(y - H/2) / f, -1), f the focal length in pixels;
///  - the ball (radius 1) is centred at C = A / sin(alpha) along the unit axis A, alpha the
///    half-angle of its tangent cone. A and alpha come from the image circle [cx, cy, r]: the
///    mean (normalised) ray and the mean angle to A of 64 rays through the circle's points
///    (exact for a circle about the principal point; for the ellipse of an off-axis ball the
///    circle a detector or a user fits to it differs by second-order terms);
///  - the ray q hits the ball at P (nearest root), normal n = P - C, and the ball shows the
///    reflected direction d = q - 2 (q.n) n (from the ball toward what it reflects).
/// Directions are in the camera frame in both models, so lights found from a perspective ball
/// and an orthographic one compare directly; the orthographic model is the perspective one as
/// f -> infinity (the axis becomes -z and every ray q = -z).
#include <optional>
#include <string>

#include "math/image.h"
#include "math/probe.h"
#include "math/vec.h"

namespace relight::math {

/// The camera's focal length in pixels for an image `width` pixels wide, from its horizontal
/// field of view (degrees, in (0, 180)).
double focal_px_from_fov(double fov_deg, int width);

/// The camera's focal length in pixels from the lens focal length and the sensor width (mm),
/// for an image `width` pixels wide covering the whole sensor width.
double focal_px_from_lens(double focal_mm, double sensor_width_mm, int width);

/// The camera's horizontal field of view (degrees) from a 35 mm-equivalent focal length (EXIF
/// FocalLengthIn35mmFilm), for a `width` x `height` picture. The equivalent is defined on the
/// diagonal (CIPA DC-008: the lens a 36 x 24 mm frame needs for the same diagonal angle), so
/// f_px = f35 / 43.27 mm x the picture's diagonal in pixels; for a 3:2 landscape picture this
/// is 2 atan(36 / (2 f35)), the 36 mm width directly.
double fov_from_35mm(double focal_35mm, int width, int height);

/// Where a camera's field of view came from, in the order they are tried.
enum class FovSource { manifest, exif_35mm, exif_focal_sensor, orthographic };
/// "manifest", "EXIF 35mm-equivalent", "EXIF focal + sensor", "orthographic default".
const char* fov_source_name(FovSource s);

/// The lens data a picture's EXIF block holds (each unset when absent).
struct ExifLens {
  std::optional<double> focal_mm, focal_35mm, sensor_width_mm;
};

/// A camera's field of view and where it came from; fov_deg unset: orthographic.
struct FieldOfView {
  std::optional<double> fov_deg;
  FovSource source = FovSource::orthographic;
  /// Not stated in the manifest (taken from EXIF, or the orthographic default): a warning.
  bool guessed() const { return source != FovSource::manifest; }
  std::string describe() const;  ///< "39.6 deg (EXIF 35mm-equivalent)", "orthographic default"
};

/// The field of view of a `width` x `height` picture: the manifest's (camera.fov_deg, or
/// focal_mm + sensor_mm, as manifest::camera_fov_deg gives it) when set, else EXIF's 35 mm
/// equivalent (what phones and most cameras write, computed by the camera from its own crop
/// factor), else EXIF's FocalLength over the sensor width from FocalPlaneXResolution (often
/// missing, or stated for another image size), else none (the orthographic model). Values
/// outside (0.01, 179.99) degrees are ignored.
FieldOfView resolve_field_of_view(std::optional<double> manifest_fov_deg, const ExifLens& exif,
                                  int width, int height);

/// How one ball is seen. Build with orthographic() or perspective().
class BallView {
 public:
  /// probe.h's model: every ray along -z, the disk of `circle`.
  static BallView orthographic(const Circle& circle);
  /// A pinhole camera with focal length `focal_px` (> 0) for a `width` x `height` image.
  static BallView perspective(const Circle& circle, int width, int height, double focal_px);

  bool is_perspective() const { return focal_ > 0; }
  const Circle& circle() const { return circle_; }
  /// Unit vector from the ball toward the camera (+z when orthographic).
  Vec3 toward_camera() const { return -axis_; }
  /// Half-angle of the ball's tangent cone, radians (0 when orthographic).
  double half_angle() const { return alpha_; }

  /// True when the pixel position (x, y) sees the ball.
  bool sees_ball(double x, double y) const;
  /// Direction the ball shows at pixel position (x, y) (unit); positions off the ball are
  /// taken on its outline (orthographic: projected onto the disk's rim).
  Vec3 direction_at(double x, double y) const;
  /// Pixel position of the ball point showing direction `d` (need not be unit). Directions
  /// straight behind the ball (no unique point) give a point of the outline.
  void image_of(Vec3 d, double& x, double& y) const;

 private:
  Circle circle_;
  double focal_ = 0;  // pixels; 0: orthographic
  double px_ = 0, py_ = 0;  // principal point
  Vec3 axis_{0, 0, -1};     // camera -> ball centre (unit)
  double alpha_ = 0;
  double distance_ = 0;  // |C| for a unit ball
  Vec3 ray(double x, double y) const;
};

/// latlong_from_ball through `view` (same sampling: bilinear, only pixels that see the ball).
/// With an orthographic view this IS latlong_from_ball(ball, view.circle(), width).
Image latlong_from_ball_view(const Image& ball, const BallView& view, int width);

}  // namespace relight::math
