"""kind: office. The office room (office_room.py) with the object, a white wall card and, for
the probe pictures, a chrome ball at the object's place. Per condition: the object picture as
3 sRGB 8-bit brackets 2 stops apart around a Program-mode exposure, the ball picture as 5
sRGB 16-bit brackets 2 stops apart (and shorter ones until no pixel clips, as a careful user
brackets a probe: probe_stops), both with shot and read noise (sensor value s = L t at
ISO 100, f/8; s = 1 is full scale). Masks are boxes on the unwrapped probe around each
condition's light, as a user draws them (low_freq: 12 deg beyond the light, high_freq: 4 deg);
the dark room gets the residual. The noise-free renders go to DIR/truth/radiance/ and
DIR/truth/probes/ (what the pipeline must not see).

    kind: office
    size: [96, 96]
    samples: 64
    clamp_indirect: 10    # capture pictures only; the truth is unclamped
    caustics: false
    probe_size: 96
    mask_width: 128
    noise: true
    seed: 1
    truth: {...}
"""
import json
import math
import os
import random

import common
import imageio
import office_room
from axes import latlong_direction, angles

FULL_WELL = 4000.0
READ_NOISE = 0.002


def srgb_code(s):
    s = min(1.0, max(0.0, s))
    return 12.92 * s if s <= 0.0031308 else 1.055 * s ** (1.0 / 2.4) - 0.055


def shutter_label(k):
    return "1/%d" % (2 ** -k) if k < 0 else "%d" % (2 ** k)


def metered(rgba, target=0.18):
    """log2 of the Program-mode shutter: the mean sensor value at `target`."""
    n = len(rgba) // 4
    mean = sum(rgba[4 * q] + rgba[4 * q + 1] + rgba[4 * q + 2] for q in range(n)) / (3.0 * n)
    return int(round(math.log2(target / max(mean, 1e-9))))


