#!/usr/bin/env bash
# The Memorial Church brackets (../shared/data/brackets/memorial_debevec) merge to a radiance
# map through captures/memorial_debevec/capture.yaml and pipelines/office_room.yaml: the capture
# validates, the run merges the 16 brackets (calibrated response, blue border excluded), and a
# second run is fully cached. Skips when the data folder is absent.
set -euo pipefail
src="${RELIGHT_SOURCE_DIR:?}"
bin="${RELIGHT_BIN:?}"
data="$src/../shared/data/brackets/memorial_debevec"
if [ ! -f "$data/shutter_times.txt" ]; then
  echo "skipped: $data is absent"
  exit 0
fi
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cd "$src"
"$bin" validate captures/memorial_debevec/capture.yaml
"$bin" run pipelines/office_room.yaml --capture captures/memorial_debevec/capture.yaml \
  --out "$tmp/out" --cache "$tmp/cache" > "$tmp/run1.txt" 2>&1 || { cat "$tmp/run1.txt"; exit 1; }
tail -n 1 "$tmp/run1.txt" | grep -Eq '^ran [0-9]+ of [0-9]+ nodes' || { cat "$tmp/run1.txt"; exit 1; }
test -s "$tmp/out/hdr/memorial.exr"
test -s "$tmp/out/hdr/memorial.confidence.exr"
# The flags table: the blue border is excluded somewhere; the capture's one calibrated curve
# (hdr/response.json, read by the merge as its response table) has 256 entries per channel.
/usr/bin/python3 - "$tmp/out/hdr/memorial.json" "$tmp/out/hdr/response.json" <<'PY'
import json, sys
t = json.load(open(sys.argv[1]))
f = t["flags"]
assert t["response"] == "table", t["response"]
r = json.load(open(sys.argv[2]))
assert t["calibration"]["solver"] == r["solver"], (t["calibration"], r["solver"])
t["curve"] = r["curve"]
assert f["pixels"] == 512 * 768, f
assert f["some_bracket_excluded"] > 1000, f  # Debevec's pure-blue border, mostly in short exposures
assert len(t["curve"]) == 3 and all(len(c) == 256 for c in t["curve"])
g = t["curve"][1]
assert all(b >= a for a, b in zip(g, g[1:])), "response not monotonic"
print("memorial: flags", f)
PY
"$bin" run pipelines/office_room.yaml --capture captures/memorial_debevec/capture.yaml \
  --out "$tmp/out" --cache "$tmp/cache" > "$tmp/run2.txt" 2>&1 || { cat "$tmp/run2.txt"; exit 1; }
tail -n 1 "$tmp/run2.txt" | grep -Eq '^ran 0 of [0-9]+ nodes' || { echo "second run was not cached:"; cat "$tmp/run2.txt"; exit 1; }
echo "ok"
