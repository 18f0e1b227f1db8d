#!/usr/bin/env bash
# report.html of an office-room run (issue 7, item 3): the env map with the conditions' light
# masks drawn over it (thesis fig. 5.12's role for masks), a legend naming every condition, the
# per-condition weights chart and the masks coloured by weight, the optimiser's weights, the
# contact sheet, the lighting_basis 'auto' decision, timings, the heat strip of weights by rotation
# with the conditions named; every image a valid PNG data URI
# that loads in headless Chromium, no external URL.
set -euo pipefail
src="${RELIGHT_SOURCE_DIR:?}"
bin="${RELIGHT_BIN:?}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cd "$src"
fail() { echo "FAIL: $*" >&2; exit 1; }
check() { python3 tests/e2e/report_check.py "$@" || fail "report_check $*"; }

"$bin" synth --kind office_room --size 48x32 --probe-width 64 --ball-size 64 --out "$tmp/cap" \
  > /dev/null
"$bin" run pipelines/office_room.yaml --capture "$tmp/cap/capture.yaml" --out "$tmp/out" \
  --cache "$tmp/cache" --set render.rotations=2 --set 'render.working_resolution=[64,32]' \
  > "$tmp/log.txt" 2>&1 || { cat "$tmp/log.txt"; fail "run"; }
tail -n 1 "$tmp/log.txt"
page="$tmp/out/report.html"
r=result-tiny_sky
check "$page" --status ok --min-images 3 --id "$r-basis" --id "$r-weights" --id "$r-weightmap" \
  --id "$r-contact-sheet" --id decisions --id timings
# One legend entry per condition of the capture, named after it.
n_cond=$(grep -c '^  - id:' "$tmp/cap/capture.yaml")
n_legend=$(grep -o '<div class="legend">.*</div>' "$page" | grep -o '<span>' | wc -l)
[ "$n_legend" -eq "$n_cond" ] || fail "legend has $n_legend entries for $n_cond conditions"
grep -q '</i>right_window_full</span>' "$page" || fail "the legend does not name the conditions"
n_bars=$(sed -n "/id=\"$r-weights\"/,/<\/svg>/p" "$page" | grep -c '<rect class="bar"')
[ "$n_bars" -eq "$n_cond" ] || fail "expected $n_cond weight bars, found $n_bars"
grep -q "from node <code>optimise/tiny_sky</code>" "$page" || fail "weights are not the optimised ones"
# Weights of every rotation: the heat strip's rows are the conditions, by name, one pixel each.
check "$page" --id "$r-weights-heat" --id "$r-rotation" --id "$r-settings"
heat=$(sed -n "/id=\"$r-weights-heat\"/,/<\/figure>/p" "$page")
grep -q '>right_window_full</text>' <<< "$heat" || fail "the heat strip does not name the conditions"
python3 - "$page" "$n_cond" <<'PY' || fail "heat strip size"
import base64, re, struct, sys
page, n = open(sys.argv[1], encoding="utf-8").read(), int(sys.argv[2])
m = re.search(r'data-name="result-tiny_sky weights by rotation" alt="[^"]*" src="data:image/png;base64,([^"]+)"', page)
assert m, "no heat strip"
w, h = struct.unpack(">II", base64.b64decode(m.group(1))[16:24])
assert (w, h) == (2, n), "heat strip %dx%d, expected 2 rotations x %d conditions" % (w, h, n)
PY
grep -q 'Stage decision: basis/tiny_sky' "$page" || fail "the auto mask-set decision is not shown"
if command -v chromium > /dev/null; then
  timeout 60 chromium --headless --no-sandbox --disable-gpu --no-first-run \
    --user-data-dir="$tmp/chrome" --virtual-time-budget=5000 --dump-dom "file://$page" \
    > "$tmp/dom.html" 2> "$tmp/chrome.log" || { tail -n 5 "$tmp/chrome.log"; fail "chromium"; }
  check "$page" --dom "$tmp/dom.html"
else
  echo "SKIP (browser part only): chromium is not installed (scripts/setup installs it)"
fi
echo "PASS"
