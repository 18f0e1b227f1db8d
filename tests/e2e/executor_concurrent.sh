#!/usr/bin/env bash
# Two runs at once on one cache never corrupt it: the second waits for the lock (saying so),
# then finds the work done; runs of different graphs interleave safely; a run with
# --lock-timeout 0 fails at once with a message naming the lock. Also: --jobs 1 and --jobs 2
# publish identical bytes.
source "$(dirname "$0")/executor_lib.inc"

make_graph k 400 > g1.json
make_graph q 400 > g2.json
"$T" run g1.json --cache c --out o1 >a.log & a=$!
sleep 0.15
"$T" run g1.json --cache c --out o2 >b.log & b=$!
wait $a || die "first run failed: $(cat a.log)"
wait $b || die "second run failed: $(cat b.log)"
grep -q 'waiting for the cache lock c/lock (held by pid ' b.log || die "second run did not say it waits: $(cat b.log)"
grep -qx 'no work to do.' b.log || die "second run redid work: $(cat b.log)"
same_outputs o1 o2 || die "two concurrent runs published different outputs"
"$T" verify --cache c >/dev/null || die "cache inconsistent after concurrent runs"

# Different graphs, several rounds, all at once.
for round in 1 2 3; do
  pids=""
  for g in g1 g2 g1 g2; do
    "$T" run $g.json --cache c --out out-$g-$round-$RANDOM --jobs 2 >/dev/null & pids="$pids $!"
  done
  for p in $pids; do wait $p || die "a concurrent run failed in round $round"; done
  "$T" verify --cache c >/dev/null || die "cache inconsistent after round $round"
done

# A run that may not wait fails with a clear message.
"$T" run g2.json --cache c --out o3 --force sleep >/dev/null & a=$!
sleep 0.15
rc=0
"$T" run g1.json --cache c --out o4 --lock-timeout 0 >/dev/null 2>err.log || rc=$?
wait $a
[ $rc -eq 1 ] || die "expected exit 1 from a run that may not wait, got $rc"
grep -q "relight-testexec: error: c/lock: the cache is locked by another run (pid [0-9]*); gave up after 0 s (--lock-timeout)" err.log \
  || die "unexpected lock message: $(cat err.log)"

# --jobs 1 and --jobs 2 give identical bytes.
make_graph k 50 > g4.json
"$T" run g4.json --cache j1 --out oj1 --jobs 1 >/dev/null
"$T" run g4.json --cache j2 --out oj2 --jobs 2 >/dev/null
same_outputs oj1 oj2 || die "--jobs 1 and --jobs 2 published different outputs"
diff <(ls j1/nodes) <(ls j2/nodes) >/dev/null || die "--jobs 1 and --jobs 2 computed different node keys"
echo "ok"
