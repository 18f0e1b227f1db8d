#!/usr/bin/env bash
# Office-room pipeline at the extremes (issue 6, item 5), end to end on a small synthetic
# capture: an all-black env map and one whose only light is a single pixel of 1e6 (a sun),
# rotations of 0 and 360 degrees, with and without original-space and PCA optimisation.
# Every run must finish (the frames stage refuses NaN/Inf), its metrics against ground truth
# must be finite, 0 and 360 degrees must give the same frame, and a capture whose probes hold
# no light must fail with a clear message instead of writing black frames.
set -euo pipefail
src="${RELIGHT_SOURCE_DIR:?}"
bin="${RELIGHT_BIN:?}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
if ! "$bin" synth --help > /dev/null 2>&1; then
  echo "skipped: this build has no synth verb"
  exit 0
fi
"$bin" synth --kind office_room --size 40x30 --probe-width 64 --ball-size 48 --out "$tmp/cap" \
  > /dev/null
# Env maps as PFM (little-endian floats, bottom-up rows): all black, and one 1e6 pixel.
/usr/bin/python3 - "$tmp" <<'PY'
import struct, sys
w, h = 64, 32
def pfm(path, sun):
    px = [0.0] * (w * h * 3)
    if sun:
        i = (20 * w + 40) * 3  # row 20 from the bottom: above the horizon
        px[i:i + 3] = [1e6, 1e6, 1e6]
    with open(path, "wb") as f:
        f.write(b"PF\n%d %d\n-1.0\n" % (w, h))
        f.write(struct.pack("<%df" % len(px), *px))
pfm(sys.argv[1] + "/black.pfm", False)
pfm(sys.argv[1] + "/sun.pfm", True)
PY
cd "$src"
run() {  # NAME ENV [--set ...]
  local name="$1" env="$2"; shift 2
  "$bin" run pipelines/office_room.yaml --capture "$tmp/cap/capture.yaml" --out "$tmp/$name" \
    --cache "$tmp/cache" --set "render.envmaps=[$env]" --set 'render.rotations=[0, 360]' \
    --set render.working_resolution=[64,32] --set outputs.video=no --set outputs.png=false \
    --set outputs.contact_sheet=false "$@" > "$tmp/$name.txt" 2>&1 ||
    { cat "$tmp/$name.txt"; echo "FAILED: $name"; exit 1; }
}
run black "$tmp/black.pfm"
run sun "$tmp/sun.pfm"
run sun_pca "$tmp/sun.pfm" --set stages.optimise.space=pca
run sun_voronoi "$tmp/sun.pfm" --set stages.find_lights.method=energy
/usr/bin/python3 - "$tmp" <<'PY'
import json, math, sys
t = sys.argv[1]
for name in ("black", "sun", "sun_pca", "sun_voronoi"):
    m = json.load(open(f"{t}/{name}/metrics.json"))
    frames = m["frames"]
    assert len(frames) == 2, (name, frames)
    for f in frames:
        for k in ("relative_rmse", "rmse", "psnr_db"):
            assert math.isfinite(f[k]), (name, f)
    # 0 and 360 degrees relight the same frame.
    a, b = frames[0]["relative_rmse"], frames[1]["relative_rmse"]
    assert abs(a - b) <= 1e-6 + 1e-4 * abs(a), (name, a, b)
    print(f"{name}: relative RMSE {a:.4g} at 0 and {b:.4g} at 360 degrees")
# The black map relights to black and its truth is black: no error, no NaN.
assert json.load(open(f"{t}/black/metrics.json"))["summary"]["mean_relative_rmse"] == 0.0
PY
# Probes without light: a clear error, not black frames.
sed -E -i 's#probe: \{image: probes/([A-Za-z0-9_.-]+)_ball\.exr, circle: \[[^]]*\]\}#probe: {latlong: dark_probe.pfm}#' \
  "$tmp/cap/capture.yaml"
/usr/bin/python3 - "$tmp/cap/dark_probe.pfm" <<'PY'
import struct, sys
w, h = 64, 32
with open(sys.argv[1], "wb") as f:
    f.write(b"PF\n%d %d\n-1.0\n" % (w, h))
    f.write(struct.pack("<%df" % (w * h * 3), *([0.0] * (w * h * 3))))
PY
if "$bin" run pipelines/office_room.yaml --capture "$tmp/cap/capture.yaml" --out "$tmp/dark" \
  --cache "$tmp/cache" --set render.working_resolution=[64,32] > "$tmp/dark.txt" 2>&1; then
  cat "$tmp/dark.txt"; echo "FAILED: black probes were relit"; exit 1
fi
grep -q "cannot be relit" "$tmp/dark.txt" || { cat "$tmp/dark.txt"; exit 1; }
echo ok
