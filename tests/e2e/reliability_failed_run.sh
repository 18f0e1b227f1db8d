#!/usr/bin/env bash
# A failed run leaves every earlier output byte for byte as it was (issue 17, item 3): after a
# good run, an intensities line of 1e-45 makes the weights node fail (weights of ~1e44) while the
# leave-one-light-out node still runs and makes new bytes (its metrics of the broken capture).
# The failed run must exit 1 and replace nothing (metrics, leave_one_light_out.json, frames,
# run.json, report.html): its record goes to OUT/run.failed.json, which the next good run
# removes, publishing the same outputs as before.
set -euo pipefail
src="${RELIGHT_SOURCE_DIR:?}"
bin="${RELIGHT_BIN:?}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cd "$src"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$bin" synth --kind light_stage --lights 8 --size 16 --out "$tmp/cap" > /dev/null
sed -i '/^ground_truth:/,/^  scene:/d' "$tmp/cap/capture.yaml"
run() {
  "$bin" run pipelines/light_stage.yaml --capture "$tmp/cap/capture.yaml" --out "$tmp/out" \
    --cache "$tmp/cache" --set render.rotations=2 -j 2 > "$tmp/log.txt" 2>&1
}
sums() { (cd "$tmp/out" && find . -type f ! -name run.failed.json -print0 | sort -z | xargs -0 sha256sum); }

run || { cat "$tmp/log.txt"; fail "the good run failed"; }
for f in leave_one_light_out.json run.json report.html; do
  [ -s "$tmp/out/$f" ] || fail "the good run wrote no $f"
done
sums > "$tmp/before.txt"
cp "$tmp/cap/light_intensities.txt" "$tmp/intensities.good"
sed -i '3s/.*/1e-45/' "$tmp/cap/light_intensities.txt"

rc=0
run || rc=$?
[ $rc -eq 1 ] || { cat "$tmp/log.txt"; fail "the broken run exited $rc, expected 1"; }
grep -q "FAILED: integrate" "$tmp/log.txt" || { cat "$tmp/log.txt"; fail "expected integrate to fail"; }
grep -Eq '^\[[0-9]+/[0-9]+\] evaluate evaluate/leave_one_light_out' "$tmp/log.txt" \
  || { cat "$tmp/log.txt"; fail "leave-one-light-out did not rerun: the test proves nothing"; }
sums | diff "$tmp/before.txt" - || fail "the failed run changed earlier outputs (above)"
python3 -c "import json,sys; j=json.load(open(sys.argv[1])); assert j['failed'] == 1, j" \
  "$tmp/out/run.failed.json" || fail "run.failed.json does not record the failure"
grep -q "left as they were" "$tmp/log.txt" || fail "the run did not say its outputs were kept"

cp "$tmp/intensities.good" "$tmp/cap/light_intensities.txt"
run || { cat "$tmp/log.txt"; fail "the repaired run failed"; }
[ ! -e "$tmp/out/run.failed.json" ] || fail "a good run must remove run.failed.json"
diff <(grep -v -e ' ./run.json$' -e ' ./report.html$' "$tmp/before.txt") \
  <(sums | grep -v -e ' ./run.json$' -e ' ./report.html$') || fail "outputs after the repair differ"
echo "failed run: every earlier output kept ($(wc -l < "$tmp/before.txt") files)"
