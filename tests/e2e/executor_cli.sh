#!/usr/bin/env bash
# The executor verbs on the sample capture and pipeline. They are listed in --help only once a
# pipeline kind can be planned; then: a first run runs every node, a second says "no work to
# do.", `status` names a --set change as "params changed", `dag` prints DOT, and `clean`
# keeps the current results.
set -euo pipefail
die() { echo "FAIL: $*" >&2; exit 1; }
help=$("$RELIGHT_BIN" --help)
listed() { grep -qE "^ +$1( |$)" <<<"$help"; }
if ! listed run; then
  for v in status dag clean; do listed $v && die "'$v' is listed in --help but 'run' is not"; done
  echo "skip: no pipeline kind can be planned yet; run/status/dag/clean are (rightly) not listed"
  exit 0
fi
for v in status dag clean; do listed $v || die "'run' is listed in --help but '$v' is not"; done
work=$(mktemp -d)
trap 'chmod -R u+w "$work" 2>/dev/null; rm -rf "$work"' EXIT
cd "${RELIGHT_SOURCE_DIR:?}"
P=pipelines/sample.yaml
C=captures/sample/capture.yaml
run() { "$RELIGHT_BIN" run $P --capture $C --cache "$work/cache" --out "$work/out" "$@"; }

if ! run >"$work/run1.log" 2>&1; then
  if grep -q "unknown pipeline kind 'office_room'" "$work/run1.log"; then
    echo "skip: $P is an office_room pipeline, which cannot be planned yet"
    exit 0
  fi
  die "first run failed: $(cat "$work/run1.log")"
fi
last=$(tail -n 1 "$work/run1.log")
[[ $last =~ ^ran\ ([0-9]+)\ of\ ([0-9]+)\ nodes\ \(0\ cached\)\ in\ [0-9]+\.[0-9]\ s$ ]] \
  || die "unexpected last line of the first run: '$last'"
total=${BASH_REMATCH[2]}
[ "${BASH_REMATCH[1]}" = "$total" ] || die "the first run did not run every node: '$last'"
[ -f "$work/out/run.json" ] || die "no run.json"

run >"$work/run2.log"
grep -qx 'no work to do.' "$work/run2.log" || die "second run was not a no-op: $(cat "$work/run2.log")"
[ "$(tail -n 1 "$work/run2.log" | sed 's/ in .*//')" = "ran 0 of $total nodes ($total cached)" ] \
  || die "unexpected last line of the second run: $(tail -n 1 "$work/run2.log")"

"$RELIGHT_BIN" status $P --capture $C --cache "$work/cache" | grep -qx 'no work to do.' \
  || die "status after a complete run is not 'no work to do.'"
"$RELIGHT_BIN" status $P --capture $C --cache "$work/cache" --set render.rotations=8 \
  >"$work/status.log"
grep -q ': params changed (' "$work/status.log" || die "status does not explain --set: $(cat "$work/status.log")"
"$RELIGHT_BIN" run $P --capture $C --cache "$work/cache" --out "$work/out" --dry-run \
  --set render.rotations=8 >"$work/dry.log"
grep -q '^would run ' "$work/dry.log" || die "dry run shows nothing to run: $(cat "$work/dry.log")"

"$RELIGHT_BIN" dag $P --capture $C --format dot >"$work/dag.dot"
head -n 1 "$work/dag.dot" | grep -qx 'digraph relight {' || die "dag --format dot is not DOT"
"$RELIGHT_BIN" clean --cache "$work/cache" | grep -q ': removed ' || die "clean printed no report"
run >"$work/run3.log"
grep -qx 'no work to do.' "$work/run3.log" || die "clean dropped current results: $(cat "$work/run3.log")"
echo "ok: $total nodes"
