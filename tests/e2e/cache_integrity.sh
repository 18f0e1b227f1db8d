#!/usr/bin/env bash
# Cache integrity (issue 17, item 1) on a small synthetic light-stage capture: one byte flipped
# in, and separately a truncation of, every kind of cached object (EXR, PNG, JSON, .rla arrays
# and stacks, and a file of each type inside folder objects such as frames/), with the mtime
# kept. Every following run exits 0, warns naming the node, and publishes outputs identical to
# a clean run's (0 damaged publications). Then: a damaged object survives neither `clean` nor
# `--force` (the recomputed bytes replace it), and `verify` finds, names and evicts damage.
set -euo pipefail
src="${RELIGHT_SOURCE_DIR:?}"
bin="${RELIGHT_BIN:?}"
tmp="$(mktemp -d)"
trap 'chmod -R u+w "$tmp" 2>/dev/null; rm -rf "$tmp"' EXIT
cd "$src"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$bin" synth --kind light_stage --lights 12 --size 24 --out "$tmp/cap" > /dev/null
sed -i '/^ground_truth:/,/^  scene:/d' "$tmp/cap/capture.yaml"  # no slow truth nodes here
run() {  # run CACHE OUT [args...]: must exit 0
  local cache=$1 out=$2
  shift 2
  "$bin" run pipelines/light_stage.yaml --capture "$tmp/cap/capture.yaml" --out "$out" \
    --cache "$cache" --set render.rotations=2 --no-report -j 2 "$@" > "$tmp/log.txt" 2>&1 \
    || { cat "$tmp/log.txt"; fail "run $* exited non-zero"; }
}
same() { diff -r -x run.json "$tmp/ref" "$1" > /dev/null; }
damage() {  # damage FILE flip|cut: keeps the mtime
  local f=$1 how=$2
  chmod u+w "$f"
  local m size
  m=$(stat -c %y "$f")
  size=$(stat -c %s "$f")
  if [ "$how" = cut ]; then
    truncate -s $((size / 2)) "$f"
  else
    local off=$((size / 2))
    local byte
    byte=$(od -An -tu1 -j "$off" -N1 "$f" | tr -d ' ')
    printf "$(printf '\\%03o' $((byte ^ 1)))" | dd of="$f" bs=1 seek="$off" conv=notrunc status=none
  fi
  touch -d "$m" "$f"
}

run "$tmp/base" "$tmp/ref"
[ -s "$tmp/ref/leave_one_light_out.json" ] || fail "the clean run published no metrics"

# Targets: every file object, and one file of each type inside each folder object.
targets=()
for o in "$tmp"/base/objects/*; do
  if [ -d "$o" ]; then
    declare -A seen=()
    for f in "$o"/*; do
      ext=${f##*.}
      [ -n "${seen[$ext]:-}" ] && continue
      seen[$ext]=1
      targets+=("${f#"$tmp"/base/}")
    done
    unset seen
  else
    targets+=("${o#"$tmp"/base/}")
  fi
done
kinds=$(printf '%s\n' "${targets[@]}" | sed 's/.*\.//' | sort -u | tr '\n' ' ')
for k in exr png json rla; do [[ " $kinds" == *" $k "* ]] || fail "no $k object to damage ($kinds)"; done
folders=$(find "$tmp/base/objects" -mindepth 1 -maxdepth 1 -type d | wc -l)
[ "$folders" -ge 2 ] || fail "expected folder objects (frames/, relit/), found $folders"

caught=0
for t in "${targets[@]}"; do
  for how in flip cut; do
    rm -rf "$tmp/c" "$tmp/o"
    cp -a "$tmp/base" "$tmp/c"
    cp -a "$tmp/ref" "$tmp/o"
    rm -rf "$tmp/o/frames" "$tmp/o"/*.json  # publishing must place every output again
    damage "$tmp/c/$t" $how
    run "$tmp/c" "$tmp/o"
    grep -q "^warning: node '.*its cached output '.*' was damaged" "$tmp/log.txt" \
      || { cat "$tmp/log.txt"; fail "$how $t: no warning naming the node"; }
    same "$tmp/o" || fail "$how $t: a damaged object was published (outputs differ from a clean run)"
    "$bin" verify --cache "$tmp/c" > "$tmp/verify.txt" \
      || { cat "$tmp/verify.txt"; fail "$how $t: the cache still holds damage after the rerun"; }
    caught=$((caught + 1))
  done
done
echo "damaged objects caught: $caught (${#targets[@]} objects of kinds: $kinds; flipped and truncated)"

# A damaged stack that a decoder would reject: `clean`, then a run, recovers.
stack=$(python3 -c "import json,glob
for p in glob.glob('$tmp/base/nodes/*.json'):
    r=json.load(open(p))
    if r['id']=='stack': print(r['outputs']['stack.rla'])")
[ -n "$stack" ] || fail "no stack object"
rm -rf "$tmp/c" "$tmp/o"
cp -a "$tmp/base" "$tmp/c"
damage "$tmp/c/objects/$stack" cut
"$bin" clean --cache "$tmp/c" > /dev/null
run "$tmp/c" "$tmp/o"
same "$tmp/o" || fail "after clean: outputs differ from a clean run"
# --force stack: the recomputed bytes replace the damaged object (they hash to its name).
damage "$tmp/c/objects/$stack" flip
run "$tmp/c" "$tmp/o" --force stack
same "$tmp/o" || fail "after --force: outputs differ from a clean run"
cmp -s "$tmp/c/objects/$stack" "$tmp/base/objects/$stack" || fail "--force kept the damaged stack"

# verify: names the nodes, evicts, exits 1; then the cache is clean and the run recomputes.
damage "$tmp/c/objects/$stack" flip
damage "$(ls -d "$tmp"/c/objects/*/ | head -1)$(ls "$(ls -d "$tmp"/c/objects/*/ | head -1)" | head -1)" cut
rc=0
"$bin" verify --cache "$tmp/c" > "$tmp/verify.txt" || rc=$?
[ $rc -eq 1 ] || { cat "$tmp/verify.txt"; fail "verify on a damaged cache exited $rc, expected 1"; }
grep -q "^warning: node 'stack' (stack): cached output 'stack.rla' is damaged" "$tmp/verify.txt" \
  || { cat "$tmp/verify.txt"; fail "verify did not name the stack node"; }
grep -Eq '^verify: [0-9]+ objects checked \([0-9.]+ MB\), 2 damaged, 2 evicted$' "$tmp/verify.txt" \
  || { cat "$tmp/verify.txt"; fail "verify summary line"; }
"$bin" verify --cache "$tmp/c" | grep -Eq ', 0 damaged, 0 evicted$' || fail "second verify found damage"
run "$tmp/c" "$tmp/o"
same "$tmp/o" || fail "after verify: outputs differ from a clean run"
echo "cache integrity: ok"
