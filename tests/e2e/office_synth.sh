#!/usr/bin/env bash
# A synthetic office-room capture (relight-pipeline synth --kind office_room: nine conditions,
# Program-mode brackets, an orange tinted pair, overlapping windows, a dark room, two mask sets)
# relit by pipelines/office_room.yaml. The probes are taken as the synth's true lat-long maps
# (the capture is rewritten to latlong probes) so this test does not depend on the mirror-ball
# unwrap. Checks: the run completes, every relit frame is written, the auto mask-set choice and
# its measured reason are recorded, and the optimised weights are finite and never worse on
# the optimiser's objective than no optimisation.
set -euo pipefail
src="${RELIGHT_SOURCE_DIR:?}"
bin="${RELIGHT_BIN:?}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
if ! "$bin" synth --help > /dev/null 2>&1; then
  echo "skipped: this build has no synth verb"
  exit 0
fi
"$bin" synth --kind office_room --out "$tmp/cap" --probe-width 64 --ball-size 32 > "$tmp/synth.txt"
sed -E -i 's#probe: \{image: probes/([A-Za-z0-9_.-]+)_ball\.exr, circle: \[[^]]*\]\}#probe: {latlong: truth/probes/\1.exr}#' \
  "$tmp/cap/capture.yaml"
grep -q "latlong: truth" "$tmp/cap/capture.yaml"
"$bin" validate "$tmp/cap/capture.yaml"
cd "$src"
"$bin" run pipelines/office_room.yaml --capture "$tmp/cap/capture.yaml" --out "$tmp/out" \
  --cache "$tmp/cache" --set render.working_resolution=[64,32] --set render.rotations=4 \
  > "$tmp/run.txt" 2>&1 || { cat "$tmp/run.txt"; exit 1; }
tail -n 1 "$tmp/run.txt" | grep -Eq '^ran [0-9]+ of [0-9]+ nodes' || { cat "$tmp/run.txt"; exit 1; }
ls "$tmp/out/frames/tiny_sky/" | grep -c '\.exr$' | grep -qx 4
/usr/bin/python3 - "$tmp/out" <<'PY'
import json, math, sys, glob
out = sys.argv[1]
basis = json.load(open(out + "/basis/tiny_sky.json"))
assert basis["mask_set"] in ("low_freq", "high_freq"), basis
assert "brightest 1%" in basis["auto"]["reason"], basis
opt = json.load(open(out + "/optimise/tiny_sky.json"))
assert len(opt) == 4
for r in opt:
    assert all(math.isfinite(x) and x >= 0 for x in r["x"]), r
    # The default objective (irradiance) starts at x = 1 (no optimisation), never ends above.
    assert r["objective_name"] == "irradiance", r
    assert r["objective"] <= r["objective_at_start"], r
print("synth office: mask set", basis["mask_set"], "measure", round(basis["auto"]["measure"], 3))
PY
echo ok
