"""One vocabulary of ranges (issue 17): for every field of the capture schema and of the pipeline
schema's render section with a numeric range (minimum/maximum/exclusive...), a value just
inside and one just outside each bound are written into a real manifest, and `validate` and
`run` (or, for rotations, the planner `run` uses) must agree: both accept or both refuse, the
outside value is refused by both, and an inside value is never refused for its range. The list
of fields is read from the schemas, so a new ranged field without an entry below fails.
(Stage params, $defs/<kind>_params, are walked by the stage-param declaration tests.)

Usage: hostile_ranges.py RELIGHT_BIN SOURCE_DIR. Exit 0 pass, 1 fail."""
import copy
import json
import os
import shutil
import subprocess
import sys
import tempfile

import yaml

binary, source = sys.argv[1], sys.argv[2]
tmp = tempfile.mkdtemp()
failures = []


def ranged(node, path, out):
    if isinstance(node, dict):
        r = {k: node[k] for k in ("minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum")
             if k in node}
        if r:
            out[path] = (node.get("type"), r)
        for k, v in node.items():
            ranged(v, f"{path}/{k}", out)
    elif isinstance(node, list):
        for i, v in enumerate(node):
            ranged(v, f"{path}/{i}", out)


def probes(kind, r):
    """(value, inside) pairs just inside and just outside each bound."""
    out = []
    integer = kind == "integer"
    for key, b in r.items():
        step = 1 if integer else max(abs(b), 1.0) * 1e-6
        low = key in ("minimum", "exclusiveMinimum")
        exclusive = key.startswith("exclusive")
        edge_in = (b + step if low else b - step) if exclusive else b
        edge_out = b if exclusive else (b - step if low else b + step)
        out += [(edge_in, True), (edge_out, False)]
    return out


# Where each ranged schema field sits in a real manifest: (manifest, path of keys/indices).
# "office" is captures/sample/capture.yaml, "stage" a synthetic light-stage capture, "render"
# a --set on pipelines/sample.yaml (rotations: planned only, 100000 frames would take minutes).
FIELDS = {
    "capture:/$defs/shutter/oneOf/0": ("office", ["conditions", 0, "brackets", 0, "shutter"]),
    "capture:/$defs/stops/oneOf/0": ("office", ["conditions", 2, "brackets", 0, "stops"]),
    "capture:/$defs/aperture/oneOf/0": ("office", ["conditions", 0, "aperture"]),
    "capture:/$defs/rect/prefixItems/0": ("office", ["colour_patches", 0, "rect", 0]),
    "capture:/$defs/rect/prefixItems/1": ("office", ["colour_patches", 0, "rect", 1]),
    "capture:/$defs/rect/prefixItems/2": ("office", ["colour_patches", 0, "rect", 2]),
    "capture:/$defs/rect/prefixItems/3": ("office", ["colour_patches", 0, "rect", 3]),
    "capture:/$defs/camera/properties/gamma": ("office", ["camera", "gamma"]),
    "capture:/$defs/camera/properties/smoothness": ("calibrate", ["camera", "smoothness"]),
    "capture:/$defs/camera/properties/fov_deg": ("office", ["camera", "fov_deg"]),
    "capture:/$defs/camera/properties/focal_mm": ("lens", ["camera", "focal_mm"]),
    "capture:/$defs/camera/properties/sensor_mm": ("lens", ["camera", "sensor_mm"]),
    "capture:/$defs/invalid_pixels/properties/color/items": ("office", ["invalid_pixels", "color", 0]),
    "capture:/$defs/probe/properties/circle/prefixItems/0": ("office", ["conditions", 0, "probe", "circle", 0]),
    "capture:/$defs/probe/properties/circle/prefixItems/1": ("office", ["conditions", 0, "probe", "circle", 1]),
    "capture:/$defs/probe/properties/circle/prefixItems/2": ("office", ["conditions", 0, "probe", "circle", 2]),
    "capture:/$defs/light_selection/properties/theta": ("office", ["conditions", 2, "lights", 0, "theta"]),
    "capture:/$defs/light_selection/properties/phi": ("office", ["conditions", 2, "lights", 0, "phi"]),
    "capture:/$defs/light_selection/properties/pixel/items": ("pixel", ["conditions", 2, "lights", 0, "pixel", 0]),
    "capture:/$defs/light_selection/properties/ball_pixel/items": ("ball_pixel", ["conditions", 2, "lights", 0, "ball_pixel", 0]),
    "capture:/$defs/condition/properties/iso": ("office", ["conditions", 0, "iso"]),
    "capture:/$defs/light_stage/properties/count": ("stage", ["light_stage", "count"]),
    "capture:/$defs/light_stage/properties/start": ("stage", ["light_stage", "start"]),
    "capture:/$defs/light_stage/properties/gamma": ("stage", ["light_stage", "gamma"]),
    "capture:/$defs/near_geometry/properties/view_width": ("near", ["light_stage", "geometry", "view_width"]),
    "capture:/$defs/near_geometry/properties/centre/items": ("near", ["light_stage", "geometry", "centre", 0]),
    "capture:/$defs/near_geometry/properties/plane/properties/point/items": ("near", ["light_stage", "geometry", "plane", "point", 2]),
    "capture:/$defs/near_geometry/properties/plane/properties/normal/items": ("near", ["light_stage", "geometry", "plane", "normal", 2]),
    "capture:/$defs/near_geometry/properties/box/properties/min/items": ("near_box", ["light_stage", "geometry", "box", "min", 0]),
    "capture:/$defs/near_geometry/properties/box/properties/max/items": ("near_box", ["light_stage", "geometry", "box", "max", 2]),
    "capture:/$defs/light_selection/properties/position/items": ("torch", ["conditions", 1, "lights", 0, "position", 1]),
    "capture:/$defs/camera/properties/white_balance/oneOf/1/items": ("wb", ["camera", "white_balance", 0]),
    "pipeline:/$defs/render/properties/working_resolution/prefixItems/0": ("render", "working_resolution.0"),
    "pipeline:/$defs/render/properties/working_resolution/prefixItems/1": ("render", "working_resolution.1"),
    "pipeline:/$defs/render/properties/rotations/oneOf/0": ("render", "rotations"),
    "pipeline:/$defs/render/properties/rotations/oneOf/1/items": ("render", "rotations.0"),
    "pipeline:/$defs/render/properties/exposure_stops": ("render", "exposure_stops"),
    "pipeline:/$defs/render/properties/image_scale": ("render", "image_scale"),
}

