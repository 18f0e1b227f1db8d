#!/usr/bin/env bash
# Ground-truth evaluation of the light-stage pipeline on synthetic captures: a capture with
# ground_truth gets truth/<env> (the analytic scene rendered by synth::TruthRenderer, scaled
# into the relit frames' units) and evaluate/truth/<env>, published as metrics.json.
# Asserts: finite per-frame relative RMSE and PSNR; with 128 lights the relit frames are
# within 5% of truth (measured 1.3% at 64x64 on tiny_sky: point integration of a smooth env
# over 128 Voronoi cells of a diffuse-ish scene; 5% leaves room for other scenes' seeds while
# a wrong scale, rotation sign or normalisation gives tens of percent); the same holds under
# max_channel_sum (truth divided by the same per-frame factor as the relit frames); and 256
# lights give a lower error than 32 (the integration converges).
set -euo pipefail
src="${RELIGHT_SOURCE_DIR:?}"
bin="${RELIGHT_BIN:?}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cd "$src"
fail() { echo "FAIL: $*" >&2; exit 1; }

run() {  # capture, out, extra args...
  local cap="$1" out="$2"
  shift 2
  "$bin" run pipelines/light_stage.yaml --capture "$cap/capture.yaml" --out "$out" \
    --cache "$tmp/cache" --set render.rotations=4 "$@" > "$tmp/log.txt" 2>&1 ||
    { cat "$tmp/log.txt"; fail "run $cap $*"; }
}
check() {  # metrics.json, tolerance -> prints the mean relative RMSE
  /usr/bin/python3 - "$1" "$2" <<'PY'
import json, math, sys
m = json.load(open(sys.argv[1]))
assert m["mode"] == "truth", m
assert len(m["frames"]) == 4, m["frames"]
for f in m["frames"]:
    assert math.isfinite(f["relative_rmse"]) and math.isfinite(f["psnr_db"]), f
    assert 0 < f["relative_rmse"] < float(sys.argv[2]), f
    assert 10 < f["psnr_db"] < 200, f
s = m["summary"]
assert s["count"] == 4 and math.isfinite(s["mean_psnr_db"]), s
print(s["mean_relative_rmse"])
PY
}

"$bin" synth --kind light_stage --lights 128 --size 64x64 --out "$tmp/c128" > /dev/null
run "$tmp/c128" "$tmp/o128" --set render.normalise=none
grep -q " truth/tiny_sky " "$tmp/log.txt" || fail "no truth node ran: $(cat "$tmp/log.txt")"
[ -s "$tmp/o128/metrics.json" ] || fail "no metrics.json in --out"
e128=$(check "$tmp/o128/metrics.json" 0.05) || fail "128 lights, normalise none"
echo "128 lights, normalise none: mean relative RMSE $e128"
run "$tmp/c128" "$tmp/o128n"
e128n=$(check "$tmp/o128n/metrics.json" 0.05) || fail "128 lights, max_channel_sum"
echo "128 lights, max_channel_sum: mean relative RMSE $e128n"

"$bin" synth --kind light_stage --lights 32 --size 64x64 --out "$tmp/c32" > /dev/null
"$bin" synth --kind light_stage --lights 256 --size 64x64 --out "$tmp/c256" > /dev/null
run "$tmp/c32" "$tmp/o32" --set render.normalise=none
run "$tmp/c256" "$tmp/o256" --set render.normalise=none
e32=$(check "$tmp/o32/metrics.json" 1.0) || fail "32 lights"
e256=$(check "$tmp/o256/metrics.json" 0.05) || fail "256 lights"
echo "32 lights: $e32, 256 lights: $e256"
/usr/bin/python3 -c "import sys; sys.exit(0 if float('$e256') < float('$e32') else 1)" ||
  fail "256 lights ($e256) should be closer to truth than 32 ($e32)"

# A capture without ground_truth plans no truth node.
sed -i '/^ground_truth:/,/^  scene:/d' "$tmp/c32/capture.yaml"
run "$tmp/c32" "$tmp/o32b" --set render.normalise=none
! grep -q " truth/" "$tmp/log.txt" || fail "truth ran without ground_truth"
[ ! -e "$tmp/o32b/metrics.json" ] || fail "metrics.json without ground_truth"
echo "ok"
