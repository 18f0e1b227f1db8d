#!/usr/bin/env bash
# RAW brackets end to end (issue 15, item 3): `synth --kind office_room --raw` writes every
# bracket as a 12-bit Bayer DNG (black 256, white 4095, a camera-like as-shot neutral) whose
# exposure lives only in the DNG's metadata; the manifest gives no shutter and no camera
# response. The capture validates, the office-room pipeline runs, run.json records the implied
# linear response, and each condition's merged radiance (LibRaw: linear, white-balanced,
# demosaiced) matches the synth's true radiance in the reference units within 3% (median
# relative error; the truth shares no code with the reader). Probes are the true lat-long maps,
# as in office_synth.sh.
set -euo pipefail
src="${RELIGHT_SOURCE_DIR:?}"
bin="${RELIGHT_BIN:?}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
if ! command -v pfsin > /dev/null || ! command -v pfsout > /dev/null; then
  echo "skipped: pfstools (pfsin, pfsout) not installed"
  exit 0
fi
"$bin" synth --kind office_room --raw --size 96x72 --out "$tmp/cap" --probe-width 64 \
  --ball-size 32 > "$tmp/synth.txt"
test "$(ls "$tmp/cap/images/" | grep -c '\.dng$')" = 27
! grep -v '^#' "$tmp/cap/capture.yaml" | grep -q 'shutter:\|response:' ||
  { echo "the RAW manifest gives exposures or a response"; exit 1; }
sed -E -i 's#probe: \{image: probes/([A-Za-z0-9_.-]+)_ball\.exr, circle: \[[^]]*\]\}#probe: {latlong: truth/probes/\1.exr}#' \
  "$tmp/cap/capture.yaml"
"$bin" validate "$tmp/cap/capture.yaml"
# A RAW capture that says another response is refused at that line.
cp "$tmp/cap/capture.yaml" "$tmp/cap/srgb.yaml"
sed -i 's#^conditions:#camera: {response: srgb}\nconditions:#' "$tmp/cap/srgb.yaml"
if "$bin" validate "$tmp/cap/srgb.yaml" 2> "$tmp/srgb.txt"; then
  echo "a RAW capture with response srgb validated"; exit 1
fi
grep -q "srgb.yaml:[0-9]*:[0-9]*: camera.response: the brackets are camera RAW files" "$tmp/srgb.txt" ||
  { cat "$tmp/srgb.txt"; exit 1; }
cd "$src"
"$bin" run pipelines/office_room.yaml --capture "$tmp/cap/capture.yaml" --out "$tmp/out" \
  --cache "$tmp/cache" --set render.working_resolution=[64,32] --set render.rotations=2 \
  > "$tmp/run.txt" 2>&1 || { cat "$tmp/run.txt"; exit 1; }
tail -n 1 "$tmp/run.txt" | grep -Eq '^ran [0-9]+ of [0-9]+ nodes' || { cat "$tmp/run.txt"; exit 1; }
ls "$tmp/out/frames/tiny_sky/" | grep -c '\.exr$' | grep -qx 2
for id in $(/usr/bin/python3 -c "import json,sys; print(' '.join(json.load(open(sys.argv[1]))['conditions']))" "$tmp/cap/truth/office_room.json"); do
  pfsin "$tmp/out/hdr/$id.exr" | pfsout "$tmp/$id.merged.pfm"
  pfsin "$tmp/cap/truth/radiance/$id.exr" | pfsout "$tmp/$id.truth.pfm"
done
/usr/bin/python3 - "$tmp" "$tmp/cap/truth/office_room.json" <<'PY'
import glob, json, os, struct, sys
tmp, truth_file = sys.argv[1], sys.argv[2]
run = json.load(open(os.path.join(tmp, "out", "run.json")))
text = json.dumps(run)
assert "the brackets are camera RAW files, read linear" in text, "run.json lacks the response note"
truth = json.load(open(truth_file))
scale = truth["linear_scale"]

def read_pfm(path):
    data = open(path, "rb").read()
    tokens, pos = [], 0
    while len(tokens) < 4:
        while data[pos:pos + 1].isspace(): pos += 1
        start = pos
        while not data[pos:pos + 1].isspace(): pos += 1
        tokens.append(data[start:pos].decode())
    pos += 1
    ch = 3 if tokens[0] == "PF" else 1
    w, h, s = int(tokens[1]), int(tokens[2]), float(tokens[3])
    n = w * h * ch
    return struct.unpack(("<" if s < 0 else ">") + "%df" % n, data[pos:pos + 4 * n])

worst = 0.0
for id in truth["conditions"]:
    a = read_pfm(os.path.join(tmp, id + ".merged.pfm"))
    b = read_pfm(os.path.join(tmp, id + ".truth.pfm"))
    assert len(a) == len(b), (id, len(a), len(b))
    peak = max(b)
    err = sorted(abs(x - y * scale) / (y * scale) for x, y in zip(a, b) if y > 0.02 * peak)
    med = err[len(err) // 2]
    worst = max(worst, med)
    print(f"{id}: median relative error {med:.4f} over {len(err)} samples")
    assert med < 0.03, (id, med)
print(f"RAW office capture: worst median relative error {worst:.4f}")
PY
echo ok
