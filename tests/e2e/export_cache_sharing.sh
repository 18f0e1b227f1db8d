#!/usr/bin/env bash
# What a workflow engine's jobs (see `export`) need from the cache, with the toy-stage driver:
#   - `run --node` runs share the cache: two at once both proceed (shared lock) and neither
#     wipes the other's temporary folder, while a whole run (exclusive lock) must wait for them,
#     and a --node run waits for a whole run;
#   - a published folder is replaced as a whole: when a rerun writes fewer files (e.g. fewer
#     rotations), the extra ones of the earlier run are gone, while a file that another
#     publication puts inside that folder stays.
source "$(dirname "$0")/executor_lib.inc"

cat > g.json <<'JSON'
{"nodes": [
 {"id": "src", "kind": "concat", "inputs": {"in": ["a.txt", "b.txt"]}},
 {"id": "lines", "kind": "split", "inputs": {"in": ["@src:out.txt"]}, "outputs": ["lines/"]},
 {"id": "len", "kind": "length", "inputs": {"in": ["@src:out.txt"]}},
 {"id": "s1", "kind": "sleep", "params": {"ms": 2000, "text": "one"}},
 {"id": "s2", "kind": "sleep", "params": {"ms": 300, "text": "two"}},
 {"id": "both", "kind": "concat", "inputs": {"a": ["@s1:out.txt", "@s2:out.txt"]}}
],
"publish": [{"node": "len", "output": "out.txt", "to": "frames/lines/length.txt"},
            {"node": "lines", "output": "lines/", "to": "frames/lines"}]}
JSON

# --- Concurrent --node runs on one cache.
wait_running() {  # until a stage's temporary folder appears in the cache
  for _ in $(seq 100); do [ -n "$(ls c/tmp 2>/dev/null)" ] && return 0; sleep 0.05; done
  die "no stage started"
}
"$T" run g.json --cache c --node s1 > s1.log 2>&1 & p1=$!
wait_running
"$T" run g.json --cache c --node s2 --lock-timeout 0 > s2.log 2>&1 ||
  die "a --node run could not share the cache with another --node run: $(cat s2.log)"
rc=0
"$T" run g.json --cache c --out o --lock-timeout 0 > whole.log 2>&1 || rc=$?
[ $rc -eq 1 ] || die "a whole run did not wait for a running --node run (exit $rc): $(cat whole.log)"
grep -q "the cache is locked by another run (another process)" whole.log ||
  die "unexpected lock message: $(cat whole.log)"
kill -0 $p1 2> /dev/null || die "s1 finished before the checks ran (the test's timing is off)"
wait $p1 || die "the first --node run failed (its temporary folder wiped?): $(cat s1.log)"
"$T" run g.json --cache c --node both > both.log 2>&1 || die "--node both: $(cat both.log)"
"$T" verify --cache c > /dev/null || die "cache inconsistent after concurrent --node runs"
# A whole run holds the cache exclusively: a --node run may not start meanwhile.
cat > slow.json <<'JSON'
{"nodes": [{"id": "z", "kind": "sleep", "params": {"ms": 1500, "text": "z"}}], "publish": []}
JSON
"$T" run slow.json --cache c > slow.log 2>&1 & p2=$!
wait_running
rc=0
"$T" run g.json --cache c --node len --lock-timeout 0 > len.log 2>&1 || rc=$?
[ $rc -eq 1 ] || die "a --node run started while a whole run held the cache (exit $rc)"
grep -q "the cache is locked by another run (pid $p2)" len.log || die "unexpected: $(cat len.log)"
wait $p2 || die "the whole run failed: $(cat slow.log)"
"$T" run g.json --cache c --out o > whole2.log || die "whole run after the --node runs failed"
grep -q "ran 3 of 6 nodes (3 cached)" whole2.log || die "expected lines, len, and nothing else to run... $(cat whole2.log)"

# --- A published folder is replaced as a whole.
printf 'alpha\nbeta\ngamma\n' > a.txt
printf 'one\n' > b.txt
"$T" run g.json --cache c --out o > /dev/null
[ -s o/frames/lines/3.txt ] || die "4 lines: expected o/frames/lines/0..3.txt"
[ -s o/frames/lines/length.txt ] || die "length.txt not published inside the folder"
touch -d '2001-01-01' o/frames/lines/0.txt
printf 'alpha\n' > a.txt
"$T" run g.json --cache c --out o > /dev/null
[ "$(cd o/frames/lines && ls | sort | tr '\n' ' ')" = "0.txt 1.txt length.txt " ] ||
  die "after 4 -> 2 lines the folder holds: $(ls o/frames/lines)"
[ "$(cat o/frames/lines/length.txt)" = "10" ] || die "length.txt: $(cat o/frames/lines/length.txt)"
[ "$(stat -c %Y o/frames/lines/0.txt)" = "$(date -d 2001-01-01 +%s)" ] ||
  die "an unchanged published file was rewritten (mtime changed)"
ls o/frames | grep -q '\.tmp\.' && die "temporary folders left beside the published folder"
# A fresh run on another cache publishes the same bytes.
"$T" run g.json --cache c2 --out o2 > /dev/null
same_outputs o o2 || die "the replaced folder differs from a fresh run's"
echo "ok"
