"""The truth: the object alone (no room, no ball, no lamps) with the world lit by each env map
of `truth.envmaps` at each of `truth.rotations_deg` (the project's sense, axes.env_mapping).
Writes DIR/truth/<stem>/<k>.exr and DIR/truth/cycles_truth.json with the samples and the
truth's noise: the relative RMS difference of two renders with different seeds (inside the
object), divided by sqrt(2).

    truth:
      envmaps: [../envmaps/a.hdr, ...]     # relative to the scene file
      rotations_deg: [0, 120, 240]
      samples: 256
      linear_scale: 1                      # radiance -> the capture's image units
"""
import json
import math
import os

import bpy

import common
import imageio


def relative_rms_difference(a, b):
    num = den = 0.0
    for q in range(len(a) // 4):
        if a[4 * q + 3] <= 0.5:
            continue
        for c in range(3):
            d = a[4 * q + c] - b[4 * q + c]
            num += d * d
            den += a[4 * q + c] * a[4 * q + c]
    return math.sqrt(num / den) if den > 0 else 0.0


def render(desc, out, linear_scale=None):
    t = desc["truth"]
    size = desc.get("size", [48, 48])
    samples = int(t.get("samples", 256))
    common.reset(size, samples, 1)
    common.camera(desc.get("ortho_width", 2.0))
    common.the_object()
    rotations = [float(r) for r in t.get("rotations_deg", [0, 120, 240])]
    record = {"renderer": "Blender %s Cycles" % bpy.app.version_string, "samples": samples,
              "size": size, "rotations_deg": rotations,
              "linear_scale": float(t.get("linear_scale", linear_scale or 1.0)),
              "linear_scale_meaning": "relit frame = linear_scale x truth radiance",
              "mask": "masks/object.png", "envmaps": []}
    if linear_scale is not None:
        record["linear_scale"] = linear_scale
    for e in t.get("envmaps", []):
        path = os.path.normpath(os.path.join(desc["_dir"], e))
        stem = os.path.splitext(os.path.basename(path))[0]
        frames = []
        for k, r in enumerate(rotations):
            common.set_world_envmap(path, math.radians(r))
            f = os.path.join("truth", stem, "%04d.exr" % k)
            common.render_exr(os.path.join(out, f))
            frames.append(f)
        record["envmaps"].append({"name": stem, "file": path, "frames": frames})
    if record["envmaps"]:
        # The truth's own noise: frame 0 of the first map again with another seed.
        first = record["envmaps"][0]
        bpy.context.scene.cycles.seed = 7
        common.set_world_envmap(first["file"], math.radians(rotations[0]))
        extra = os.path.join(out, "truth", "noise_check.exr")
        common.render_exr(extra)
        a = imageio.read_exr(os.path.join(out, first["frames"][0]))[2]
        b = imageio.read_exr(extra)[2]
        os.remove(extra)
        record["noise_relative_rms"] = relative_rms_difference(a, b) / math.sqrt(2.0)
        record["noise_meaning"] = ("relative RMS noise of one truth frame inside the object: "
                                   "two seeds' difference / sqrt(2), on %s" % first["name"])
    with open(os.path.join(out, "truth", "cycles_truth.json"), "w") as f:
        json.dump(record, f, indent=1)
