#!/usr/bin/env bash
# Messy real-world input, end to end (found by sweeping real env maps and captures):
#  * env maps: a grey (1-channel) map relights exactly like the same map in RGB, in the light
#    stage and in the office room (whose background stage used to refuse it, naming a cache
#    object); negative pixels count as 0 (they used to make negative frames); an 8-bit PNG map
#    is decoded as sRGB with a warning; a square light probe is refused with the command that
#    unwraps it;
#  * light tables: a directions file with comments, blank lines, CRLF, commas and no count line
#    validates and relights exactly like the plain one (validate used to refuse what the stage
#    reads); a CRLF capture manifest too;
#  * a truncated image fails with exit 1 naming it, and once repaired the next run reuses the
#    cache.
set -euo pipefail
src="${RELIGHT_SOURCE_DIR:?}"
bin="${RELIGHT_BIN:?}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cd "$src"
fail() { echo "FAIL: $*" >&2; exit 1; }
py=/usr/bin/python3

"$bin" synth --kind light_stage --lights 24 --size 32x24 --out "$tmp/cap" > /dev/null
sed -i '/^ground_truth:/,/^  scene:/d' "$tmp/cap/capture.yaml"

# Env maps 32x16: RGB with equal channels, the same as grey, a copy with negatives where the
# RGB one has 0, and a square "probe".
"$py" - "$tmp" <<'PY'
import array, math, sys
d = sys.argv[1]
def pfm(path, w, h, ch, fn):
    a = array.array('f')
    for j in range(h - 1, -1, -1):
        for i in range(w):
            a.extend([fn(i, j, w, h)] * ch)
    with open(path, 'wb') as f:
        f.write((b'PF\n' if ch == 3 else b'Pf\n') + f'{w} {h}\n-1.0\n'.encode() + a.tobytes())
def sky(i, j, w, h):
    v = 0.1 + max(0.0, math.cos(math.pi * (j + 0.5) / h))
    if (i, j) == (20, 4): v = 40.0
    return 0.0 if j >= h - 3 else v
pfm(f'{d}/rgb.pfm', 32, 16, 3, sky)
pfm(f'{d}/grey.pfm', 32, 16, 1, sky)
pfm(f'{d}/neg.pfm', 32, 16, 3, lambda i, j, w, h: -0.3 - 0.01 * i if j >= h - 3 else sky(i, j, w, h))
pfm(f'{d}/probe.pfm', 32, 32, 3, sky)
PY

ls_run() {  # ls_run NAME ENV [CAPTURE]: light-stage run into $tmp/out_NAME
  "$bin" run pipelines/light_stage.yaml --capture "${3:-$tmp/cap/capture.yaml}" \
    --out "$tmp/out_$1" --cache "$tmp/cache" --no-report --set render.rotations=2 \
    --set outputs.video=false --set 'render.working_resolution=[32,16]' \
    --set "render.envmaps=[$2]" > "$tmp/log_$1.txt" 2>&1 ||
    { cat "$tmp/log_$1.txt"; fail "light-stage run $1"; }
}
same_frames() {  # same_frames A B ENVNAME_A ENVNAME_B: the EXR frames are byte-identical
  for k in 0000 0001; do
    cmp -s "$tmp/out_$1/frames/$3/$k.exr" "$tmp/out_$2/frames/$4/$k.exr" ||
      fail "frame $k of '$1' differs from '$2'"
  done
}

ls_run rgb "$tmp/rgb.pfm"
ls_run grey "$tmp/grey.pfm"
same_frames rgb grey rgb grey
ls_run neg "$tmp/neg.pfm"
same_frames rgb neg rgb neg
echo "light stage: grey and negative env maps relight exactly like the RGB map with 0s"

# The office sample: grey map through lighting_basis and background.
office() {  # office NAME ENV
  "$bin" run pipelines/sample.yaml --capture captures/sample/capture.yaml --out "$tmp/off_$1" \
    --cache "$tmp/cache" --no-report --set render.rotations=2 --set outputs.video=false \
    --set "render.envmaps=[$2]" > "$tmp/log_off_$1.txt" 2>&1 ||
    { cat "$tmp/log_off_$1.txt"; fail "office sample run $1"; }
}
office rgb "$tmp/rgb.pfm"
office grey "$tmp/grey.pfm"
for k in 0000 0001; do
  cmp -s "$tmp/off_rgb/frames/rgb/$k.exr" "$tmp/off_grey/frames/grey/$k.exr" ||
    fail "office frame $k under the grey map differs from the RGB map"
