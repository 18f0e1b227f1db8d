"""The project's conventions (README "Conventions", DESIGN) against Blender's.

Project: right-handed, y up, orthographic camera at +z looking along -z; directions point from
the object toward the light; d(theta, phi) = (sin t sin p, cos t, sin t cos p); lat-long pixel
(i, j) centre has phi = 2 pi (i + 0.5) / W - pi, theta = pi (j + 0.5) / H (top row is up).

Blender: right-handed, z up. A project vector (x, y, z) is Blender's (x, -z, y): project up (+y)
is Blender +z, the project camera side (+z) is Blender -y. This is a rotation (det +1).

Blender's equirectangular lookup of a direction (X, Y, Z) (intern/cycles/kernel/geom: 
direction_to_equirectangular) is u = 0.5 - atan2(Y, X) / (2 pi), v = 0.5 + asin(Z) / pi with v
measured from the image's bottom. For a project direction with angles (theta, phi) we want the
pixel of our map at u = 0.5 + (phi - a) / (2 pi) (the map rotated by a: L_a(theta, phi) =
L(theta, phi - a)). A Mapping node (type POINT: out = R_z(b) S v) with scale S = (-1, 1, 1) and
b = 90 deg + a does it: after S the Blender angle atan2(Y, -X) of (X, Y) = (sin phi, -cos phi)
is -90 deg - phi, R_z adds b, giving a - phi, so u = 0.5 + (phi - a) / (2 pi). Pinned by
tests/e2e/cycles_mapping.sh (a marked spot found by our probe code where this says).
"""
import math


def to_blender(v):
    """Project (x, y, z) -> Blender (x, -z, y)."""
    x, y, z = v
    return (x, -z, y)


def from_blender(v):
    """Blender (X, Y, Z) -> project (X, Z, -Y)."""
    X, Y, Z = v
    return (X, Z, -Y)


def direction(theta, phi):
    """The project's d(theta, phi) (radians)."""
    s = math.sin(theta)
    return (s * math.sin(phi), math.cos(theta), s * math.cos(phi))


def angles(d):
    """(theta, phi) of a project direction (need not be unit)."""
    x, y, z = d
    n = math.sqrt(x * x + y * y + z * z)
    return math.acos(max(-1.0, min(1.0, y / n))), math.atan2(x, z)


def latlong_direction(i, j, w, h):
    """The project direction at the centre of lat-long pixel (i, j) of a W x H map."""
    phi = 2.0 * math.pi * (i + 0.5) / w - math.pi
    theta = math.pi * (j + 0.5) / h
    return direction(theta, phi)


def env_mapping(rotation_rad):
    """Scale and Z rotation (radians) of the world's Mapping node so that Blender shows our
    lat-long map rotated by `rotation_rad` (L_a(theta, phi) = L(theta, phi - a))."""
    return (-1.0, 1.0, 1.0), math.pi / 2.0 + rotation_rad


def normalize(v):
    n = math.sqrt(sum(c * c for c in v))
    return tuple(c / n for c in v)
