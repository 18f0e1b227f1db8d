#!/usr/bin/env bash
# Free-form light directions from a real chrome ball: Blender Cycles renders a tiny free-form
# capture (scripts/cycles, kind free_form: a lamp 8 deg wide moved to 16 places the ball can
# see, over the upper hemisphere and a little below, a mirror sphere of radius 0.28 beside the
# object, i.e. a 13 px ball in 96x96 pictures, 16-bit gamma 2.2, 8 samples) and the object alone under
# st_fagans_interior_256 (one rotation, 256 samples). `bench accuracy` runs pipelines/free_form
# (highlight_direction on the ball, point integration, `normalise: none`).
# Asserts: the directions found are within MEDIAN_DEG (3) of the true ones at the median and
# within MAX_DEG (12) for every light (measured 2.1 and 7.8; a mirrored ball axis or a y/z swap
# gives tens of degrees); the relit object is within 0.30 relative RMSE of the truth with the
# right brightness within 15% (measured 0.237 and 1.01; truth noise 0.027).
source "$(dirname "${BASH_SOURCE[0]}")/cycles_lib.inc"
cat > "$tmp/free_form.yaml" <<YAML
kind: free_form
size: [96, 96]
samples: 8
lights: 16
min_y: -0.2
truth:
  envmaps: [$src/captures/envmaps/st_fagans_interior_256.hdr]
  rotations_deg: [0]
  samples: 256
YAML
bench_accuracy free_form "$tmp/free_form.yaml" point
/usr/bin/python3 - "$tmp/a.json" <<'PY'
import json, math, sys
MEDIAN_DEG, MAX_DEG = 3.0, 12.0
m = json.load(open(sys.argv[1]))["modes"]["free_form"]
d = m["directions"]
print("free form vs Cycles: %d lights, direction error median %.2f mean %.2f max %.2f deg"
      % (d["count"], d["median_deg"], d["mean_deg"], d["max_deg"]))
assert d["count"] == 16, d
assert d["median_deg"] < MEDIAN_DEG and d["max_deg"] < MAX_DEG, d
r = [r for r in m["rows"] if r["method"] == "point"][0]
print("relit: %.4f (after scale %.4f), brightness %.3f, limit %.4f, truth noise %.4f"
      % (r["absolute"], r["scaled"], r["brightness"], r["limit"], m["truth_noise"]))
assert not r["error"], r
assert r["absolute"] < 0.30 and abs(r["brightness"] - 1.0) < 0.15, r
PY
