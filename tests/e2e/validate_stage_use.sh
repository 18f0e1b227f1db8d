#!/usr/bin/env bash
# A stages.<kind> section the pipeline does not use, or a key no planner or stage reads, is an
# error at its FILE:LINE:COL from `validate` and from `run` (exit 1), never silently dropped.
set -uo pipefail
: "${RELIGHT_BIN:?}" "${RELIGHT_SOURCE_DIR:?}"
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp" || exit 1
cp "$RELIGHT_SOURCE_DIR/pipelines/envmaps/tiny_sky.hdr" env.hdr
cat > ff.yaml <<'YAML'
pipeline: free_form
stages:
  stack: {precision: f32}
  lighting_basis: {threshold: 0.5}
render:
  envmaps: [env.hdr]
YAML
"$RELIGHT_BIN" validate ff.yaml >out 2>err
[ "$?" -eq 1 ] || fail "validate: exit $?, expected 1"
grep -q "^ff.yaml:4:3: stages.lighting_basis is not used by pipeline free_form" err ||
  fail "validate message: $(cat err)"
"$RELIGHT_BIN" synth --kind light_stage --lights 4 --size 16 --out cap >/dev/null || fail "synth"
"$RELIGHT_BIN" run ff.yaml --capture cap/capture.yaml --cache c --out o >out 2>err
[ "$?" -eq 1 ] || fail "run: exit $?, expected 1"
grep -q "ff.yaml:4:3: stages.lighting_basis is not used by pipeline free_form" err ||
  fail "run message: $(cat err)"
# A used section's keys are the kind's user parameters.
cat > ls.yaml <<'YAML'
pipeline: light_stage
stages:
  stack: {precision: f32}
render:
  envmaps: [env.hdr]
YAML
"$RELIGHT_BIN" validate ls.yaml >out 2>err || fail "validate ls.yaml: $(cat err)"
[ "$(cat out)" == "ls.yaml: ok" ] || fail "validate ls.yaml stdout: $(cat out)"
[ "$fails" -eq 0 ] && echo "validate_stage_use: ok"
exit "$fails"
