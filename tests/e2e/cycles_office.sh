#!/usr/bin/env bash
# The office-room pipeline against an independent truth: Blender Cycles renders a tiny office
# room (scripts/cycles, kind office: two windows with their half-open variants, an orange
# ceiling lamp, a torch, a door gap lit in every condition, bouncing walls; per condition 3
# sRGB 8-bit brackets of the object at 24x24 and 5 sRGB 16-bit brackets of a real chrome ball
# at 32 px, 8 samples, noise; masks drawn on the unwrapped probe) and the object alone in a
# world lit by each of the three bundled env maps (one rotation, 256 samples). `bench accuracy`
# runs the default pipeline (masks + original-space optimisation) and the masks without
# optimisation, both radiometric (`normalise: none`).
# Asserts: the optimisation beats no optimisation in relative RMSE (absolute, brightness
# included) on at least 2 of the 3 maps, by at least 20% on each of them; after the best
# global scale, the default is within 1.6x of the basis's NNLS limit on every map; and its
# frames carry the truth's energy (sum of the frame / sum of the truth inside the mask) within
# 1.35x either way on every map. Measured with probes merged in scene radiance units (issue 14,
# session 8): 18%, 55%, 79% lower; 1.37x, 1.56x, 1.05x the limit; energy 1.09, 1.09, 1.10. With the
# probes merged in the reference picture's units (before), the energy was about 1 / (the
# reference's first shutter) too high: brightness 2.25, 4.07, 4.00 (40%, 63%, 67% lower; 1.39x,
# 1.26x, 1.08x the limit, normals sphere). Measured before the
# office-room fixes of issue 14: here 48.3 -> 4.96, 219 -> 4.81, 12.2 -> 3.09 (75-98% lower;
# the 32 px ball makes the unoptimised probe-unit weights blow up); on the 96x96 bench scene
# 4.00 -> 2.28, 8.43 -> 3.70, 5.05 -> 2.87 (43-56% lower). Every number must be finite; the
# truth's noise is printed (0.012 here).
source "$(dirname "${BASH_SOURCE[0]}")/cycles_lib.inc"
e="$src/captures/envmaps"
cat > "$tmp/office.yaml" <<YAML
kind: office
size: [24, 24]
samples: 8
probe_size: 32
mask_width: 64
truth:
  envmaps: [$e/rooitou_park_256.hdr, $e/st_fagans_interior_256.hdr, $e/studio_small_03_256.hdr]
  rotations_deg: [0]
  samples: 256
YAML
bench_accuracy office "$tmp/office.yaml" masks masks_original
/usr/bin/python3 - "$tmp/a.json" <<'PY'
import json, math, sys
m = json.load(open(sys.argv[1]))["modes"]["office"]
rows = {(r["method"], r["env"]): r for r in m["rows"]}
envs = sorted({r["env"] for r in m["rows"]})
assert len(envs) == 3, envs
better = 0
worst_ratio = 0.0
for e in envs:
    a, b = rows[("masks", e)], rows[("masks_original", e)]
    for r in (a, b):
        assert not r["error"], r
        assert all(math.isfinite(r[k]) for k in ("absolute", "scaled", "brightness", "limit")), r
    gain = 1.0 - b["absolute"] / a["absolute"]
    print("office vs Cycles, %s: masks %.3f -> optimised %.3f (%.0f%% lower), brightness %.2f -> %.2f, energy %.3f, limit %.3f, optimised after the best scale %.3f (%.2fx the limit)"
          % (e, a["absolute"], b["absolute"], 100 * gain, a["brightness"], b["brightness"], b["mean_ratio"], b["limit"], b["scaled"], b["scaled"] / b["limit"]))
    better += gain >= 0.20
    worst_ratio = max(worst_ratio, b["scaled"] / b["limit"])
    assert 1 / 1.35 <= b["mean_ratio"] <= 1.35, "%s: the default's frames hold %.2fx the truth's energy" % (e, b["mean_ratio"])
print("truth noise %.4f" % m["truth_noise"])
assert better >= 2, "the optimisation is not 20% better than none on 2 of 3 env maps"
assert worst_ratio <= 1.6, "the default is %.2fx its basis's limit after the best scale (> 1.6x)" % worst_ratio
PY
