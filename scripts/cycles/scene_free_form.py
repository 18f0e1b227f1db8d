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
    lamp_angle_deg: 3
    shutter_log2: -1      # every picture at 1/2 s: image value = radiance / 2
    ball: {centre: [0.72, 0.7, -0.1], radius: 0.22}
    truth: {...}
"""
import os

import common
import imageio
import scene_light_stage


def gamma_values(rgba, n, t, gamma=2.2):
    return [min(1.0, max(0.0, t * rgba[4 * q + c])) ** (1.0 / gamma) for q in range(n)
            for c in range(3)]


def render(desc, out):
    size = desc.get("size", [96, 96])
    w, h = size
    m = int(desc.get("lights", 24))
    dirs = scene_light_stage.fibonacci_directions(m, float(desc.get("min_y", -0.2)))
    ball = desc.get("ball", {})
    centre = ball.get("centre", [0.72, 0.7, -0.1])
    radius = float(ball.get("radius", 0.22))
    ortho = float(desc.get("ortho_width", 2.0))
    common.reset(size, desc.get("samples", 16), desc.get("seed", 0))
    common.camera(ortho)
    common.the_object()
    common.sphere("chrome_ball", tuple(centre), radius, common.mirror_material(), segments=96)
    lamps = [common.sun("lamp_%d" % i, d, 1.0, desc.get("lamp_angle_deg", 3.0))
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
                % (m, desc.get("lamp_angle_deg", 3.0), w, h))
        f.write("capture: cycles_free_form\ncamera:\n  response: gamma\n  gamma: 2.2\n"
                "object_mask: masks/object.png\nconditions:\n" + conds)
