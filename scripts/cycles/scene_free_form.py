"""kind: free_form. A hand-held lamp far enough to be directional (a sun lamp `lamp_angle_deg`
wide, irradiance 1) moved to M places, with a real chrome ball (a mirror sphere of the scene)
in frame beside the object. One 16-bit gamma-2.2 picture per place at shutter 1 s, ISO 100,
f/8 (image value = radiance x 2^shutter_log2,
linear_scale in the truth). The true directions (from the object toward the lamp) go to
DIR/truth/light_directions.txt, not into the capture.

    kind: free_form
    size: [96, 96]
    samples: 16
    lights: 24
    min_y: -0.2
    lamp_angle_deg: 8     # a sharp mirror finds the lamp by camera rays only: not too small
    shutter_log2: -1      # every picture at 1/2 s: image value = radiance / 2
    ball: {centre: [0.72, 0.7, -0.1], radius: 0.28, roughness: 0}
    truth: {...}
"""
import math
import os

import common
import imageio
import scene_light_stage


def visible_directions(m, min_y, centre, radius_object=0.7, max_from_camera_deg=150.0):
    """m spiral directions the ball can see: not shadowed by the object (a sphere of radius
    0.6 at the origin, with a margin) and within `max_from_camera_deg` of the camera (+z), as
    a user holding the lamp would place it."""
    n = m
    while True:
        keep = []
        for d in scene_light_stage.fibonacci_directions(n, min_y):
            # Ray centre + s d, s > 0, against |p| = radius_object.
            b = sum(centre[k] * d[k] for k in range(3))
            c = sum(v * v for v in centre) - radius_object ** 2
            hits = b * b - c > 0.0 and -b + math.sqrt(max(0.0, b * b - c)) > 0.0 and \
                (-b - math.sqrt(max(0.0, b * b - c)) > 0.0 or c < 0.0)
            if not hits and math.degrees(math.acos(max(-1.0, min(1.0, d[2])))) <= max_from_camera_deg:
                keep.append(d)
        if len(keep) >= m:  # m of them, evenly spread over the spiral's order
            return [keep[(i * len(keep)) // m] for i in range(m)]
        n += 1


def gamma_values(rgba, n, t, gamma=2.2):
    return [min(1.0, max(0.0, t * rgba[4 * q + c])) ** (1.0 / gamma) for q in range(n)
            for c in range(3)]


def render(desc, out):
    size = desc.get("size", [96, 96])
    w, h = size
    m = int(desc.get("lights", 24))
    ball = desc.get("ball", {})
    centre = ball.get("centre", [0.72, 0.7, -0.1])
    dirs = visible_directions(m, float(desc.get("min_y", -0.2)), centre)
    radius = float(ball.get("radius", 0.28))
    ortho = float(desc.get("ortho_width", 2.0))
    common.reset(size, desc.get("samples", 16), desc.get("seed", 0))
    common.camera(ortho)
    common.the_object()
    common.sphere("chrome_ball", tuple(centre), radius,
                  common.mirror_material(roughness=float(ball.get("roughness", 0.0))),
                  segments=96)
    lamps = [common.sun("lamp_%d" % i, d, 1.0, desc.get("lamp_angle_deg", 8.0))
             for i, d in enumerate(dirs)]
    tmp = os.path.join(out, "truth", "radiance")
    k = int(desc.get("shutter_log2", -1))  # every picture at shutter 2^k s
    t = 2.0 ** k
    label = "1/%d" % (2 ** -k) if k < 0 else "%d" % (2 ** k)
    conds = ""
    for i, lamp in enumerate(lamps):
        for other in lamps:
            other.hide_render = other is not lamp
        exr = os.path.join(tmp, "light_%03d.exr" % i)
        common.render_exr(exr)
        _, _, px = imageio.read_exr(exr)
        name = "images/light_%03d.png" % i
        imageio.write_png(os.path.join(out, name), w, h, 3, gamma_values(px, w * h, t), 16)
        conds += "  - id: light_%03d\n" % i
        if i == 0:
            conds += "    role: reference\n"
        conds += "    brackets:\n      - {image: %s, shutter: '%s'}\n" % (name, label)
        px_per_unit = w / ortho
        conds += "    aperture: f/8\n    iso: 100\n"
        conds += "    probe: {image: %s, circle: [%g, %g, %g]}\n" % (
            name, (centre[0] + ortho / 2) * px_per_unit, (ortho / 2 - centre[1]) * px_per_unit,
            radius * px_per_unit)
    # The object mask: the object alone (the ball hidden), alpha of a transparent film.
    for lamp in lamps:
        lamp.hide_render = True
    import bpy
    bpy.data.objects["chrome_ball"].hide_render = True
    common.render_exr(os.path.join(tmp, "object_alpha.exr"))
    _, _, a = imageio.read_exr(os.path.join(tmp, "object_alpha.exr"))
    imageio.write_png(os.path.join(out, "masks", "object.png"), w, h, 1,
                      [1.0 if a[4 * q + 3] > 0.5 else 0.0 for q in range(w * h)])
    desc.setdefault("truth", {}).setdefault("linear_scale", t)
    with open(os.path.join(out, "truth", "light_directions.txt"), "w") as f:
        f.write("%d\n" % m)
        for d in dirs:
            f.write("%.9f %.9f %.9f\n" % d)
    with open(os.path.join(out, "capture.yaml"), "w") as f:
        f.write("# Free-form capture rendered by Blender Cycles (scripts/cycles/render.py):\n"
                "# %d places of a lamp (sun lamp %g deg wide), chrome ball in frame, %dx%d.\n"
                % (m, desc.get("lamp_angle_deg", 8.0), w, h))
        f.write("capture: cycles_free_form\ncamera:\n  response: gamma\n  gamma: 2.2\n"
                "object_mask: masks/object.png\nconditions:\n" + conds)
