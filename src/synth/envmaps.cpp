#include "synth/envmaps.h"

#include <algorithm>
#include <cmath>

#include "base/error.h"
#include "base/strings.h"
#include "math/latlong.h"
#include "math/sphere.h"

namespace relight::synth {
namespace {

constexpr double kDeg = math::kPi / 180.0;
constexpr double kSunRadius = 2.0 * kDeg;

bool inside(const AreaLight& l, const math::Vec3& d, const math::Vec3& centre) {
  if (l.kind == AreaLight::Kind::disc) return math::dot(d, centre) >= std::cos(l.radius);
  const math::SphericalAngles a = math::angles_from_direction(d);
  if (a.theta < l.theta0 || a.theta > l.theta1) return false;
  for (double shift : {0.0, 2.0 * math::kPi, -2.0 * math::kPi}) {
    const double p = a.phi + shift;
    if (p >= l.phi0 && p <= l.phi1) return true;
  }
  return false;
}

// A conservative test: can pixel row j / column i touch the light at all?
bool may_touch(const AreaLight& l, int i, int j, int width, int height) {
  const double t0 = math::kPi * j / height, t1 = math::kPi * (j + 1) / height;
  if (l.kind == AreaLight::Kind::rect) {
    if (t1 < l.theta0 || t0 > l.theta1) return false;
    const double p0 = 2.0 * math::kPi * i / width - math::kPi;
    const double p1 = 2.0 * math::kPi * (i + 1) / width - math::kPi;
    for (double shift : {0.0, 2.0 * math::kPi, -2.0 * math::kPi}) {
      if (p1 + shift >= l.phi0 && p0 + shift <= l.phi1) return true;
    }
    return false;
  }
  const double pad = 2.0 * math::kPi / height;  // a pixel's largest angular size, generously
  if (t1 < l.theta - l.radius - pad || t0 > l.theta + l.radius + pad) return false;
  const math::Vec3 c = math::direction_from_angles(l.theta, l.phi);
  const math::Vec3 d = math::latlong_pixel_direction(i, j, width, height);
  const double pix = std::max(2.0 * math::kPi / width, math::kPi / height) * 1.5;
  return math::angle_between(c, d) <= l.radius + pix;
}

void add_uniform(Image& map, const Rgb& value) {
  for (std::size_t p = 0; p < map.pixel_count(); ++p) {
    map.data[3 * p] += static_cast<float>(value.x);
    map.data[3 * p + 1] += static_cast<float>(value.y);
    map.data[3 * p + 2] += static_cast<float>(value.z);
  }
}

AreaLight sun_light() {
  const math::SphericalAngles a = math::angles_from_direction(sun_direction());
  AreaLight l;
  l.kind = AreaLight::Kind::disc;
  l.theta = a.theta;
  l.phi = a.phi;
  l.radius = kSunRadius;
  // Disc solid angle 2 pi (1 - cos r): radiance so that the irradiance is kSunIrradiance.
  const double omega = 2.0 * math::kPi * (1.0 - std::cos(kSunRadius));
  const double v = kSunIrradiance / omega;
  l.radiance = {v, v, v};
  return l;
}

}  // namespace

AreaLight rect_light_deg(double th0, double th1, double ph0, double ph1, Rgb radiance) {
  AreaLight l;
  l.kind = AreaLight::Kind::rect;
  l.theta0 = th0 * kDeg;
  l.theta1 = th1 * kDeg;
  l.phi0 = ph0 * kDeg;
  l.phi1 = ph1 * kDeg;
  l.radiance = radiance;
  return l;
}

double area_light_coverage(const AreaLight& light, int i, int j, int width, int height,
                           int samples) {
  if (!may_touch(light, i, j, width, height)) return 0.0;
  const math::Vec3 centre = math::direction_from_angles(light.theta, light.phi);
  int in = 0;
  // Samples equally spaced in (u, cos theta) so each carries the same solid angle.
  const double c0 = std::cos(math::kPi * j / height), c1 = std::cos(math::kPi * (j + 1) / height);
  for (int b = 0; b < samples; ++b) {
    const double ct = c0 + (c1 - c0) * (b + 0.5) / samples;
    const double theta = std::acos(std::clamp(ct, -1.0, 1.0));
    for (int a = 0; a < samples; ++a) {
      const double u = i + (a + 0.5) / samples;
      const double phi = 2.0 * math::kPi * u / width - math::kPi;
      if (inside(light, math::direction_from_angles(theta, phi), centre)) ++in;
    }
  }
  return static_cast<double>(in) / (samples * samples);
}

void add_area_light(Image& map, const AreaLight& light, int samples) {
  for (int j = 0; j < map.height; ++j) {
    for (int i = 0; i < map.width; ++i) {
      const double f = area_light_coverage(light, i, j, map.width, map.height, samples);
      if (f <= 0.0) continue;
      float* px = map.pixel(i, j);
      px[0] += static_cast<float>(f * light.radiance.x);
      px[1] += static_cast<float>(f * light.radiance.y);
      px[2] += static_cast<float>(f * light.radiance.z);
    }
  }
}

std::vector<std::string> env_kind_names() {
  return {"uniform", "sky", "sun", "studio", "single_pixel"};
}

EnvKind parse_env_kind(std::string_view name) {
  const auto names = env_kind_names();
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (names[k] == name) return static_cast<EnvKind>(k);
  }
  fail("synth envmap --kind: expected one of {}, found '{}'{}", join(names, ", "), name,
       did_you_mean(name, names));
}

