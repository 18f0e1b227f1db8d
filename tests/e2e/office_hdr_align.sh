#!/usr/bin/env bash
# HDR front end end to end through the office-room pipeline, on the synthetic office capture
# with its reference condition's brackets moved: bracket 0 shifted by (+3, -2) pixels and
# bracket 2 by (-4, +3) (ffmpeg pad + crop), and a dark patch drawn in bracket 2 only (a
# person walking through). The capture asks for `camera.response: calibrate` (one response for
# the whole capture), `align: mtb` and `deghost: true`. Checks: one response node, read by
# every hdr_merge node, with its solver and reason; the recovered shifts are the negated
# content shifts; a ghosted fraction above zero where the patch was; report.html shows it.
set -euo pipefail
src="${RELIGHT_SOURCE_DIR:?}"
bin="${RELIGHT_BIN:?}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
if ! "$bin" synth --help > /dev/null 2>&1 || ! command -v ffmpeg > /dev/null; then
  echo "skipped: needs the synth verb and ffmpeg"
  exit 0
fi
"$bin" synth --kind office_room --out "$tmp/cap" --probe-width 64 --ball-size 32 > "$tmp/synth.txt"
sed -E -i 's#probe: \{image: probes/([A-Za-z0-9_.-]+)_ball\.exr, circle: \[[^]]*\]\}#probe: {latlong: truth/probes/\1.exr}#' \
  "$tmp/cap/capture.yaml"
# Content moved by (dx, dy): pad on the left/top by the shift, crop back to the size.
move() {  # file dx dy [extra filter]
  local f="$1" dx="$2" dy="$3" extra="${4:-}"
  local px=$((dx > 0 ? dx : 0)) py=$((dy > 0 ? dy : 0)) cx=$((dx < 0 ? -dx : 0)) cy=$((dy < 0 ? -dy : 0))
  local ax=$((dx < 0 ? -dx : dx)) ay=$((dy < 0 ? -dy : dy))
  ffmpeg -loglevel error -y -i "$f" -vf \
    "pad=iw+$ax:ih+$ay:$px:$py:color=gray,crop=iw-$ax:ih-$ay:$cx:$cy${extra}" \
    -pix_fmt rgb24 "$tmp/moved.png"
  mv "$tmp/moved.png" "$f"
}
move "$tmp/cap/images/right_window_full_0.png" 3 -2
move "$tmp/cap/images/right_window_full_2.png" -4 3 ",drawbox=x=150:y=150:w=24:h=24:color=black:t=fill"
sed -i 's#^  response: srgb#  response: calibrate#' "$tmp/cap/capture.yaml"
sed -i 's#^    role: reference#    role: reference\n    align: mtb\n    deghost: true#' "$tmp/cap/capture.yaml"
grep -q "align: mtb" "$tmp/cap/capture.yaml"
"$bin" validate "$tmp/cap/capture.yaml"
cd "$src"
"$bin" run pipelines/office_room.yaml --capture "$tmp/cap/capture.yaml" --out "$tmp/out" \
  --cache "$tmp/cache" --set render.working_resolution=[64,32] --set render.rotations=2 \
  > "$tmp/run.txt" 2>&1 || { cat "$tmp/run.txt"; exit 1; }
grep -c "response response/camera" "$tmp/run.txt" | grep -qx 1 || { cat "$tmp/run.txt"; exit 1; }
/usr/bin/python3 - "$tmp/out" <<'PY'
import json, sys, glob
out = sys.argv[1]
resp = json.load(open(out + "/hdr/response.json"))
assert resp["solver"] in ("debevec_malik", "robertson", "mitsunaga_nayar"), resp["solver"]
assert "held-out" in resp["reason"] and len(resp["scores"]) == 3, resp["reason"]
assert resp["sets"] >= 9 and resp["points"] > 100, (resp["sets"], resp["points"])
for f in glob.glob(out + "/hdr/*.json"):
    if f.endswith("response.json"):
        continue
    j = json.load(open(f))
    assert j["response"] == "table" and j["calibration"]["solver"] == resp["solver"], (f, j)
ref = json.load(open(out + "/hdr/right_window_full.json"))
shifts = {s["bracket"]: (s["dx"], s["dy"]) for s in ref["alignment"]["shifts"]}
near = lambda a, b: abs(a[0] - b[0]) <= 1 and abs(a[1] - b[1]) <= 1  # MTB: within a pixel
assert near(shifts[0], (-3, 2)) and shifts[1] == (0, 0) and near(shifts[2], (4, -3)), shifts
g = ref["deghost"]
# The 24 x 24 patch (plus dilation) of 256 x 256; static content must not be called a ghost.
assert 0.005 < g["ghosted_fraction"] < 0.05, g
other = json.load(open(out + "/hdr/left_window_full.json"))
assert "alignment" not in other and "deghost" not in other
html = open(out + "/report.html").read()
assert "HDR calibration, alignment and ghosts" in html, "report section missing"
assert "right_window_full" in html and resp["solver"] in html
print("office hdr: solver", resp["solver"], "shifts", shifts, "ghosted", round(g["ghosted_fraction"], 4))
PY
echo ok
