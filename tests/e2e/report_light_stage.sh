#!/usr/bin/env bash
# report.html after every `run` (issue 7, item 3), on a small synthetic light-stage capture with
# ground truth: the page is self-contained (every <img> a valid PNG data URI, no external URL),
# has the env map with its Voronoi cells and light directions, the weights chart, the contact
# sheet, the metrics table against truth, leave-one-light-out, decisions and timings, and every
# image loads in headless Chromium. Then: a run with nothing to do still writes it; a corrupt
# image in the cache becomes a placeholder (never a broken image); a failed run names the failed
# node and shows what exists; --no-report writes none and reports change no published output.
# The weights of every rotation: the heat strip has one pixel per (rotation, light) and, opened
# at #rotation=3 in Chromium, the bar chart matches weights.rla's rotation 3. A run that stops
# before any node (broken YAML) leaves the previous report.html byte-identical.
set -euo pipefail
src="${RELIGHT_SOURCE_DIR:?}"
bin="${RELIGHT_BIN:?}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cd "$src"
fail() { echo "FAIL: $*" >&2; exit 1; }
check() { python3 tests/e2e/report_check.py "$@" || fail "report_check $*"; }

browser=""
for b in chromium chromium-browser google-chrome; do
  if command -v "$b" > /dev/null; then browser="$b"; break; fi
done
[ -n "$browser" ] || echo "SKIP (browser part only): chromium is not installed (scripts/setup installs it)"
render() {  # render PAGE DOM: headless Chromium's DOM after the page's own load check ran
  [ -n "$browser" ] || return 1
  timeout 60 "$browser" --headless --no-sandbox --disable-gpu --no-first-run \
    --user-data-dir="$tmp/chrome" --virtual-time-budget=5000 --dump-dom "file://$1" \
    > "$2" 2> "$tmp/chrome.log" || { tail -n 5 "$tmp/chrome.log"; fail "chromium failed on $1"; }
}

"$bin" synth --kind light_stage --lights 16 --size 48x32 --out "$tmp/cap" > /dev/null
run() {
  "$bin" run pipelines/light_stage.yaml --capture "$tmp/cap/capture.yaml" --out "$tmp/out" \
    --cache "$tmp/cache" --set render.rotations=4 --set 'render.working_resolution=[64,32]' "$@" \
    > "$tmp/log.txt" 2>&1
}
run || { cat "$tmp/log.txt"; fail "first run"; }
tail -n 1 "$tmp/log.txt"
page="$tmp/out/report.html"
[ -s "$page" ] || fail "no report.html after the run"
[[ "$(tail -n 1 "$tmp/log.txt")" =~ ^ran\ [0-9]+\ of\ [0-9]+\ nodes ]] ||
  fail "the summary line must stay the last line"
r=result-tiny_sky
ids=(--id run-summary --id "$r" --id "$r-basis" --id "$r-directions" --id "$r-cells"
  --id "$r-weights" --id "$r-weightmap" --id "$r-contact-sheet" --id decisions --id timings
  --id stage-table --id node-table --id capture-metrics)
check "$page" "${ids[@]}" --status ok --min-images 4
grep -q 'class="metrics-table"' "$page" || fail "no metrics table for a capture with ground truth"
grep -q "id=\"$r-evaluate-truth-tiny_sky-metrics-frames\"" "$page" ||
  fail "no per-frame truth metrics table"
grep -q "$r-evaluate-truth-tiny_sky-metrics-frames-plot-relative_rmse" "$page" ||
  fail "no per-frame metrics plot"
grep -q '<circle class="light"' "$page" || fail "no light directions drawn"
n_dots=$(grep -c '<circle class="light"' "$page")
[ "$n_dots" -eq 16 ] || fail "expected 16 light directions on the map, found $n_dots"
n_bars=$(sed -n "/id=\"$r-weights\"/,/<\/svg>/p" "$page" | grep -c '<rect class="bar"')
[ "$n_bars" -eq 16 ] || fail "expected 16 weight bars, found $n_bars"
if command -v ffmpeg > /dev/null; then
  grep -q '<video[^>]*src="data:video/mp4;base64,' "$page" || fail "the video is not embedded"
