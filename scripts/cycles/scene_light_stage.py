"""kind: light_stage. One image per sun lamp (strength 1: irradiance 1 W/m^2), the object
alone, black world. Writes DIR/images/light_{i}.exr (linear float), light_directions.txt
(count, then x y z from the object toward the light), light_intensities.txt (1 1 1),
masks/object.png and capture.yaml.

    kind: light_stage
    size: [48, 48]
    samples: 16
    lights: 64            # a Fibonacci spiral over directions with y >= min_y
    min_y: -0.5
    sun_angle_deg: 0.5
    truth: {...}          # truth.py
"""
import math
import os

import common
import imageio


def fibonacci_directions(n, min_y):
    """n directions with y >= min_y, evenly spread (project axes)."""
    out = []
    golden = math.pi * (3.0 - math.sqrt(5.0))
    for k in range(n):
        y = 1.0 - (k + 0.5) / n * (1.0 - min_y)
        r = math.sqrt(max(0.0, 1.0 - y * y))
        a = golden * k
        out.append((r * math.sin(a), y, r * math.cos(a)))
    return out


def write_object_mask(exr_path, png_path):
    w, h, px = imageio.read_exr(exr_path)
    imageio.write_png(png_path, w, h, 1, [1.0 if px[4 * q + 3] > 0.5 else 0.0
                                          for q in range(w * h)])


def render(desc, out):
    size = desc.get("size", [48, 48])
    n = int(desc.get("lights", 64))
    dirs = fibonacci_directions(n, float(desc.get("min_y", -0.5)))
    common.reset(size, desc.get("samples", 16), desc.get("seed", 0))
    common.camera(desc.get("ortho_width", 2.0))
    common.the_object()
    lamps = [common.sun("sun_%d" % i, d, 1.0, desc.get("sun_angle_deg", 0.5))
             for i, d in enumerate(dirs)]
    for i, lamp in enumerate(lamps):
        for other in lamps:
            other.hide_render = other is not lamp
        common.render_exr(os.path.join(out, "images", "light_%d.exr" % i))
    write_object_mask(os.path.join(out, "images", "light_0.exr"),
                      os.path.join(out, "masks", "object.png"))
    with open(os.path.join(out, "light_directions.txt"), "w") as f:
        f.write("%d\n" % n)
        for d in dirs:
            f.write("%.9f %.9f %.9f\n" % d)
    with open(os.path.join(out, "light_intensities.txt"), "w") as f:
        for _ in dirs:
            f.write("1 1 1\n")
    with open(os.path.join(out, "capture.yaml"), "w") as f:
        f.write("# Light-stage capture rendered by Blender Cycles (scripts/cycles/render.py):\n"
                "# %d sun lamps of irradiance 1, %dx%d, %d samples per pixel.\n"
                % (n, size[0], size[1], desc.get("samples", 16)))
        f.write("capture: cycles_light_stage\nobject_mask: masks/object.png\nlight_stage:\n"
                "  directions: light_directions.txt\n  intensities: light_intensities.txt\n"
                "  convention: from_object\n  pattern: images/light_{i}.exr\n  count: %d\n" % n)