def probe_stops(rgba, kb, full=0.9):
    """log2 shutters of the ball's brackets: 5 brackets 2 stops apart around the metered kb,
    and, as a careful user brackets a light probe, shorter ones 2 stops apart until the
    brightest pixel is below `full` of full scale (a small lamp seen in the ball clips ~4
    stops above the metered exposure; its light would be lost in every bracket)."""
    peak = max(max(rgba[4 * q], rgba[4 * q + 1], rgba[4 * q + 2]) for q in range(len(rgba) // 4))
    ks = [kb - 4, kb - 2, kb, kb + 2, kb + 4]
    while peak * 2.0 ** ks[0] > full:
        ks.insert(0, ks[0] - 2)
    return ks


def write_brackets(rgba, w, h, ks, prefix, out, bits, rng, noise):
    names = []
    for k in ks:
        t = 2.0 ** k
        vals = []
        for q in range(w * h):
            for c in range(3):
                s = rgba[4 * q + c] * t
                if noise:
                    s += rng.gauss(0.0, math.sqrt(max(s, 0.0) / FULL_WELL + READ_NOISE ** 2))
                vals.append(srgb_code(s))
        name = "%s_%s.png" % (prefix, shutter_label(k).replace("/", "-"))
        imageio.write_png(os.path.join(out, name), w, h, 3, vals, bits)
        names.append((name, shutter_label(k)))
    return names


def write_masks(out, width, pad, folder):
    h = width // 2
    boxes = {c[0]: office_room.mask_box(c[0], pad) for c in office_room.CONDITIONS}
    dirs = [[angles(latlong_direction(i, j, width, h)) for i in range(width)] for j in range(h)]
    covered = [[False] * width for _ in range(h)]
    files = {}
    for cid, box in boxes.items():
        if box is None:
            continue
        vals = []
        for j in range(h):
            for i in range(width):
                t, p = (math.degrees(v) for v in dirs[j][i])
                inside = box[0] <= t <= box[1] and box[2] <= p <= box[3]
                covered[j][i] = covered[j][i] or inside
                vals.append(1.0 if inside else 0.0)
        files[cid] = "masks/%s/%s.png" % (folder, cid)
        imageio.write_png(os.path.join(out, files[cid]), width, h, 1, vals)
    for cid, box in boxes.items():
        if box is None:
            files[cid] = "masks/%s/%s.png" % (folder, cid)
            imageio.write_png(os.path.join(out, files[cid]), width, h, 1,
                              [0.0 if covered[j][i] else 1.0
                               for j in range(h) for i in range(width)])
    return files


def render(desc, out):
    size = desc.get("size", [96, 96])
    probe = int(desc.get("probe_size", 96))
    samples = int(desc.get("samples", 64))
    noise = bool(desc.get("noise", True))
    rng = random.Random(int(desc.get("seed", 1)))
    s = common.reset(size, samples, int(desc.get("seed", 1)))
    s.render.film_transparent = False
    # Capture pictures only (never the truth): fireflies of small emitters seen through the
    # glossy object are clamped, as a camera's noise would not show them.
    s.cycles.sample_clamp_indirect = float(desc.get("clamp_indirect", 10.0))
    s.cycles.caustics_reflective = bool(desc.get("caustics", False))
    s.cycles.caustics_refractive = bool(desc.get("caustics", False))
    walls, emitters, torch = office_room.build()
    objects = common.the_object()
    card = common.rectangle("card", (-0.9, 0.62, -0.3), (0.24, 0, 0), (0, 0.24, 0),
                            common.material("card", (0.85, 0.85, 0.85), roughness=1.0,
                                            specular=0.0))
    ball = common.sphere("chrome_ball", (0.0, 0.0, 0.0), 0.3, common.mirror_material(),
                         segments=96)
    cam_obj = common.camera(desc.get("ortho_width", 2.0), distance=3.5, name="camera_object")
    cam_ball = common.camera(0.6, distance=3.5, name="camera_ball")
    # The card's pixel rectangle (1 px inside its edges).
    w, h = size
    cx0 = int(math.ceil((-0.9 + 1.0) / 2.0 * w)) + 1
    cx1 = int(math.floor((-0.66 + 1.0) / 2.0 * w)) - 1
    cy0 = int(math.ceil((1.0 - 0.86) / 2.0 * h)) + 1
    cy1 = int(math.floor((1.0 - 0.62) / 2.0 * h)) - 1
    truth = {"kind": "office", "sensor": "s = L t (ISO 100, f/8), shot noise s/%g, read %g; "
             "sRGB, 8-bit object, 16-bit probe" % (FULL_WELL, READ_NOISE), "conditions": {}}
    conds = ""
    for (cid, names, torch_on, role, overlap_of, tinted, text) in office_room.CONDITIONS:
        for n, e in emitters.items():
            e.hide_render = not (n in names or n == "door_gap")
        torch.hide_render = not torch_on
        # The object picture.
        ball.hide_render = True
        for o in objects + [card]:
            o.hide_render = False
        s.camera = cam_obj
        s.render.resolution_x, s.render.resolution_y = size
        obj_exr = os.path.join(out, "truth", "radiance", cid + ".exr")
        common.render_exr(obj_exr)
        # The probe picture: the ball alone at the object's place.
        ball.hide_render = False
        for o in objects + [card]:
            o.hide_render = True
        s.camera = cam_ball
        s.render.resolution_x = s.render.resolution_y = probe
        ball_exr = os.path.join(out, "truth", "probes", cid + "_ball.exr")
        common.render_exr(ball_exr)
        _, _, img = imageio.read_exr(obj_exr)
        _, _, bimg = imageio.read_exr(ball_exr)
        k = metered(img)
        obj_b = write_brackets(img, w, h, [k - 2, k, k + 2], "images/" + cid, out, 8, rng, noise)
        kb = metered(bimg, 0.05)
        ball_b = write_brackets(bimg, probe, probe, probe_stops(bimg, kb),
                                "probes/" + cid, out, 16, rng, noise)
        if role == "reference":
            truth["linear_scale"] = 2.0 ** (k - 2)
            truth["linear_scale_meaning"] = ("radiance -> merged image units: the reference "
                                             "condition's first bracket, t ISO/100 (8/N)^2")
        truth["conditions"][cid] = {"radiance": "truth/radiance/%s.exr" % cid,
                                    "probe": "truth/probes/%s_ball.exr" % cid,
                                    "shutters": [b[1] for b in obj_b], "role": role,
                                    "overlap_of": overlap_of or ""}
        conds += "  - id: %s\n    description: %s\n" % (cid, text)
        if role != "normal":
            conds += "    role: %s\n" % role
        if overlap_of:
            conds += "    overlap_of: %s\n" % overlap_of
        if tinted:
            conds += "    tinted: true\n"
        conds += "    brackets:\n"
        for name, label in obj_b:
            conds += "      - {image: %s, shutter: '%s'}\n" % (name, label)
        conds += "    aperture: f/8\n    iso: 100\n"
        r = probe / 2.0
        conds += "    probe:\n      circle: [%g, %g, %g]\n      brackets:\n" % (r, r, r)
        for name, label in ball_b:
            conds += "        - {image: %s, shutter: '%s'}\n" % (name, label)
        conds += "    lights:\n"
        for t, p in office_room.light_directions(cid):
            conds += "      - {theta: %.4f, phi: %.4f}\n" % (t, p)
    mw = int(desc.get("mask_width", 128))
    low = write_masks(out, mw, 12.0, "low")
    high = write_masks(out, mw, 4.0, "high")
    # The object mask: the object alone, transparent film.
    for o in walls + list(emitters.values()) + [card, ball]:
        o.hide_render = True
    torch.hide_render = True
    for o in objects:
        o.hide_render = False
    s.render.film_transparent = True
    s.camera = cam_obj
    s.render.resolution_x, s.render.resolution_y = size
    s.cycles.samples = 4
    mask_exr = os.path.join(out, "truth", "object_alpha.exr")
    common.render_exr(mask_exr)
    _, _, a = imageio.read_exr(mask_exr)
    imageio.write_png(os.path.join(out, "masks", "object.png"), w, h, 1,
                      [1.0 if a[4 * q + 3] > 0.5 else 0.0 for q in range(w * h)])
    os.makedirs(os.path.join(out, "truth"), exist_ok=True)
    with open(os.path.join(out, "truth", "office_room.json"), "w") as f:
        json.dump(truth, f, indent=1)
    desc.setdefault("truth", {}).setdefault("linear_scale", truth["linear_scale"])
    y = ("# Office-room capture rendered by Blender Cycles (scripts/cycles/render.py, kind office):\n"
         "# %d conditions, object %dx%d (3 sRGB 8-bit brackets), chrome ball %d px (5+ sRGB 16-bit\n"
         "# brackets, down to no clipping), %d samples per pixel, noise %s.\n"
         % (len(office_room.CONDITIONS), w, h, probe, samples, "on" if noise else "off"))
    y += "capture: cycles_office\ncamera:\n  response: srgb\nobject_mask: masks/object.png\n"
    y += "colour_patches:\n  - {name: white_card, rect: [%d, %d, %d, %d]}\n" % (
        cx0, cy0, cx1 - cx0 + 1, cy1 - cy0 + 1)
    y += "conditions:\n" + conds
    y += "mask_sets:\n  low_freq:\n"
    y += "".join("    %s: %s\n" % (c, f) for c, f in low.items())
    y += "  high_freq:\n" + "".join("    %s: %s\n" % (c, f) for c, f in high.items())
    with open(os.path.join(out, "capture.yaml"), "w") as f:
        f.write(y)
