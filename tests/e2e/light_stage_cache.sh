#!/usr/bin/env bash
# The light-stage pipeline end to end on a small synthetic capture: the run writes frames (EXR,
# PNG, contact sheet, video when ffmpeg is installed), the cells picture and the
# leave-one-light-out metrics; a second run runs no node; changing the rotation count reruns
# exactly weights and frames (not the stack, directions, cells or the background table, which
# depends on the env map and camera only); the rotation-0 frame is the same whatever the
# rotation count (issue 5, items 1 and 6); no float frame set passes through the cache (the
# only EXRs in it are the published frames and the working env map); and --set
# render.exposure_stops=1 reruns frames alone, doubling the published EXR values (issue 16).
set -euo pipefail
src="${RELIGHT_SOURCE_DIR:?}"
bin="${RELIGHT_BIN:?}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cd "$src"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$bin" synth --kind light_stage --lights 48 --size 64x48 --out "$tmp/cap" > /dev/null
# Node counts below are without the ground-truth nodes (covered by light_stage_truth.sh).
sed -i '/^ground_truth:/,/^  scene:/d' "$tmp/cap/capture.yaml"
"$bin" validate pipelines/light_stage.yaml "$tmp/cap/capture.yaml" > /dev/null
run() {
  "$bin" run pipelines/light_stage.yaml --capture "$tmp/cap/capture.yaml" --out "$tmp/out" \
    --cache "$tmp/cache" "$@" > "$tmp/log.txt" 2>&1 || { cat "$tmp/log.txt"; fail "run $*"; }
  tail -n 1 "$tmp/log.txt"
}

last=$(run)
echo "first run: $last"
[[ "$last" =~ ^ran\ 7\ of\ 7\ nodes ]] || fail "expected 7 of 7 nodes to run, got: $last"
frames="$tmp/out/frames/tiny_sky"
for f in 0000.exr 0000.png 0023.exr 0023.png contact_sheet.png frames.json; do
  [ -s "$frames/$f" ] || fail "missing $frames/$f"
done
[ ! -e "$frames/0024.exr" ] || fail "24 rotations must give frames 0000..0023 only"
if command -v ffmpeg > /dev/null; then
  [ -s "$frames/rotation.mp4" ] || fail "ffmpeg is installed but no rotation.mp4 was written"
  fps=$(ffprobe -v error -select_streams v:0 -show_entries stream=r_frame_rate -of csv=p=0 \
    "$frames/rotation.mp4" 2>/dev/null || echo "30/1")
  [ "$((${fps%/*} / ${fps#*/}))" -ge 24 ] || fail "video at $fps fps, expected >= 24"
fi
[ -s "$tmp/out/cells/tiny_sky.png" ] || fail "missing the cells picture"
/usr/bin/python3 - "$tmp/out/leave_one_light_out.json" <<'PY'
import json, math, sys
m = json.load(open(sys.argv[1]))["leave_one_light_out"]
for method in ("nearest", "gaussian"):
    s = m[method]["summary"]
    assert s["count"] == 48, s
    assert 0 < s["mean_relative_rmse"] < 2 and math.isfinite(s["mean_psnr_db"]), s
PY
cp "$frames/0000.exr" "$tmp/rot0_24.exr"
exrs=$(find "$tmp/cache/objects" -name '*.exr' | wc -l)
[ "$exrs" = 25 ] || fail "the cache holds $exrs EXR files, expected the 24 frames and envmap.exr"

last=$(run)
[ "$last" = "no work to do." ] || grep -q "^ran 0 of 7 nodes" "$tmp/log.txt" ||
  fail "second run should run nothing, got: $last"
grep -q "^ran 0 of 7 nodes (7 cached)" "$tmp/log.txt" || fail "second run: $(cat "$tmp/log.txt")"

last=$(run --set render.exposure_stops=1)
[[ "$last" =~ ^ran\ 1\ of\ 7\ nodes ]] || fail "exposure 0 -> 1 should rerun frames only: $last"
grep -q " frames/tiny_sky " "$tmp/log.txt" || fail "frames/tiny_sky did not rerun: $(cat "$tmp/log.txt")"
if command -v pfsin > /dev/null; then
  pfsin "$tmp/rot0_24.exr" | pfsout "$tmp/a.pfm"
  pfsin "$frames/0000.exr" | pfsout "$tmp/b.pfm"
  /usr/bin/python3 - "$tmp/a.pfm" "$tmp/b.pfm" <<'PY' || fail "exposure +1 did not double frame 0"
import struct, sys
def pfm(p):
    d = open(p, "rb").read()
    parts = d.split(b"\n", 3)
    w, h = map(int, parts[1].split()); le = float(parts[2]) < 0
    return struct.unpack(("<" if le else ">") + "%df" % (w * h * 3), parts[3][: w * h * 12])
a, b = pfm(sys.argv[1]), pfm(sys.argv[2])
assert max(a) > 0, "frame 0 is black"
bad = [i for i in range(len(a)) if abs(b[i] - 2 * a[i]) > 1e-3 * max(1e-3, 2 * abs(a[i]))]
assert not bad, f"{len(bad)} values are not doubled, e.g. {a[bad[0]]} -> {b[bad[0]]}"
PY
else
  cmp -s "$tmp/rot0_24.exr" "$frames/0000.exr" && fail "frame 0 unchanged after exposure +1"
fi
run > /dev/null

last=$(run --set render.rotations=8)
[[ "$last" =~ ^ran\ 2\ of\ 7\ nodes ]] || fail "rotations 24 -> 8 should rerun 2 nodes: $last"
for id in weights/tiny_sky frames/tiny_sky; do
  grep -q " $id " "$tmp/log.txt" || fail "$id did not rerun"
done
for id in "stack stack" "directions" "cells/tiny_sky" "background/tiny_sky"; do
  ! grep -q "\] [a-z_]* $id " "$tmp/log.txt" || fail "$id reran: $(cat "$tmp/log.txt")"
done
n=$(/usr/bin/python3 -c 'import json,sys; print(len(json.load(open(sys.argv[1]))["angles_deg"]))' \
  "$frames/frames.json")
[ "$n" = 8 ] || fail "frames.json lists $n frames after --set render.rotations=8"
cmp -s "$frames/0000.exr" "$tmp/rot0_24.exr" || fail "the rotation-0 frame changed with the rotation count"
echo "ok"
