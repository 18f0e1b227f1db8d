#!/usr/bin/env bash
# RAW white balance from the manifest (issue 15, item 3): `camera.white_balance` (as_shot |
# daylight | none | [r, g, b]) validates with RAW brackets, is refused with a clear message
# naming file, field and line when bad or when no bracket is RAW, and reaches the hdr_merge node,
# whose hdr/<id>.json records the setting and each bracket's multipliers (none: unit; as_shot:
# the DNG's, not unit). The channel ratios of each setting are checked against hand-worked
# values on flat DNGs by tests/unit/io/raw_test.cpp and tests/unit/stages/hdr_merge_test.cpp
# (at 48x36 this scene is mostly demosaic edges, so its ratios are not compared here).
set -euo pipefail
src="${RELIGHT_SOURCE_DIR:?}"
bin="${RELIGHT_BIN:?}"
tmp="$(mktemp -d)"; [ -n "${KEEP:-}" ] && echo "$tmp"
trap '[ -n "${KEEP:-}" ] || rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
"$bin" synth --kind office_room --raw --size 48x36 --out "$tmp/cap" --probe-width 32 \
  --ball-size 16 > "$tmp/synth.txt"
base="$tmp/cap/capture.yaml"
with_camera() {  # $1: the camera line, $2: output manifest
  sed "s#^conditions:#$1\nconditions:#" "$base" > "$2"
}
for wb in "camera: {white_balance: as_shot}" "camera: {white_balance: daylight}" \
          "camera: {response: linear, white_balance: none}" "camera: {white_balance: [2, 1, 1.5]}"; do
  with_camera "$wb" "$tmp/cap/ok.yaml"
  "$bin" validate "$tmp/cap/ok.yaml" > "$tmp/v.txt" 2>&1 || { cat "$tmp/v.txt"; fail "refused: $wb"; }
done
check_refused() {  # $1: camera line, $2: expected message (grep -E)
  with_camera "$1" "$tmp/cap/bad.yaml"
  if "$bin" validate "$tmp/cap/bad.yaml" > "$tmp/v.txt" 2>&1; then fail "accepted: $1"; fi
  grep -Eq "bad.yaml:[0-9]+:[0-9]+: $2" "$tmp/v.txt" || { cat "$tmp/v.txt"; fail "message for: $1"; }
}
check_refused "camera: {white_balance: tungsten}" "camera.white_balance: .*as_shot"
check_refused "camera: {white_balance: [1, 0, 1]}" "camera.white_balance\[1\]: "
check_refused "camera: {white_balance: [1, 1]}" "camera.white_balance: expected as_shot, daylight, none or multipliers"
# The setting reaches the hdr_merge node and its JSON.
id="$(/usr/bin/python3 -c "import json,sys; print(list(json.load(open(sys.argv[1]))['conditions'])[0])" "$tmp/cap/truth/office_room.json")"
for wb in as_shot none; do
  with_camera "camera: {white_balance: $wb}" "$tmp/cap/$wb.yaml"
  "$bin" run "$src/pipelines/office_room.yaml" --capture "$tmp/cap/$wb.yaml" --cache "$tmp/cache" \
    --no-report --node "hdr/$id" --materialise "$tmp/m_$wb" > "$tmp/run.txt" 2>&1 ||
    { cat "$tmp/run.txt"; fail "run with white_balance $wb"; }
done
/usr/bin/python3 - "$tmp" "$id" <<'PY'
import json, os, struct, sys
tmp, node = sys.argv[1], sys.argv[2]
rec = {}
for wb in ("as_shot", "none"):
    j = json.load(open(os.path.join(tmp, f"m_{wb}", "hdr", node, "hdr_merge.json")))
    w = j["white_balance"]
    assert w["setting"] == wb, w
    assert len(w["brackets"]) >= 2, w
    rec[wb] = w["brackets"][0]["multipliers"]
assert rec["none"] == [1.0, 1.0, 1.0], rec
shot = rec["as_shot"]
assert abs(shot[1] - 1) < 1e-9 and (abs(shot[0] - 1) > 0.05 or abs(shot[2] - 1) > 0.05), shot
print("white balance recorded:", rec)
PY
echo "ok"
