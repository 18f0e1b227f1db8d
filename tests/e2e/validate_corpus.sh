#!/usr/bin/env bash
# `relight-pipeline validate` as users run it: exact messages on stderr for every broken
# manifest of the corpus (run from inside its folder, so FILE is the name as typed), exit 1;
# `FILE: ok` on stdout and exit 0 for valid ones; several files at once; --set overrides.
set -uo pipefail
: "${RELIGHT_BIN:?}" "${RELIGHT_SOURCE_DIR:?}"
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

cd "$RELIGHT_SOURCE_DIR/tests/manifests/invalid" || exit 1
n=0
for f in *.yaml; do
  n=$((n + 1))
  want=$(cat "${f%.yaml}.expected")
  "$RELIGHT_BIN" validate "$f" >"$tmp/out" 2>"$tmp/err"
  rc=$?
  got=$(cat "$tmp/err")
  [ "$rc" -eq 1 ] || fail "$f: exit $rc, expected 1"
  [ -s "$tmp/out" ] && fail "$f: printed on stdout: $(cat "$tmp/out")"
  if [[ "$want" == *IOMSG* ]]; then
    # io's own wording of "not an image" is pinned by io's tests; ours is the prefix.
    [[ "$got" == "${want%%IOMSG*}"* ]] || fail "$f: got '$got', expected '${want}'"
  else
    [ "$got" == "$want" ] || fail "$f:
  got:      $got
  expected: $want"
  fi
done
[ "$n" -ge 30 ] || fail "only $n broken manifests in the corpus"

cd "$RELIGHT_SOURCE_DIR/tests/manifests/valid" || exit 1
for f in *.yaml; do
  out=$("$RELIGHT_BIN" validate "$f" 2>"$tmp/err")
  rc=$?
  [ "$rc" -eq 0 ] || fail "$f: exit $rc: $(cat "$tmp/err")"
  [ "$out" == "$f: ok" ] || fail "$f: stdout '$out', expected '$f: ok'"
done

# Several files: every one is reported, the exit code says whether all were valid.
out=$("$RELIGHT_BIN" validate capture_minimal.yaml ../invalid/iso_string.yaml pipeline_office.yaml 2>"$tmp/err")
rc=$?
[ "$rc" -eq 1 ] || fail "mixed files: exit $rc, expected 1"
[ "$out" == $'capture_minimal.yaml: ok\npipeline_office.yaml: ok' ] || fail "mixed files: stdout '$out'"
grep -q "^../invalid/iso_string.yaml:8:10: conditions\[0\].iso: expected a number" "$tmp/err" ||
  fail "mixed files: stderr '$(cat "$tmp/err")'"

# --set is checked like a value written in the file.
"$RELIGHT_BIN" validate pipeline_office.yaml --set render.rotations=0 >/dev/null 2>"$tmp/err"
[ "$?" -eq 1 ] || fail "--set render.rotations=0 accepted"
[ "$(cat "$tmp/err")" == "--set render.rotations=0: render.rotations: expected an integer in [1, 100000], found 0" ] ||
  fail "--set message: $(cat "$tmp/err")"
"$RELIGHT_BIN" validate pipeline_office.yaml --set rendr.rotations=4 >/dev/null 2>"$tmp/err"
[ "$(cat "$tmp/err")" == "pipeline_office.yaml: --set rendr.rotations=4: no key 'rendr' under the top level, did you mean 'render'?" ] ||
  fail "--set bad path: $(cat "$tmp/err")"
out=$("$RELIGHT_BIN" validate pipeline_office.yaml --set render.rotations=360 2>&1)
[ "$out" == "pipeline_office.yaml: ok" ] || fail "--set render.rotations=360: $out"

# The sample capture in captures/ validates cleanly.
cd "$RELIGHT_SOURCE_DIR" || exit 1
out=$("$RELIGHT_BIN" validate captures/sample/capture.yaml 2>&1)
[ "$out" == "captures/sample/capture.yaml: ok" ] || fail "sample capture: $out"

# A missing manifest is a problem too, not a crash.
"$RELIGHT_BIN" validate "$tmp/none.yaml" >/dev/null 2>"$tmp/err"
[ "$?" -eq 1 ] || fail "missing manifest: wrong exit code"
grep -q "^$tmp/none.yaml: cannot read the manifest" "$tmp/err" || fail "missing manifest: $(cat "$tmp/err")"

if [ "$fails" -gt 0 ]; then
  echo "$fails failure(s)"
  exit 1
fi
echo "validate corpus: $n broken manifests pinned, all valid ones ok"