math::Vec3 sun_direction() { return math::direction_from_angles(55.0 * kDeg, 60.0 * kDeg); }

Image make_envmap(EnvKind kind, int width) {
  if (width < 4 || width % 2 != 0 || width > 65536) {
    fail("synth envmap --width: expected an even width between 4 and 65536, found {}", width);
  }
  const int height = width / 2;
  Image map(width, height, 3, 0.0f);
  map.attributes["relight:envmap"] = env_kind_names()[static_cast<std::size_t>(kind)];
  switch (kind) {
    case EnvKind::uniform:
      add_uniform(map, {1.0, 1.0, 1.0});
      break;
    case EnvKind::sky:
      for (int j = 0; j < height; ++j) {
        const double y = std::cos(math::kPi * (j + 0.5) / height);
        Rgb c;
        if (y >= 0.0) {
          const double t = std::pow(1.0 - y, 3.0);  // 0 at the zenith, 1 at the horizon
          c = (1.0 - t) * Rgb{0.25, 0.45, 1.0} + t * Rgb{1.2, 1.25, 1.3};
        } else {
          c = Rgb{0.18, 0.15, 0.12};
        }
        for (int i = 0; i < width; ++i) {
          float* px = map.pixel(i, j);
          px[0] = static_cast<float>(c.x);
          px[1] = static_cast<float>(c.y);
          px[2] = static_cast<float>(c.z);
        }
      }
      add_area_light(map, sun_light());
      break;
    case EnvKind::sun:
      add_area_light(map, sun_light());
      break;
    case EnvKind::studio:
      add_uniform(map, {0.02, 0.02, 0.02});
      add_area_light(map,
                     rect_light_deg(35, 60, -70, -35, {8.0, 7.8, 7.4}));  // key: upper left front
      add_area_light(map, rect_light_deg(65, 95, 45, 85, {1.5, 1.6, 1.8}));    // fill: right, low
      add_area_light(map, rect_light_deg(20, 40, 150, 210, {6.0, 6.0, 6.0}));  // rim: behind, high
      break;
    case EnvKind::single_pixel: {
      const math::LatLongPixel p = math::latlong_pixel_from_direction(
          math::direction_from_angles(60.0 * kDeg, 30.0 * kDeg), width, height);
      const double v = 1.0 / math::latlong_pixel_solid_angle(p.j, width, height);
      float* px = map.pixel(p.i, p.j);
      px[0] = px[1] = px[2] = static_cast<float>(v);
      break;
    }
  }
  return map;
}

}  // namespace relight::synth