schemas = {k: json.load(open(os.path.join(source, "schemas", f"{k}.schema.json")))
           for k in ("capture", "pipeline")}
found = {}
for kind, schema in schemas.items():
    r = {}
    ranged(schema, "", r)
    for path, v in r.items():
        if kind == "pipeline" and path.startswith("/$defs/") and path.split("/")[2].endswith("_params"):
            continue  # stage params: the declaration tests walk them
        found[f"{kind}:{path}"] = v
for key in sorted(set(found) - set(FIELDS)):
    failures.append(f"{key}: a ranged schema field with no entry in FIELDS (add one)")

# The manifests the values are written into.
office_dir = os.path.join(tmp, "office")
shutil.copytree(os.path.join(source, "captures", "sample"), office_dir)
office = yaml.safe_load(open(os.path.join(office_dir, "capture.yaml")))
stage_dir = os.path.join(tmp, "stage")
subprocess.run([binary, "synth", "--kind", "light_stage", "--lights", "6", "--size", "16x12",
                "--out", stage_dir], check=True, capture_output=True)
stage = yaml.safe_load(open(os.path.join(stage_dir, "capture.yaml")))
stage.pop("ground_truth", None)
bases = {"office": (office_dir, office), "stage": (stage_dir, stage)}
# Near lights (positions + geometry, issue 18): a synthetic near-light stage with every
# geometry field written out.
near_dir = os.path.join(tmp, "near")
subprocess.run([binary, "synth", "--kind", "light_stage", "--lights", "6", "--size", "16x12",
                "--light-distance", "4", "--out", near_dir], check=True, capture_output=True)
near = yaml.safe_load(open(os.path.join(near_dir, "capture.yaml")))
near.pop("ground_truth", None)
geometry = near["light_stage"]["geometry"]
geometry.setdefault("centre", [0.0, 0.0])
geometry.setdefault("plane", {})
geometry["plane"].setdefault("point", [0.0, 0.0, 0.0])
geometry["plane"].setdefault("normal", [0.0, 0.0, 1.0])
bases["near"] = (near_dir, near)
near_box = copy.deepcopy(near)
del near_box["light_stage"]["geometry"]["plane"]
near_box["light_stage"]["geometry"]["box"] = {"min": [-1.0, -1.0, -0.5], "max": [1.0, 1.0, 0.5]}
bases["near_box"] = (near_dir, near_box)
# A free-form torch given by position (issue 18): every condition's light, with the geometry.
torch_dir = os.path.join(tmp, "torch")
subprocess.run([binary, "synth", "--kind", "free_form", "--conditions", "6", "--scene",
                os.path.join(source, "captures", "scenes", "disk.yaml"),
                "--light-distance", "4", "--out", torch_dir], check=True, capture_output=True)
