#!/usr/bin/env bash
# A run killed with SIGKILL at each fault point of the commit path (writing, flushing and
# renaming objects, node records, id records, the stat cache, published outputs and run.json)
# leaves a consistent cache, and the next run produces bytes identical to an uninterrupted run.
# Done for a run on an empty cache and for an incremental run on a populated one (a stage
# version bump whose output bytes do not change), then by killing a process from outside while
# its stage runs.
source "$(dirname "$0")/executor_lib.inc"

printf 'alpha\nbeta\n' > s.txt
crash_graph() {  # $1 = version of "up", $2 = sleep of "slow" in ms
  cat <<JSON
{"nodes": [
 {"id": "src", "kind": "concat", "inputs": {"in": ["s.txt"]}},
 {"id": "up", "kind": "upper", "version": $1, "inputs": {"in": ["@src:out.txt"]}},
 {"id": "lines", "kind": "split", "inputs": {"in": ["@up:out.txt"]}, "outputs": ["lines/"]},
 {"id": "len", "kind": "sleep", "params": {"ms": ${2:-0}}, "inputs": {"in": ["@src:out.txt"]}}
],
"publish": [{"node": "lines", "output": "lines/", "to": "frames/lines"},
            {"node": "len", "output": "out.txt", "to": "len.txt"}]}
JSON
}
crash_graph 1 > g1.json
crash_graph 2 > g2.json
"$T" run g1.json --cache ref-cache --out ref >/dev/null
cp -a ref-cache base-cache

kills=0
names=""
for phase in fresh incremental; do
  graph=g1.json
  [ $phase = incremental ] && graph=g2.json
  rm -rf c o points.log
  [ $phase = incremental ] && cp -a base-cache c && cp -a ref o
  RELIGHT_FAULT_LOG=$work/points.log "$T" run $graph --cache c --out o --no-fsync >/dev/null
  n=$(wc -l < points.log)
  names="$names $(cut -d' ' -f2 points.log)"
  [ "$n" -ge 15 ] || die "$phase: only $n fault points in a run"
  for k in $(seq 1 "$n"); do
    chmod -R u+w c 2>/dev/null || true
    rm -rf c o
    [ $phase = incremental ] && cp -a base-cache c && cp -a ref o
    rc=0
    RELIGHT_FAULT_KILL_AT=$k "$T" run $graph --cache c --out o --no-fsync >/dev/null 2>&1 || rc=$?
    point=$(sed -n ${k}p points.log)
    [ $rc -eq 137 ] || die "$phase: kill at point $point: exit $rc, expected 137 (SIGKILL)"
    # --verify checks the cache before (right after the kill) and after the rerun.
    "$T" run $graph --cache c --out o --no-fsync --verify >rerun.log 2>&1 \
      || die "$phase: after a kill at point $point: $(cat rerun.log)"
    same_outputs ref o || die "$phase: outputs after a kill at point $point differ from the uninterrupted run"
    if [ $((k % 4)) = 0 ]; then  # the rerun committed everything
      "$T" run $graph --cache c --out o --no-fsync >third.log
      grep -qx 'no work to do.' third.log || die "$phase: kill at $point: cache incomplete after the rerun"
    fi
    kills=$((kills + 1))
  done
done
distinct=$(printf '%s\n' $names | sort -u | wc -l)
[ "$kills" -ge 20 ] || die "only $kills kill points"
[ "$distinct" -ge 10 ] || die "only $distinct distinct kinds of fault point"

# Killed from outside while a stage runs: no half-written entry, identical bytes after.
rm -rf c o
crash_graph 1 5000 > g3.json
"$T" run g3.json --cache c --out o >/dev/null & pid=$!
for _ in $(seq 50); do [ -n "$(ls c/tmp 2>/dev/null)" ] && break; sleep 0.05; done
sleep 0.2
kill -9 $pid; wait $pid 2>/dev/null || true
[ -n "$(ls c/tmp)" ] || die "expected the killed stage's temporary folder in tmp/"
crash_graph 1 > g3.json
"$T" run g3.json --cache c --out o --verify >/dev/null || die "rerun after killing a running stage failed"
[ -z "$(ls c/tmp)" ] || die "tmp/ was not wiped by the next run"
same_outputs ref o || die "outputs differ after killing a running stage"
echo "ok: $kills kills at $distinct kinds of fault point left a consistent cache and identical outputs"
