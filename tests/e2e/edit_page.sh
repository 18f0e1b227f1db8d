#!/usr/bin/env bash
# The mask and light editor page (issue 19, item 3): `relight-pipeline edit` on a synthetic
# office capture writes one self-contained page; in headless Chromium, real mouse input paints
# and erases a mask, paints a new set, adds, moves and deletes lights, a role changes, Export
# is clicked, and the downloaded manifest validates and its masks hold exactly the painted
# pixels (tests/e2e/edit_page_cdp.py computes the truth from the strokes). Bad input: a
# missing capture and a capture without probes exit 1 naming the file. Skips (exit 0, SKIP)
# only when Chromium cannot start.
set -euo pipefail
src="${RELIGHT_SOURCE_DIR:?}"
bin="${RELIGHT_BIN:?}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cd "$src"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$bin" synth --kind office_room --size 48x32 --probe-width 64 --ball-size 64 --out "$tmp/cap" \
  > /dev/null
"$bin" edit "$tmp/cap/capture.yaml" --out "$tmp/page.html" --no-open > "$tmp/edit.txt" \
  || { cat "$tmp/edit.txt"; fail "edit"; }
cat "$tmp/edit.txt"
grep -q "^edit: wrote $tmp/page.html (.* KB): 9 conditions (9 with a probe), 18 masks, lat-long grid 64x32" \
  "$tmp/edit.txt" || fail "unexpected summary"
grep -q "open it in a browser: file://$tmp/page.html" "$tmp/edit.txt" || fail "no path printed"
# Self-contained: no external reference of any kind.
if grep -Eo '(src|href)="[^"]*"' "$tmp/page.html" | grep -Ev '"(data:|#)' | grep -q .; then
  fail "the page references an external file"
fi
grep -Eq 'https?://' "$tmp/page.html" && fail "the page names a URL"

# Bad input: exit 1, the file named.
set +e
"$bin" edit "$tmp/none.yaml" --no-open > "$tmp/out1.txt" 2>&1; rc1=$?
mkdir -p "$tmp/noprobe"
cp -r "$tmp/cap/images" "$tmp/cap/masks" "$tmp/cap/truth" "$tmp/noprobe/" 2>/dev/null || true
grep -v '    probe:' "$tmp/cap/capture.yaml" | sed '/^mask_sets:/,$d' > "$tmp/noprobe/capture.yaml"
"$bin" validate "$tmp/noprobe/capture.yaml" > "$tmp/v0.txt" 2>&1 || { cat "$tmp/v0.txt"; fail "the probe-less capture should validate"; }
"$bin" edit "$tmp/noprobe/capture.yaml" --no-open > "$tmp/out2.txt" 2>&1; rc2=$?
set -e
[ "$rc1" -eq 1 ] && grep -q "$tmp/none.yaml: no such capture manifest" "$tmp/out1.txt" \
  || { cat "$tmp/out1.txt"; fail "missing capture: exit $rc1"; }
[ "$rc2" -eq 1 ] && grep -q "$tmp/noprobe/capture.yaml: no condition has a probe image" "$tmp/out2.txt" \
  || { cat "$tmp/out2.txt"; fail "capture without probes: exit $rc2"; }

# The browser part.
if ! command -v chromium > /dev/null; then
  echo "SKIP (browser part): chromium is not installed (scripts/setup installs it)"
  exit 0
fi
cp -r "$tmp/cap" "$tmp/edited"
set +e
timeout 180 python3 tests/e2e/edit_page_cdp.py "$tmp/page.html" "$tmp/cap" "$tmp/edited"; rc=$?
set -e
if [ "$rc" -eq 77 ]; then echo "SKIP (browser part): Chromium cannot start"; exit 0; fi
[ "$rc" -eq 0 ] || fail "edit_page_cdp.py (exit $rc)"
"$bin" validate "$tmp/edited/capture.yaml" > "$tmp/v.txt" 2>&1 || { cat "$tmp/v.txt"; fail "the exported manifest does not validate"; }
cat "$tmp/v.txt"
grep -q 'edited:' "$tmp/edited/capture.yaml" || fail "the new mask set is not in the manifest"
# The hand-written sample (flow mappings, inline comments, quoted and named lights): exported
# without edits, it loads as the original, its masks are the same and it validates.
"$bin" edit captures/sample/capture.yaml --out "$tmp/sample.html" --no-open
cp -r captures/sample "$tmp/sample_rt"
timeout 120 python3 tests/e2e/edit_page_cdp.py --roundtrip "$tmp/sample.html" captures/sample \
  "$tmp/sample_rt" || fail "sample round trip"
"$bin" validate "$tmp/sample_rt/capture.yaml" || fail "the sample's export does not validate"
echo "PASS"
