#!/usr/bin/env bash
# report.html after every `run` (issue 7, item 3), on a small synthetic light-stage capture with
# ground truth: the page is self-contained (every <img> a valid PNG data URI, no external URL),
# has the env map with its Voronoi cells and light directions, the weights chart, the contact
# sheet, the metrics table against truth, leave-one-light-out, decisions and timings, and every
# image loads in headless Chromium. Then: a run with nothing to do still writes it; a corrupt
# image in the cache becomes a placeholder (never a broken image); a failed run names the failed
# node and shows what exists; --no-report writes none and reports change no published output.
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

# A corrupt image object: the run still succeeds from the cache; the page shows a placeholder.
obj=$(python3 -c "
import json,sys; d=json.load(open('$tmp/out/run.json'))
print([n for n in d['nodes'] if n['id']=='cells/tiny_sky'][0]['outputs']['cells.png'])")
printf 'garbage, not a PNG' | dd of="$tmp/cache/objects/$obj" bs=1 seek=40 conv=notrunc 2> /dev/null
run || { cat "$tmp/log.txt"; fail "run with a corrupt cached image"; }
check "$page" --missing "$r cells.png" --status no-work

# A failed run (a light image's pixel data is cut off: its header still passes the manifest
# check, so the stack node fails): the page names the failed node and shows what exists.
head -c 80 "$tmp/cap/images/light_3.png" > "$tmp/cut.png"
mv "$tmp/cut.png" "$tmp/cap/images/light_3.png"
if run; then fail "a run with a corrupt input image must fail"; fi
check "$page" --status failed --id failed --id "$r-basis" --missing frames
grep -q '<td>stack</td><td>stack</td><td>failed</td>' "$page" || fail "the failed node is not named"
grep -q 'light_3.png' "$page" || fail "the cause of the failure is not shown"
if render "$page" "$tmp/dom3.html"; then check "$page" --dom "$tmp/dom3.html"; fi
echo "PASS"
