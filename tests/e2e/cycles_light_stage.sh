#!/usr/bin/env bash
# The light-stage pipeline against an independent truth: Blender Cycles renders a tiny
# light-stage scene (scripts/cycles: 48 sun lamps of irradiance 1 on the glossy sphere with a
# red sphere that shadows and bounces light onto it, 32x32, 8 samples) and the same object in a
# world lit by st_fagans_interior_256 at 0, 120 and 240 deg (1024 samples). `bench accuracy`
# runs pipelines/light_stage's point integration (`normalise: none`, intensities divided) and
# scores the relit frames inside the object mask. Asserts: the truth's noise (measured 0.012
# relative RMS; 0.028 at 256 samples) is under a tenth of the tolerance; point integration is
# within TOL_ABS = 0.20 relative RMSE of the truth, pooled over the 3 rotations (measured 0.133,
# the 48-light basis's own NNLS limit being 0.071) with the right brightness (within 10%,
# measured 1.04: a lost 1/pi or a wrong unit is a factor of 3 or more; the rotation sense is
# pinned by cycles_mapping.sh); the limit is below the method's error. The fitted radial
# basis (issue 18, `basis: {kind: rbf}`) meets the same two bounds (measured 0.128, 1.02).
source "$(dirname "${BASH_SOURCE[0]}")/cycles_lib.inc"
cat > "$tmp/light_stage.yaml" <<YAML
kind: light_stage
size: [32, 32]
samples: 8
lights: 48
truth:
  envmaps: [$src/captures/envmaps/st_fagans_interior_256.hdr]
  rotations_deg: [0, 120, 240]
  samples: 1024
YAML
bench_accuracy light_stage "$tmp/light_stage.yaml" point rbf
/usr/bin/python3 - "$tmp/a.json" <<'PY'
import json, sys
TOL_ABS = 0.20
m = json.load(open(sys.argv[1]))["modes"]["light_stage"]
rows = [r for r in m["rows"] if r["method"] == "point"]
assert len(rows) == 1 and not rows[0]["error"], rows
r = rows[0]
print("light stage vs Cycles: truth noise %.4f, point %.4f (after scale %.4f), brightness %.3f, limit %.4f"
      % (m["truth_noise"], r["absolute"], r["scaled"], r["brightness"], r["limit"]))
assert m["truth_noise"] < TOL_ABS / 10, m["truth_noise"]
assert r["absolute"] < TOL_ABS, r
assert abs(r["brightness"] - 1.0) < 0.10, r
assert r["limit"] <= r["absolute"] + 1e-9, r
# The fitted radial basis (issue 18) against the same truth: as close and as bright.
f = [x for x in m["rows"] if x["method"] == "rbf"]
assert len(f) == 1 and not f[0]["error"], f
f = f[0]
print("rbf %.4f (after scale %.4f), brightness %.3f" % (f["absolute"], f["scaled"], f["brightness"]))
assert f["absolute"] < TOL_ABS, f
assert abs(f["brightness"] - 1.0) < 0.10, f
PY
