"""Renders a reference scene with Blender Cycles (the project's independent truth).

    blender -b --factory-startup --python scripts/cycles/render.py -- --scene S.yaml --out DIR
        [--samples N] [--truth-samples N] [--size WxH] [--truth-only | --capture-only]

The scene description (YAML or JSON) has `kind:` mapping | light_stage | free_form | office
(see scripts/cycles/README.md and the scene_*.py module of each kind). Every kind but mapping
writes DIR/capture.yaml (a capture manifest `relight-pipeline validate` accepts), its images,
and DIR/truth/: the object alone under each listed env map at each rotation, with
DIR/truth/cycles_truth.json (files, rotations, samples, measured noise, linear_scale).
"""
import argparse
import json
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))


def load_description(path):
    text = open(path, encoding="utf-8").read()
    if path.endswith(".json"):
        return json.loads(text)
    import yaml
    return yaml.safe_load(text)


def main(argv):
    ap = argparse.ArgumentParser(prog="render.py")
    ap.add_argument("--scene", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--samples", type=int)
    ap.add_argument("--truth-samples", type=int)
    ap.add_argument("--size")
    ap.add_argument("--truth-only", action="store_true",
                    help="re-render only DIR/truth (the capture in DIR is kept)")
    ap.add_argument("--capture-only", action="store_true",
                    help="render only the capture (no DIR/truth/cycles_truth.json frames)")
    a = ap.parse_args(argv)
    desc = load_description(a.scene)
    desc["_dir"] = os.path.dirname(os.path.abspath(a.scene))
    if a.samples:
        desc["samples"] = a.samples
    if a.truth_samples:
        desc.setdefault("truth", {})["samples"] = a.truth_samples
    if a.size:
        w, h = a.size.lower().split("x")
        desc["size"] = [int(w), int(h)]
    kind = desc.get("kind")
    t0 = time.time()
    if kind == "mapping":
        import scene_mapping as m
    elif kind == "light_stage":
        import scene_light_stage as m
    elif kind == "free_form":
        import scene_free_form as m
    elif kind == "office":
        import scene_office as m
    else:
        sys.stderr.write("%s: kind: expected mapping, light_stage, free_form or office, found %r\n"
                         % (a.scene, kind))
        return 1
    os.makedirs(a.out, exist_ok=True)
    if a.truth_only:
        old = json.load(open(os.path.join(a.out, "truth", "cycles_truth.json")))
        desc.setdefault("truth", {}).setdefault("linear_scale", old["linear_scale"])
    else:
        m.render(desc, os.path.abspath(a.out))
    if kind != "mapping" and desc.get("truth") and not a.capture_only:
        import truth
        truth.render(desc, os.path.abspath(a.out))
    print("cycles: %s scene rendered into %s in %.1f s" % (kind, a.out, time.time() - t0))
    return 0


if __name__ == "__main__":
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    code = main(argv)
    sys.stdout.flush()
    os._exit(code)
