"""kind: mapping. A mirror ball filling the frame under a generated lat-long map with one
marked spot, rotated by `rotation_deg` (project sense). Writes DIR/spot.exr (the map),
DIR/ball.exr and DIR/mapping.json (where the spot must appear: theta, phi + rotation).

    kind: mapping
    size: [128, 128]
    samples: 4
    spot: {theta_deg: 60, phi_deg: 30, radius_deg: 6}
    rotation_deg: 70
"""
import json
import math
import os

import common
import imageio
from axes import angles, direction, latlong_direction


def spot_map(theta, phi, radius, w=256):
    h = w // 2
    centre = direction(theta, phi)
    cos_r = math.cos(radius)
    px = [0.0] * (w * h * 4)
    for j in range(h):
        for i in range(w):
            d = latlong_direction(i, j, w, h)
            c = sum(d[k] * centre[k] for k in range(3))
            v = 50.0 if c >= cos_r else 0.05
            q = 4 * (j * w + i)
            px[q:q + 4] = [v, v, v, 1.0]
    return w, h, px


def render(desc, out):
    size = desc.get("size", [128, 128])
    spot = desc.get("spot", {})
    theta = math.radians(spot.get("theta_deg", 60.0))
    phi = math.radians(spot.get("phi_deg", 30.0))
    radius = math.radians(spot.get("radius_deg", 6.0))
    rot = math.radians(desc.get("rotation_deg", 0.0))
    scene = common.reset(size, desc.get("samples", 4))
    scene.render.image_settings.color_mode = "RGB"  # PFM (what the test reads) holds RGB
    w, h, px = spot_map(theta, phi, radius)
    imageio.write_exr(os.path.join(out, "spot.exr"), w, h, px)
    common.camera(2.0)
    common.sphere("ball", (0.0, 0.0, 0.0), 1.0, common.mirror_material(), segments=128)
    common.set_world_envmap(os.path.join(out, "spot.exr"), rot)
    common.render_exr(os.path.join(out, "ball.exr"))
    expect_phi = math.atan2(math.sin(phi + rot), math.cos(phi + rot))
    with open(os.path.join(out, "mapping.json"), "w") as f:
        json.dump({"spot_theta_deg": math.degrees(theta), "spot_phi_deg": math.degrees(phi),
                   "rotation_deg": math.degrees(rot),
                   "expected_theta_deg": math.degrees(theta),
                   "expected_phi_deg": math.degrees(expect_phi),
                   "spot_direction": direction(theta, expect_phi)}, f, indent=1)