fi
if render "$page" "$tmp/dom1.html"; then check "$page" --dom "$tmp/dom1.html"; fi

# Weights of every rotation: a heat strip of one pixel per (rotation, light), a rotation picker,
# and (in Chromium, opened at #rotation=3) the bar chart and weight map of rotation 3, whose bar
# heights are compared with weights.rla of the integrate node read here from the cache.
check "$page" --id "$r-weights-heat" --id "$r-rotation" --id "$r-settings"
weights_obj=$(python3 -c "
import json; d=json.load(open('$tmp/out/run.json'))
print([n for n in d['nodes'] if n['id']=='weights/tiny_sky'][0]['outputs']['weights.rla'])")
python3 - "$page" "$tmp/cache/objects/$weights_obj" <<'PY' || fail "heat strip"
import base64, re, struct, sys, zlib
page, rla = open(sys.argv[1], encoding="utf-8").read(), open(sys.argv[2], "rb").read()
ndim = struct.unpack_from("<I", rla, 12)[0]
shape = struct.unpack_from("<4Q", rla, 16)[:ndim]
m = re.search(r'data-name="result-tiny_sky weights by rotation" alt="[^"]*" src="data:image/png;base64,([^"]+)"', page)
assert m, "no heat strip image"
png = base64.b64decode(m.group(1))
w, h = struct.unpack(">II", png[16:24])
assert (w, h) == (shape[0], shape[1]), "heat strip %dx%d for weights %s" % (w, h, shape)
print("heat strip %dx%d for %d rotations x %d lights" % (w, h, shape[0], shape[1]))
PY
if [ -n "$browser" ]; then
  timeout 60 "$browser" --headless --no-sandbox --disable-gpu --no-first-run \
    --user-data-dir="$tmp/chrome" --virtual-time-budget=5000 --dump-dom "file://$page#rotation=3" \
    > "$tmp/dom_rot.html" 2> "$tmp/chrome.log" || fail "chromium on #rotation=3"
  check "$page" --dom "$tmp/dom_rot.html"
  python3 - "$tmp/dom_rot.html" "$tmp/cache/objects/$weights_obj" 3 <<'PY' || fail "rotation 3"
import re, struct, sys
dom, rla, k = open(sys.argv[1], encoding="utf-8").read(), open(sys.argv[2], "rb").read(), int(sys.argv[3])
ndim = struct.unpack_from("<I", rla, 12)[0]
K, N, C = struct.unpack_from("<4Q", rla, 16)[:ndim]
w = struct.unpack_from("<%df" % (K * N * C), rla, 64)
lum = [0.2126 * w[(k * N + i) * 3] + 0.7152 * w[(k * N + i) * 3 + 1] + 0.0722 * w[(k * N + i) * 3 + 2]
       for i in range(N)]
lum0 = [0.2126 * w[i * 3] + 0.7152 * w[i * 3 + 1] + 0.0722 * w[i * 3 + 2] for i in range(N)]
chart = re.search(r'<svg id="result-tiny_sky-weights"[^>]*>(.*?)</svg>', dom, re.S)
assert chart and 'data-rotation="3"' in chart.group(0)[:400], "the chart is not at rotation 3"
vals = [float(v) for v in re.findall(r'<rect class="bar"[^>]*data-value="([^"]+)"', chart.group(1))]
assert len(vals) == N, "%d bars for %d lights" % (len(vals), N)
bad = [i for i in range(N) if abs(vals[i] - lum[i]) > 1e-3 * max(lum) ]
assert not bad, "bars %s differ from weights.rla rotation %d: %s vs %s" % (bad, k, [vals[i] for i in bad], [lum[i] for i in bad])
assert max(abs(a - b) for a, b in zip(lum, lum0)) > 1e-2 * max(lum), "rotation 3 equals rotation 0: the test proves nothing"
assert re.search(r'id="result-tiny_sky-weightmap"><img[^>]*data-rotation="3"', dom), "weight map not redrawn"
assert "rotation 4 of 4" in dom, "the rotation label does not say rotation 4 of 4"
print("rotation %d: %d bars match weights.rla (max %.4g)" % (k, N, max(lum)))
PY
fi

# Reports add report.html and change no published output.
(cd "$tmp/out" && find . -type f ! -name report.html ! -name run.json -exec sha256sum {} + |
  sort -k 2) > "$tmp/published1.txt"
cp "$page" "$tmp/report1.html"
run --no-report || { cat "$tmp/log.txt"; fail "second run"; }
grep -qx "no work to do." "$tmp/log.txt" || fail "second run should have nothing to do"
cmp -s "$page" "$tmp/report1.html" || fail "--no-report rewrote report.html"
run || { cat "$tmp/log.txt"; fail "third run"; }
check "$page" "${ids[@]}" --status no-work
(cd "$tmp/out" && find . -type f ! -name report.html ! -name run.json -exec sha256sum {} + |
  sort -k 2) > "$tmp/published2.txt"
cmp -s "$tmp/published1.txt" "$tmp/published2.txt" || fail "published outputs changed"

# A corrupt image object: the cache catches it (issue 17), the node reruns, the page is whole.
obj=$(python3 -c "
import json,sys; d=json.load(open('$tmp/out/run.json'))
print([n for n in d['nodes'] if n['id']=='cells/tiny_sky'][0]['outputs']['cells.png'])")
chmod u+w "$tmp/cache/objects/$obj"
printf 'garbage, not a PNG' | dd of="$tmp/cache/objects/$obj" bs=1 seek=40 conv=notrunc 2> /dev/null
run || { cat "$tmp/log.txt"; fail "run with a corrupt cached image"; }
grep -q "warning: node 'cells/tiny_sky'" "$tmp/log.txt" || fail "the damaged object was not caught"
check "$page" --status ok

# A run that stops before any node runs (broken YAML): the previous report.html stays byte for
# byte, the error is printed with a note that the page is the previous run's; into a new --out
# folder the same run writes a failure page naming the error.
cp "$page" "$tmp/report_before.html"
printf 'pipeline: light_stage\nstages: [unclosed\n' > "$tmp/broken.yaml"
if "$bin" run "$tmp/broken.yaml" --capture "$tmp/cap/capture.yaml" --out "$tmp/out" \
  --cache "$tmp/cache" > "$tmp/log.txt" 2>&1; then fail "a broken pipeline must fail"; fi
cmp -s "$page" "$tmp/report_before.html" || fail "a run with broken YAML changed report.html"
grep -q "error: .*broken.yaml" "$tmp/log.txt" || { cat "$tmp/log.txt"; fail "the error is not printed"; }
grep -q "report.html was not updated: it still shows the previous run" "$tmp/log.txt" ||
  fail "no note that report.html is the previous run's"
if "$bin" run "$tmp/broken.yaml" --capture "$tmp/cap/capture.yaml" --out "$tmp/out_new" \
  --cache "$tmp/cache" > "$tmp/log.txt" 2>&1; then fail "a broken pipeline must fail"; fi
check "$tmp/out_new/report.html" --status failed --id early-error --min-images 0
grep -q "broken.yaml" "$tmp/out_new/report.html" || fail "the failure page does not name the file"
[ "$(ls "$tmp/out_new")" = "report.html" ] || fail "a failed run published more than report.html"
if "$bin" run "$tmp/broken.yaml" --capture "$tmp/cap/capture.yaml" --out "$tmp/out_none" \
  --cache "$tmp/cache" --no-report > /dev/null 2>&1; then fail "a broken pipeline must fail"; fi
[ ! -e "$tmp/out_none" ] || fail "--no-report wrote a failure page"

# A failed run (a light image's pixel data is cut off: its header still passes the manifest
# check, so the stack node fails): the page names the failed node and shows what exists.
head -c 80 "$tmp/cap/images/light_3.png" > "$tmp/cut.png"
mv "$tmp/cut.png" "$tmp/cap/images/light_3.png"
cp "$page" "$tmp/report_good.html"
if run; then fail "a run with a corrupt input image must fail"; fi
# A failed run replaces no output (issue 17, item 3): report.html stays the last good run's.
cmp -s "$page" "$tmp/report_good.html" || fail "a failed run changed report.html"
python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert [n for n in d['nodes'] if n['id']=='stack'][0]['state']=='failed'" "$tmp/out/run.failed.json" || fail "run.failed.json does not name the failed node"
echo "PASS"
