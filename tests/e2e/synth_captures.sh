#!/usr/bin/env bash
# `relight-pipeline synth`: tiny captures of every kind are written, their manifests validate
# (JSON Schema, and the `validate` verb), a second run with the same seed gives byte-identical
# files and another seed does not; the sample scenes validate against schemas/scene.schema.json;
# `synth truth` and `synth envmap` write EXRs; user errors exit 1 with a clear message.
set -euo pipefail
BIN=${RELIGHT_BIN:?}
SRC=${RELIGHT_SOURCE_DIR:?}
PY=/usr/bin/python3
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
die() { echo "FAIL: $*" >&2; exit 1; }

check_schema() {  # schema file, yaml files...
  "$PY" - "$@" <<'PYEOF'
import json, sys, yaml, jsonschema
schema = json.load(open(sys.argv[1]))
v = jsonschema.Draft202012Validator(schema)
bad = 0
for f in sys.argv[2:]:
    for e in v.iter_errors(yaml.safe_load(open(f))):
        print(f"{f}: {'/'.join(map(str, e.path))}: {e.message}", file=sys.stderr)
        bad += 1
sys.exit(1 if bad else 0)
PYEOF
}

check_schema "$SRC/schemas/scene.schema.json" "$SRC"/captures/scenes/*.yaml || die "sample scenes do not match scene.schema.json"

has_validate=0
"$BIN" --help 2>/dev/null | grep -q '^ *validate' && has_validate=1

for kind in light_stage office_room free_form; do
  "$BIN" synth --kind $kind --size 48 --lights 9 --conditions 7 --probe-width 32 --ball-size 32 \
    --seed 5 --out "$W/$kind.a" > "$W/$kind.log" || die "synth --kind $kind failed: $(cat "$W/$kind.log")"
  grep -q "^wrote $W/$kind.a/capture.yaml" "$W/$kind.log" || die "$kind: no 'wrote' line: $(cat "$W/$kind.log")"
  head -1 "$W/$kind.a/capture.yaml" | grep -q '^# yaml-language-server: \$schema=.*capture.schema.json$' \
    || die "$kind: capture.yaml does not start with the schema line"
  check_schema "$SRC/schemas/capture.schema.json" "$W/$kind.a/capture.yaml" || die "$kind: capture.yaml fails the schema"
  check_schema "$SRC/schemas/scene.schema.json" "$W/$kind.a/truth/scene.yaml" || die "$kind: truth/scene.yaml fails the schema"
  if [ $has_validate = 1 ]; then
    "$BIN" validate "$W/$kind.a/capture.yaml" > /dev/null || die "$kind: validate rejected the manifest"
  fi
  "$BIN" synth --kind $kind --size 48 --lights 9 --conditions 7 --probe-width 32 --ball-size 32 \
    --seed 5 --out "$W/$kind.b" > /dev/null
  diff -r "$W/$kind.a" "$W/$kind.b" > /dev/null || die "$kind: same seed, different files"
  "$BIN" synth --kind $kind --size 48 --lights 9 --conditions 7 --probe-width 32 --ball-size 32 \
    --seed 6 --out "$W/$kind.c" > /dev/null
  if diff -r "$W/$kind.a" "$W/$kind.c" > /dev/null; then die "$kind: another seed, same files"; fi
done
[ $(ls "$W/light_stage.a/images" | wc -l) = 9 ] || die "light_stage: expected 9 images"
[ $(head -1 "$W/light_stage.a/light_directions.txt") = 9 ] || die "light_stage: directions count line"
[ $(ls "$W/office_room.a/images" | wc -l) = 27 ] || die "office_room: expected 27 brackets"
[ $(ls "$W/free_form.a/images" | wc -l) = 7 ] || die "free_form: expected 7 images"

"$BIN" synth envmap --kind sky --width 64 --out "$W/sky.exr" > /dev/null || die "synth envmap failed"
"$BIN" synth truth --scene "$SRC/captures/scenes/egg.yaml" --envmap "$W/sky.exr" --rotation 90 \
  --size 32 --out "$W/truth.exr" > "$W/truth.log" || die "synth truth failed: $(cat "$W/truth.log")"
[ -s "$W/truth.exr" ] || die "synth truth wrote nothing"

# User errors: exit 1, and the message says what was expected and found.
set +e
"$BIN" synth --kind office_rom --out "$W/x" 2> "$W/err.log"; rc=$?
set -e
[ $rc = 1 ] || die "a misspelt kind exited $rc, expected 1"
grep -q "synth --kind: expected one of light_stage, office_room, free_form, found 'office_rom', did you mean 'office_room'?" "$W/err.log" \
  || die "unexpected message: $(cat "$W/err.log")"
printf 'scene: s\nimage: {width: 8, height: 8}\nobjects: []\n' > "$W/bad.yaml"
set +e
"$BIN" synth --kind light_stage --scene "$W/bad.yaml" --out "$W/y" 2> "$W/err2.log"; rc=$?
set -e
[ $rc = 1 ] || die "a bad scene exited $rc, expected 1"
grep -q "bad.yaml:3:10: objects: expected a list of at least one object, found a list of 0" "$W/err2.log" \
  || die "unexpected message: $(cat "$W/err2.log")"
[ $has_validate = 1 ] || echo "note: the validate verb is not built; manifests were checked by JSON Schema only"
echo "synth e2e ok"
