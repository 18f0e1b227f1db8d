#!/usr/bin/env bash
# render.image_scale end to end on a small synthetic light stage (64x48, 64 lights, 2 rotations):
# at scale 0.5 the published frames are 32x24 (PNG headers) and evaluate compares them with the
# 64x48 analytic truth after upsampling (metrics.json "resolution"), within a bound and no closer
# than the full-resolution run (what the resolution loses is counted); at the frames' own
# resolution (truth reduced by the area filter) the error is the full run's within 25%. Changing
# the scale reruns exactly the image-dependent nodes: the dry run names stack, frames and both
# evaluate nodes as "params changed (image_scale)", the background table (its frame size) as
# params changed and relight as maybe, and the run reruns those 6 of 10 (directions, cells,
# weights and truth stay cached). A scale outside (0, 1] is a
# manifest error naming render.image_scale.
set -euo pipefail
src="${RELIGHT_SOURCE_DIR:?}"
bin="${RELIGHT_BIN:?}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cd "$src"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$bin" synth --kind light_stage --lights 64 --size 64x48 --out "$tmp/cap" > /dev/null
run() {  # out, extra args...
  local out="$1"
  shift
  "$bin" run pipelines/light_stage.yaml --capture "$tmp/cap/capture.yaml" --out "$out" \
    --cache "$tmp/cache" --set render.rotations=2 --set render.normalise=none \
    --set outputs.video=false --no-report "$@" > "$tmp/log.txt" 2>&1 ||
    { cat "$tmp/log.txt"; fail "run $*"; }
  tail -n 1 "$tmp/log.txt"
}

last=$(run "$tmp/full")
[[ "$last" =~ ^ran\ 10\ of\ 10\ nodes ]] || fail "first run: expected 10 of 10 nodes, got: $last"

"$bin" run pipelines/light_stage.yaml --capture "$tmp/cap/capture.yaml" --out "$tmp/half" \
  --cache "$tmp/cache" --set render.rotations=2 --set render.normalise=none \
  --set outputs.video=false --set render.image_scale=0.5 --dry-run > "$tmp/dry.txt" 2>&1 ||
  { cat "$tmp/dry.txt"; fail "dry run"; }
for id in "stack stack" "frames frames/tiny_sky" "evaluate evaluate/truth/tiny_sky" \
  "evaluate evaluate/leave_one_light_out"; do
  grep -q "^would run $id: params changed (image_scale: 1.0 -> 0.5)" "$tmp/dry.txt" ||
    fail "dry run: '$id' not listed as params changed: $(cat "$tmp/dry.txt")"
done
grep -q "^would run background background/tiny_sky: params changed" "$tmp/dry.txt" ||
  fail "dry run: the background table not listed as params changed: $(cat "$tmp/dry.txt")"
grep -q "^may run [a-z_]* relight/tiny_sky: " "$tmp/dry.txt" ||
  fail "dry run: relight/tiny_sky not listed: $(cat "$tmp/dry.txt")"

for id in directions cells/tiny_sky weights/tiny_sky truth/tiny_sky; do
  ! grep -q "run [a-z_]* $id:" "$tmp/dry.txt" || fail "dry run: $id would rerun: $(cat "$tmp/dry.txt")"
done
grep -q "^would run 6 of 10 nodes (4 cached)" "$tmp/dry.txt" || fail "dry run: $(tail -1 "$tmp/dry.txt")"

last=$(run "$tmp/half" --set render.image_scale=0.5)
[[ "$last" =~ ^ran\ 6\ of\ 10\ nodes\ \(4\ cached\) ]] || fail "scale 1 -> 0.5: expected 6 of 10 nodes to rerun, got: $last"
for id in directions cells/tiny_sky weights/tiny_sky truth/tiny_sky; do
  ! grep -q "\] [a-z_]* $id " "$tmp/log.txt" || fail "$id reran: $(cat "$tmp/log.txt")"
done

/usr/bin/python3 - "$tmp/full" "$tmp/half" <<'PY'
import json, math, struct, sys
full, half = sys.argv[1], sys.argv[2]
def png_size(p):
    with open(p, "rb") as f:
        head = f.read(24)
    assert head[:8] == b"\x89PNG\r\n\x1a\n", p
    return struct.unpack(">II", head[16:24])
for k in ("0000", "0001"):
    assert png_size(f"{full}/frames/tiny_sky/{k}.png") == (64, 48), png_size(f"{full}/frames/tiny_sky/{k}.png")
    assert png_size(f"{half}/frames/tiny_sky/{k}.png") == (32, 24), png_size(f"{half}/frames/tiny_sky/{k}.png")
mf = json.load(open(f"{full}/metrics.json"))
mh = json.load(open(f"{half}/metrics.json"))
assert mh["resolution"] == {"frames": [32, 24], "reference": [64, 48], "image_scale": 0.5,
                            "compared_at": "reference (frames upsampled bilinearly)"}, mh["resolution"]
assert mf["resolution"]["compared_at"] == "frames" and "summary_at_frame_resolution" not in mf
ef = mf["summary"]["mean_relative_rmse"]
eh = mh["summary"]["mean_relative_rmse"]
es = mh["summary_at_frame_resolution"]["mean_relative_rmse"]
for e in (ef, eh, es):
    assert math.isfinite(e) and e > 0, (ef, eh, es)
# Full resolution with 64 lights: measured 4.0%. Half scale against the 64x48 truth: measured
# 12.3% (the object's silhouette and shading detail at 32x24, upsampled), against the reduced
# truth 3.8%: a wrong scale of units, a misaligned mask or an offset upsampling would give tens
# of percent; unscaled frames would not be 32x24.
assert ef < 0.08, ef
assert eh < 0.25, eh
assert eh > ef, (eh, ef)  # resolution costs accuracy against a full-resolution truth
assert abs(es - ef) < 0.25 * ef, (es, ef)  # the method itself is as accurate at either size
print(f"ok: full {ef:.4f}, half vs full-res truth {eh:.4f}, half at its own resolution {es:.4f}")
PY

# A scale outside (0, 1]: exit 1, naming the field.
if "$bin" run pipelines/light_stage.yaml --capture "$tmp/cap/capture.yaml" --out "$tmp/bad" \
  --cache "$tmp/cache" --set render.image_scale=1.5 > "$tmp/bad.txt" 2>&1; then
  fail "render.image_scale=1.5 was accepted"
fi
grep -q "render.image_scale: expected a number in (0, 1], found 1.5" "$tmp/bad.txt" ||
  fail "unclear error for image_scale 1.5: $(cat "$tmp/bad.txt")"
echo "ok"