torch = yaml.safe_load(open(os.path.join(torch_dir, "capture.yaml")))
torch.pop("ground_truth", None)
bases["torch"] = (torch_dir, torch)
calibrate = copy.deepcopy(office)
calibrate["camera"] = {"response": "calibrate", "smoothness": 50}
pixel = copy.deepcopy(office)
pixel["conditions"][2]["lights"] = [{"pixel": [4, 2]}]
ball_pixel = copy.deepcopy(office)
ball_pixel["conditions"][2]["lights"] = [{"ball_pixel": [4, 2]}]
# camera.white_balance is for RAW brackets only: the sample (PNG brackets) refuses it in
# validate and run alike, whatever the multipliers.
wb = copy.deepcopy(office)
wb["camera"] = dict(wb.get("camera", {"response": "srgb"}), white_balance=[1.0, 1.0, 1.0])
lens = copy.deepcopy(office)
lens["camera"] = dict(lens.get("camera", {"response": "srgb"}), focal_mm=50, sensor_mm=36)
bases.update({"calibrate": (office_dir, calibrate), "pixel": (office_dir, pixel),
              "ball_pixel": (office_dir, ball_pixel), "lens": (office_dir, lens),
              "wb": (office_dir, wb)})
office["invalid_pixels"] = {"color": [0, 0, 255]}

pipelines = {"office": "pipelines/sample.yaml", "stage": "pipelines/light_stage.yaml",
             "torch": "pipelines/free_form.yaml"}
small = ["--set", "outputs.video=false", "--no-report"]
stage_small = ["--set", "render.rotations=2", "--set", "render.working_resolution=[32,16]",
               "--set", f"render.envmaps=[{source}/pipelines/envmaps/tiny_sky.hdr]"]


def text(v):
    return repr(v) if isinstance(v, float) else str(v)


def run(args):
    p = subprocess.run(args, capture_output=True, text=True, cwd=source, timeout=300)
    return p.returncode, p.stdout + p.stderr


counter = 0
verdicts = {"accepted": 0, "refused": 0}
inside_accepted = 0
for key, (where, field) in sorted(FIELDS.items()):
    if key not in found:
        failures.append(f"{key}: in FIELDS but the schema has no range there")
        continue
    kind, r = found[key]
    for value, inside in probes(kind, r):
        counter += 1
        label = f"{key} = {text(value)} ({'inside' if inside else 'outside'})"
        if where == "render":
            sets = ["--set", f"render.{field}={text(value)}"]
            if field.startswith("working_resolution"):
                w, h = (value, max(1, int(value) // 2)) if field.endswith("0") else (2 * value, value)
                sets = ["--set", f"render.working_resolution=[{text(w)},{text(h)}]"]
            if field.startswith("rotations."):
                sets = ["--set", f"render.rotations=[{text(value)}]"]
            v_rc, v_err = run([binary, "validate", "pipelines/sample.yaml"] + sets)
            verb = "status" if field == "rotations" else "run"
            r_args = [binary, verb, "pipelines/sample.yaml", "--capture",
                      os.path.join(office_dir, "capture.yaml"), "--cache", os.path.join(tmp, "cache")]
            if verb == "run":
                r_args += ["--out", os.path.join(tmp, "out")] + small
            r_rc, r_err = run(r_args + sets)
        else:
            folder, base = bases[where]
            doc = copy.deepcopy(base)
            node = doc
            for k in field[:-1]:
                node = node[k]
            node[field[-1]] = value
            path = os.path.join(folder, f"probe_{counter}.yaml")
            with open(path, "w") as f:
                f.write("# yaml-language-server: $schema=x\n" + yaml.safe_dump(doc, sort_keys=False))
            v_rc, v_err = run([binary, "validate", path])
            stage_like = where in ("stage", "near", "near_box", "torch")
            pl = pipelines["torch" if where == "torch" else "stage" if stage_like else "office"]
            extra = stage_small if stage_like else []
            r_rc, r_err = run([binary, "run", pl, "--capture", path, "--cache",
                               os.path.join(tmp, "cache"), "--out", os.path.join(tmp, "out")]
                              + small + extra)
            os.remove(path)
        if v_rc not in (0, 1) or r_rc not in (0, 1):
            failures.append(f"{label}: validate exit {v_rc}, run exit {r_rc} (a crash?): "
                            f"{(v_err + r_err).strip()[-300:]}")
        elif v_rc != r_rc:
            failures.append(f"{label}: validate exit {v_rc} but run exit {r_rc}: "
                            f"{(v_err if v_rc else r_err).strip()[-400:]}")
        elif not inside and v_rc == 0:
            failures.append(f"{label}: accepted by validate and run")
        else:
            verdicts["accepted" if v_rc == 0 else "refused"] += 1
            if inside and v_rc == 0:
                inside_accepted += 1

print(f"{counter} values of {len(FIELDS)} ranged fields tried in validate and run: "
      f"{verdicts['accepted']} accepted and {verdicts['refused']} refused by both")
# Most values just inside a bound are usable (some are refused by a check of meaning, e.g. a
# patch outside the image, by both alike): a walk that refused everything would prove nothing.
if inside_accepted < counter // 4:
    failures.append(f"only {inside_accepted} of the {counter // 2} inside values were accepted")
for f in failures:
    print("FAIL:", f)
shutil.rmtree(tmp, ignore_errors=True)
sys.exit(1 if failures else 0)
