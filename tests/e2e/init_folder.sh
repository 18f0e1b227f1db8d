#!/usr/bin/env bash
# `relight-pipeline init` (issue 19, item 1) from folders of photographs to runs:
#  1. a synthetic office room shot in RAW (synth --raw: 9 conditions x 3 DNG brackets with
#     their exposure and capture time in the metadata, a cropped mirror-ball EXR per
#     condition) copied into one folder as a photographer would have it: init groups the
#     conditions, reads every shutter, finds every ball, leaves no TODO; the manifest validates
#     and the office-room pipeline runs on it without edits;
#  2. a TODO is an error at its line: with one circle replaced by TODO, validate names the
#     line and init's comment, and exits 1;
#  3. the repo's real data: the Memorial brackets (PNG, no EXIF, shutter_times.txt) get their
#     16 shutters from the list, the probe is a TODO (no ball in the pictures); with that
#     line deleted the capture validates. The UW buddha light stage (12 TGA,
#     lights.txt beside them) validates as init writes it. Skipped when the data is absent.
set -euo pipefail
src="${RELIGHT_SOURCE_DIR:?}"
bin="${RELIGHT_BIN:?}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
"$bin" synth --kind office_room --raw --size 48x36 --out "$tmp/synth" --probe-width 64 \
  --ball-size 32 > /dev/null
mkdir "$tmp/photos"
cp "$tmp"/synth/images/*.dng "$tmp"/synth/probes/*_ball.exr "$tmp/photos/"
"$bin" init "$tmp/photos" > "$tmp/init.txt" || { cat "$tmp/init.txt"; exit 1; }
cat "$tmp/init.txt"
grep -q "nothing left to fill in" "$tmp/init.txt"
test "$(grep -c '^  - id: ' "$tmp/photos/capture.yaml")" = 9
test "$(grep -c "# found: RAW metadata exposure time" "$tmp/photos/capture.yaml")" = 27
test "$(grep -c "# found: ball at" "$tmp/photos/capture.yaml")" = 9
! grep -q TODO "$tmp/photos/capture.yaml"
"$bin" validate "$tmp/photos/capture.yaml"
# init never replaces a manifest unless told to.
if "$bin" init "$tmp/photos" > /dev/null 2> "$tmp/again.txt"; then
  echo "init replaced an existing manifest"; exit 1
fi
grep -q "pass --force" "$tmp/again.txt"
cd "$src"
"$bin" run pipelines/office_room.yaml --capture "$tmp/photos/capture.yaml" --out "$tmp/out" \
  --cache "$tmp/cache" --set render.working_resolution=[64,32] --set render.rotations=2 \
  > "$tmp/run.txt" 2>&1 || { cat "$tmp/run.txt"; exit 1; }
tail -n 1 "$tmp/run.txt" | grep -Eq '^ran [0-9]+ of [0-9]+ nodes' || { cat "$tmp/run.txt"; exit 1; }
ls "$tmp/out/frames/tiny_sky/" | grep -c '\.exr$' | grep -qx 2

# 2. A TODO is reported at its line with init's comment.
sed '0,/circle: \[[^]]*\]/s//circle: TODO/' "$tmp/photos/capture.yaml" > "$tmp/photos/todo.yaml"
line=$(grep -n "circle: TODO" "$tmp/photos/todo.yaml" | head -1 | cut -d: -f1)
if "$bin" validate "$tmp/photos/todo.yaml" 2> "$tmp/todo.txt"; then
  echo "a manifest with a TODO validated"; exit 1
fi
grep -q "todo.yaml:$line:[0-9]*: conditions\[0\].probe.circle: still TODO" "$tmp/todo.txt" ||
  { cat "$tmp/todo.txt"; exit 1; }

# 3. Real data.
data="$src/../shared/data"
if [ ! -f "$data/brackets/memorial_debevec/shutter_times.txt" ]; then
  echo "ok (real data absent: part 3 skipped)"
  exit 0
fi
"$bin" init "$data/brackets/memorial_debevec" --out "$tmp/memorial.yaml" > "$tmp/memorial.txt"
test "$(grep -c "# found: shutter_times.txt line" "$tmp/memorial.yaml")" = 16
grep -q "shutter: '32'}  # found: shutter_times.txt line 1" "$tmp/memorial.yaml"
grep -q "shutter: '1/1024'}  # found: shutter_times.txt line 16" "$tmp/memorial.yaml"
if "$bin" validate "$tmp/memorial.yaml" 2> "$tmp/memorial_todo.txt"; then
  echo "memorial validated with its probe TODO"; exit 1
fi
grep -q "probe.circle: still TODO" "$tmp/memorial_todo.txt"
sed -i '/probe: .*circle: TODO/d' "$tmp/memorial.yaml"
"$bin" validate "$tmp/memorial.yaml"  # (office_memorial.sh runs this merge: not repeated here)
grep -q "^  - id: memorial  # found:" "$tmp/memorial.yaml"
"$bin" init "$data/reflectance/uw_psm/psmImages/buddha" --kind light_stage \
  --out "$tmp/buddha.yaml" > "$tmp/buddha.txt"
grep -q "directions: '.*lights.txt'  # found: 12 directions" "$tmp/buddha.yaml"
grep -q "object_mask: .*buddha.mask.tga" "$tmp/buddha.yaml"
"$bin" validate "$tmp/buddha.yaml"
echo ok
