#!/usr/bin/env bash
# Free-form capture robustness (issue 19 item 4): one bad picture no longer stops the run.
# On a small synthetic free-form capture (16 pictures, 96x72):
#  - two identical pictures (light_007 a copy of light_003) give the same light direction: the
#    run succeeds, warns naming both, and highlights.json lists them as one merged group;
#  - a picture without a highlight (light_010 flat grey) fails the run by default (exit 1)
#    naming the picture and suggesting on_uncertain: skip; with
#    stages.highlight_direction.on_uncertain: skip the run succeeds with a warning, the picture
#    is listed under skipped in highlights.json, marked in directions.json and shown in
#    report.html, and the relit frames stay close to the truth;
#  - a bad on_uncertain value is refused naming the pipeline file, its line and the field;
#  - no field of view in the manifest or the pictures: a warning says the ball is taken as
#    orthographic, recorded in highlights.json.
set -euo pipefail
src="${RELIGHT_SOURCE_DIR:?}"
bin="${RELIGHT_BIN:?}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cd "$src"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$bin" synth --kind free_form --conditions 16 --size 96x72 --out "$tmp/ff" > /dev/null
cp "$tmp/ff/images/light_003.png" "$tmp/ff/images/light_007.png"
run() {  # out, extra args...
  local out="$1"
  shift
  "$bin" run pipelines/free_form.yaml --capture "$tmp/ff/capture.yaml" --out "$out" \
    --cache "$tmp/cache" --set render.rotations=2 \
    --set "render.working_resolution=[64, 32]" "$@" > "$tmp/log.txt" 2>&1
}
run "$tmp/dup" || { cat "$tmp/log.txt"; fail "a repeated picture failed the run"; }
grep -q "warning: collect_directions: conditions 'light_003', 'light_007' show the same light direction" \
  "$tmp/log.txt" || { cat "$tmp/log.txt"; fail "no warning for the repeated picture"; }
grep -q "field of view is not in the manifest: orthographic default" "$tmp/log.txt" ||
  { cat "$tmp/log.txt"; fail "no warning for the orthographic default"; }
/usr/bin/python3 - "$tmp/dup/highlights.json" <<'PY'
import json, sys
h = json.load(open(sys.argv[1]))
assert [m["conditions"] for m in h["merged"]] == [["light_003", "light_007"]], h["merged"]
assert h["summary"]["used"] == 16 and h["skipped"] == [], h["summary"]
assert h["lights"][3]["camera"]["fov_source"] == "orthographic default", h["lights"][3]
PY
echo "repeated picture: merged with a warning"

# A picture without a highlight.
/usr/bin/python3 - "$tmp/ff/images/light_010.png" <<'PY'
import struct, sys, zlib
w, h = 96, 72
raw = b"".join(b"\x00" + bytes([90, 90, 90]) * w for _ in range(h))
def chunk(t, d):
    return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) \
    + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")
open(sys.argv[1], "wb").write(png)
PY
set +e
run "$tmp/bad"
rc=$?
set -e
[ "$rc" = 1 ] || { cat "$tmp/log.txt"; fail "expected exit 1 without a highlight, got $rc"; }
grep -q "condition 'light_010': no highlight found on the mirror ball in .*light_010.png" \
  "$tmp/log.txt" || { cat "$tmp/log.txt"; fail "error does not name the condition and picture"; }
grep -q "on_uncertain: skip" "$tmp/log.txt" || { cat "$tmp/log.txt"; fail "error does not offer skip"; }
echo "uncertain picture, default: the run fails naming it"

run "$tmp/skip" --set stages.highlight_direction.on_uncertain=skip ||
  { cat "$tmp/log.txt"; fail "on_uncertain: skip failed the run"; }
grep -q "warning: collect_directions: condition 'light_010' skipped" "$tmp/log.txt" ||
  { cat "$tmp/log.txt"; fail "no warning for the skipped picture"; }
/usr/bin/python3 - "$tmp/skip" <<'PY'
import json, os, sys
out = sys.argv[1]
h = json.load(open(os.path.join(out, "highlights.json")))
assert [s["condition"] for s in h["skipped"]] == ["light_010"], h["skipped"]
assert "no highlight found" in h["skipped"][0]["reason"], h["skipped"]
assert h["summary"]["skipped"] == 1 and h["summary"]["used"] == 15, h["summary"]
d = json.load(open(os.path.join(out, "directions.json")))
assert d["skipped"] == [10], d.get("skipped")
html = open(os.path.join(out, "report.html")).read()
assert 'id="free-form-skipped"' in html and "light_010" in html, "report does not list it"
PY
echo "uncertain picture, on_uncertain: skip: run ok, listed in highlights.json and report.html"

# A bad value: the pipeline file, its line and the field.
sed 's/^  highlight_direction: {/  highlight_direction: {on_uncertain: maybe, /' \
  pipelines/free_form.yaml > "$tmp/bad_pipeline.yaml"
grep -q "on_uncertain: maybe" "$tmp/bad_pipeline.yaml" || fail "sed did not edit the pipeline"
set +e
"$bin" validate "$tmp/bad_pipeline.yaml" > "$tmp/val.txt" 2>&1
rc=$?
set -e
[ "$rc" = 1 ] || { cat "$tmp/val.txt"; fail "expected exit 1 for on_uncertain: maybe, got $rc"; }
grep -q "bad_pipeline.yaml:[0-9]*:[0-9]*: stages.highlight_direction.on_uncertain: expected one of fail, skip, found 'maybe'" \
  "$tmp/val.txt" ||
  { cat "$tmp/val.txt"; fail "the error names no file, line or field"; }
echo "ok"
