#pragma once
/// Procedural lat-long env maps (DESIGN conventions: W x W/2, centre column +z, top row +y,
/// linear radiance) and the area-light primitives they and the office-room conditions are
/// made of. Everything is deterministic: no randomness at all.
#include <string>
#include <string_view>
#include <vector>

#include "math/image.h"
#include "synth/scene.h"

namespace relight::synth {

/// A light on the sphere of directions, rasterised into a lat-long map with partial-pixel
/// coverage (supersampled), so its energy is right even when it is smaller than a pixel.
struct AreaLight {
  enum class Kind {
    disc,  ///< directions within `radius` radians of (theta, phi)
    rect,  ///< theta in [theta0, theta1] and phi in [phi0, phi1] (radians; phi may wrap past pi)
  };
  Kind kind = Kind::disc;
  double theta = 0.0;                 ///< disc centre, radians from +y
  double phi = 0.0;                   ///< disc centre, radians, atan2(x, z)
  double radius = 0.1;                ///< disc angular radius, radians (> 0)
  double theta0 = 0.0, theta1 = 0.0;  ///< rect polar range, radians
  double phi0 = 0.0, phi1 = 0.0;      ///< rect azimuth range, radians (phi0 < phi1)
  Rgb radiance{1.0, 1.0, 1.0};        ///< linear radiance inside the light
};

/// A rectangular area light: theta in [th0, th1], phi in [ph0, ph1], all in DEGREES (converted
/// to the radians AreaLight stores), with linear radiance `radiance`.
AreaLight rect_light_deg(double th0, double th1, double ph0, double ph1, Rgb radiance);

/// Adds `light` to a 3-channel lat-long map: each pixel gains radiance times the fraction of
/// its area the light covers (samples x samples points per pixel). samples >= 1.
void add_area_light(Image& map, const AreaLight& light, int samples = 8);

/// The fraction of lat-long pixel (i, j) covered by `light` (samples x samples points).
double area_light_coverage(const AreaLight& light, int i, int j, int width, int height,
                           int samples);

/// Kinds of procedural env map.
enum class EnvKind {
  uniform,       ///< radiance 1 everywhere
  sky,           ///< blue-to-white sky gradient, dim ground, a sun disc (2 deg radius)
  sun,           ///< the sky's sun disc alone on black
  studio,        ///< dark backdrop with a key, a fill and a rim light (rectangles)
  single_pixel,  ///< one pixel whose irradiance at normal incidence is 1, black elsewhere
};

/// Names accepted by parse_env_kind, in EnvKind order.
std::vector<std::string> env_kind_names();

/// EnvKind from its name. Throws UserError "synth envmap --kind: expected one of ..., found
/// 'x'" with a did-you-mean hint.
EnvKind parse_env_kind(std::string_view name);

/// Direction (toward the light) of the sky's and sun map's sun: 35 deg above the horizon at
/// phi = 60 deg (front right).
math::Vec3 sun_direction();

/// Irradiance (at normal incidence) of the sun disc of `sky` and `sun`: 20 per channel.
inline constexpr double kSunIrradiance = 20.0;

/// A width x width/2 map of `kind` (width even and >= 4; throws UserError otherwise).
Image make_envmap(EnvKind kind, int width);

}  // namespace relight::synth
