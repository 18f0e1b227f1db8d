#!/usr/bin/env bash
# Concurrency (issue 17, item 2): 8 runs started at once on the same cache folder (a new one in
# even rounds, an existing one in odd rounds), with two different --set values and the same
# --out, repeated 20 times (RELIGHT_CONCURRENT_ROUNDS / _RUNS for a longer soak). Every run
# must exit 0 (runs wait for the cache lock in turn), and the published outputs must be exactly
# those of a lone run of whichever configuration published last (named by OUT/run.json).
set -euo pipefail
src="${RELIGHT_SOURCE_DIR:?}"
bin="${RELIGHT_BIN:?}"
rounds=${RELIGHT_CONCURRENT_ROUNDS:-20}
runs=${RELIGHT_CONCURRENT_RUNS:-8}
tmp="$(mktemp -d)"
trap 'chmod -R u+w "$tmp" 2>/dev/null; rm -rf "$tmp"' EXIT
cd "$src"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$bin" synth --kind light_stage --lights 8 --size 16 --out "$tmp/cap" > /dev/null
sed -i '/^ground_truth:/,/^  scene:/d' "$tmp/cap/capture.yaml"
run() {  # run CACHE OUT ROTATIONS
  "$bin" run pipelines/light_stage.yaml --capture "$tmp/cap/capture.yaml" --out "$2" \
    --cache "$1" --set "render.rotations=$3" --no-report -j 1
}
for r in 1 2; do run "$tmp/ref-cache-$r" "$tmp/ref-$r" $r > /dev/null; done

total=0
for round in $(seq 1 "$rounds"); do
  [ $((round % 2)) = 1 ] && rm -rf "$tmp/cache"  # odd rounds: a new cache folder
  pids=()
  for k in $(seq 1 "$runs"); do
    run "$tmp/cache" "$tmp/out" $((k % 2 + 1)) > "$tmp/log.$k" 2>&1 &
    pids+=($!)
  done
  bad=""
  for k in $(seq 1 "$runs"); do  # wait for every run, then report the failures
    wait "${pids[$((k - 1))]}" || bad="$bad $k"
    total=$((total + 1))
  done
  for k in $bad; do cat "$tmp/log.$k"; done
  [ -z "$bad" ] || fail "round $round: run(s)$bad failed"
  last=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['overrides'][0])" \
    "$tmp/out/run.json")
  r=${last#render.rotations=}
  diff -r -x run.json "$tmp/ref-$r" "$tmp/out" > /dev/null \
    || fail "round $round: outputs are not those of a lone run with rotations=$r"
  "$bin" verify --cache "$tmp/cache" > /dev/null || fail "round $round: damaged cache"
done
echo "concurrent runs: $total of $total succeeded ($rounds rounds of $runs at once)"
