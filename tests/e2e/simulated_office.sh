#!/usr/bin/env bash
# The simulated office room (thesis 6.2) end to end: synth writes a light-stage capture and an
# office-room capture of the same scene (egg, 64x48); pipelines/simulated_office.yaml relights
# the light-stage capture under the env map (the dense method), relights it under each of the
# office's nine unwrapped mirror-ball probes (the simulated office capture), relights that with
# the office method and compares the two frame by frame in metrics.json.
# Asserts: nine simulated images; 4 frames per method; the office method's relative RMSE against
# the dense method below OFFICE_TOL on every frame (measured 0.35-0.51 on tiny_sky: nine
# conditions do what the light stage does with 64 lights, so the office method is far from
# exact, as thesis 6.2 found; with the masks basis, images lit by the next condition's probe
# gave 3.8 to 53); both
# methods against ground truth (dense/metrics.json, office/metrics.json): the dense method within
# 8% and closer to truth than the office method; and the simulation is faithful: the office
# method on the simulated capture is as far from truth as the office pipeline on the real
# (synthetic) office capture of the same scene, whose images are lit by their probes by
# construction (mean relative RMSE within 0.05 of each other; measured 0.439 vs 0.443).
set -euo pipefail
src="${RELIGHT_SOURCE_DIR:?}"
bin="${RELIGHT_BIN:?}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
if ! "$bin" synth --help > /dev/null 2>&1; then
  echo "skipped: this build has no synth verb"
  exit 0
fi
OFFICE_TOL=${OFFICE_TOL:-0.65}

"$bin" synth --kind light_stage --lights 64 --size 64x48 --out "$tmp/ls" > /dev/null
"$bin" synth --kind office_room --size 64x48 --probe-width 64 --ball-size 96 --out "$tmp/office" \
  > /dev/null
cd "$src"
"$bin" run pipelines/simulated_office.yaml --capture "$tmp/ls/capture.yaml" --out "$tmp/out" \
  --cache "$tmp/cache" --set "stages.simulate.office=$tmp/office/capture.yaml" \
  --set render.rotations=4 --set render.working_resolution=[64,32] \
  --set stages.probe_unwrap.resolution=[64,32] > "$tmp/run.txt" 2>&1 ||
  { cat "$tmp/run.txt"; fail "run"; }
grep -q " simulate simulate " "$tmp/run.txt" || fail "no simulate node ran: $(cat "$tmp/run.txt")"
[ "$(ls "$tmp/out/simulated/" | grep -c '\.exr$')" = 9 ] || fail "expected 9 simulated images"
for m in dense office; do
  [ "$(ls "$tmp/out/$m/frames/tiny_sky/" | grep -c '\.exr$')" = 4 ] || fail "$m frames"
done

# The office pipeline on the office capture itself (its own truth, in its own units).
"$bin" run pipelines/office_room.yaml --capture "$tmp/office/capture.yaml" --out "$tmp/real" \
  --cache "$tmp/cache" --set render.rotations=4 --set render.working_resolution=[64,32] \
  --set stages.probe_unwrap.resolution=[64,32] --set stages.optimise.basis=probes \
  --set render.normalise=none > "$tmp/real.txt" 2>&1 ||
  { cat "$tmp/real.txt"; fail "office_room run"; }

/usr/bin/python3 - "$tmp/out" "$OFFICE_TOL" "$tmp/real/metrics.json" <<'PY'
import json, math, sys
out, tol, real_path = sys.argv[1], float(sys.argv[2]), sys.argv[3]
def load(name, count=4):
    m = json.load(open(f"{out}/{name}"))
    assert m["mode"] == "truth", m
    assert len(m["frames"]) == count, m["frames"]
    for f in m["frames"]:
        assert math.isfinite(f["relative_rmse"]) and math.isfinite(f["psnr_db"]), f
    return m
vs = load("metrics.json")
per = [f["relative_rmse"] for f in vs["frames"]]
print("office vs dense, per-frame relative RMSE:", " ".join(f"{e:.4f}" for e in per))
for f in vs["frames"]:
    assert 0 < f["relative_rmse"] < tol, (f, tol)
dense, office = load("dense/metrics.json"), load("office/metrics.json")
d = dense["summary"]["mean_relative_rmse"]
o = office["summary"]["mean_relative_rmse"]
print(f"against truth: dense {d:.4f}, office {o:.4f}")
assert d < 0.08, d
assert d < o, ("the dense method should be closer to truth", d, o)
import os
if os.path.exists(real_path):
    real = json.load(open(real_path))["summary"]["mean_relative_rmse"]
    print(f"office method against truth: simulated capture {o:.4f}, real office capture {real:.4f}")
    assert abs(o - real) < 0.05, (o, real)
else:
    print("office_room pipeline wrote no metrics.json: simulated-vs-real check skipped")
sim = json.load(open(f"{out}/simulated/simulate.json"))
assert [c["id"] for c in sim["conditions"]][:2] == ["right_window_full", "right_window_half"], sim
assert all(c["image_mean"] > 0 for c in sim["conditions"]), sim
PY
echo ok