done
echo "office sample: the grey env map relights like the RGB one"

# An 8-bit PNG env map: a warning naming it (validate and run), and the run works.
"$bin" probe "$tmp/rgb.pfm" --from latlong --width 32 --out "$tmp/ldr.exr" > /dev/null
[ -s "$tmp/ldr.png" ] || fail "probe wrote no PNG preview"
"$bin" validate pipelines/light_stage.yaml --set "render.envmaps=[$tmp/ldr.png]" \
  > "$tmp/v.txt" 2>&1 || { cat "$tmp/v.txt"; fail "validate refused an LDR env map"; }
grep -q "warning: render.envmaps\[0\]: $tmp/ldr.png is an 8/16-bit PNG picture" "$tmp/v.txt" ||
  { cat "$tmp/v.txt"; fail "no LDR warning from validate"; }
ls_run ldr "$tmp/ldr.png"
grep -q "8/16-bit PNG picture" "$tmp/log_ldr.txt" || fail "no LDR warning from run"
echo "LDR env map: warned, decoded as sRGB, relit"

# A square probe as an env map: exit 1 with the unwrap command.
set +e
"$bin" validate pipelines/light_stage.yaml --set "render.envmaps=[$tmp/probe.pfm]" > "$tmp/v.txt" 2>&1
rc=$?
set -e
[ "$rc" = 1 ] || fail "a square env map gave exit $rc, expected 1"
grep -q "found 32x32 (a square image is a light probe.*--from angular" "$tmp/v.txt" ||
  { cat "$tmp/v.txt"; fail "no light-probe hint"; }

# Light tables and manifests as editors write them.
cp -r "$tmp/cap" "$tmp/messy"
"$py" - "$tmp/cap/light_directions.txt" "$tmp/messy/light_directions.txt" <<'PY'
import sys
lines = open(sys.argv[1]).read().split('\n')
body = [l for l in lines[1:] if l.strip()]  # drop the count line
out = ['# light directions, toward the object', ''] + [', '.join(l.split()) for l in body] + ['# end']
open(sys.argv[2], 'w', newline='').write('\r\n'.join(out) + '\r\n')
PY
sed -i 's/$/\r/' "$tmp/messy/capture.yaml"
"$bin" validate "$tmp/messy/capture.yaml" > "$tmp/v.txt" 2>&1 ||
  { cat "$tmp/v.txt"; fail "validate refused a commented CRLF directions file"; }
ls_run messy "$tmp/rgb.pfm" "$tmp/messy/capture.yaml"
same_frames rgb messy rgb rgb
echo "commented, comma-separated CRLF directions and a CRLF manifest: same frames"

# A truncated image: exit 1 naming the file; repaired, the next run takes the rest from cache.
cp -r "$tmp/cap" "$tmp/cut"
good="$tmp/cut/images/light_5.png"
[ -f "$good" ] || good=$(ls "$tmp"/cut/images/*.png | sed -n 6p)
cp "$good" "$tmp/good.png"
head -c 200 "$tmp/good.png" > "$good"
set +e
"$bin" run pipelines/light_stage.yaml --capture "$tmp/cut/capture.yaml" --out "$tmp/out_cut" \
  --cache "$tmp/cache" --no-report --set render.rotations=2 --set outputs.video=false \
  --set 'render.working_resolution=[32,16]' --set "render.envmaps=[$tmp/rgb.pfm]" \
  > "$tmp/log_cut.txt" 2>&1
rc=$?
set -e
[ "$rc" = 1 ] || { cat "$tmp/log_cut.txt"; fail "a truncated image gave exit $rc, expected 1"; }
grep -q "$(basename "$good"): truncated PNG" "$tmp/log_cut.txt" ||
  { cat "$tmp/log_cut.txt"; fail "the error does not name the truncated file"; }
cp "$tmp/good.png" "$good"
ls_run cut "$tmp/rgb.pfm" "$tmp/cut/capture.yaml"
tail -n 1 "$tmp/log_cut.txt" | grep -Eq "ran 0 of ([0-9]+) nodes \(\1 cached\)" ||
  { cat "$tmp/log_cut.txt"; fail "the repaired capture did not come from the cache"; }
same_frames rgb cut rgb rgb
echo "truncated image: exit 1 naming it; repaired: all from the cache"
echo "PASS"
