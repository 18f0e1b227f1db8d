#!/usr/bin/env bash
# `export --format snakemake` on two small synthetic light-stage captures (one name, so the
# second is prefixed) and two env maps, run by Debian's snakemake (--cores 2) against one shared
# cache (issue 8):
#   - the published outputs are byte-identical to native `run`s on a separate cache;
#   - a second snakemake run does nothing (and nothing after the reruns below);
#   - after a param change in the pipeline file (no new export) and after a re-export with
#     --set, snakemake plans exactly the nodes the native executor would (run --dry-run: would
#     run + may run), runs them, and the outputs are again identical, with no frames left over
#     from the longer rotation in the published folders (native and snakemake alike);
#   - a change of the graph's shape without a new export is refused, naming the fix.
# Skips when snakemake is not installed (scripts/setup installs it).
set -euo pipefail
src="${RELIGHT_SOURCE_DIR:?}"
bin="${RELIGHT_BIN:?}"
if ! command -v snakemake > /dev/null; then
  echo "SKIP: snakemake is not installed (scripts/setup installs Debian's snakemake)"
  exit 0
fi
tmp="$(mktemp -d)"
trap 'chmod -R u+w "$tmp" 2>/dev/null; rm -rf "$tmp"' EXIT
cd "$tmp"
fail() { echo "FAIL: $*" >&2; exit 1; }

# Two captures of one name (the second's rules and outputs get a prefix), differing in their
# pictures (another seed).
seed=1
for c in a b; do
  "$bin" synth --kind light_stage --lights 32 --size 64x48 --seed $seed --out "$tmp/cap_$c" > /dev/null
  sed -i '/^ground_truth:/,/^  scene:/d' "$tmp/cap_$c/capture.yaml"
  seed=7
done
name=$(sed -n 's/^capture: *//p' "$tmp/cap_a/capture.yaml")
[ -n "$name" ] || fail "no capture name in the synthetic manifest"

sed -e "s#envmaps: \[envmaps/tiny_sky.hdr\]#envmaps: [$src/pipelines/envmaps/tiny_sky.hdr, $src/captures/envmaps/studio_small_03_256.hdr]#" \
  -e 's/rotations: 24/rotations: 4/' -e 's/video: auto/video: false/' \
  "$src/pipelines/light_stage.yaml" > "$tmp/ls.yaml"
grep -q "studio_small_03_256" "$tmp/ls.yaml" || fail "could not set two env maps in the pipeline"
grep -q "rotations: 4" "$tmp/ls.yaml" || fail "could not set 4 rotations"

native() {  # native run of capture $1 into native/$1, extra args after
  local c=$1
  shift
  "$bin" run "$tmp/ls.yaml" --capture "$tmp/cap_$c/capture.yaml" --cache "$tmp/ncache" \
    --out "$tmp/native/$c" "$@" > "$tmp/native_$c.log" 2>&1 ||
    { cat "$tmp/native_$c.log"; fail "native run of $c $*"; }
}
native_plan() {  # node ids a native run of capture $1 would (or may) run, sorted
  local c=$1
  shift
  "$bin" run "$tmp/ls.yaml" --capture "$tmp/cap_$c/capture.yaml" --cache "$tmp/ncache" \
    --dry-run "$@" | sed -n 's/^\(would\|may\) run [a-z_]* \([^:]*\):.*/\2/p' | sort
}
export_snakefile() {
  "$bin" export "$tmp/ls.yaml" --capture "$tmp/cap_a/capture.yaml" \
    --capture "$tmp/cap_b/capture.yaml" --cache "$tmp/scache" --out "$tmp/smk" \
    --format snakemake "$@" > "$tmp/Snakefile" || fail "export $*"
}
smk() { snakemake -s "$tmp/Snakefile" -d "$tmp/wd" --cores 2 "$@"; }
smk_dry() { smk -n -p > "$tmp/plan.txt" 2>&1 || { cat "$tmp/plan.txt"; fail "snakemake -n"; }; }
smk_plan() {  # node ids in the last smk_dry for capture $1 (from the planned shell commands)
  { grep -- "--capture $tmp/cap_$1/capture.yaml" "$tmp/plan.txt" || true; } |
    sed -n 's/.* --node \([^ ]*\) .*/\1/p' | tr -d "'" | sort
}
same_outputs() {  # native/$1 vs snakemake's folder $2
  diff -r -x run.json -x report.html "$tmp/native/$1" "$tmp/smk/$2" > "$tmp/diff.txt" ||
    { head -n 20 "$tmp/diff.txt"; fail "$3: snakemake's outputs for capture $1 differ from a native run"; }
}

t0=$(date +%s.%N)
native a
native b
t1=$(date +%s.%N)
export_snakefile
grep -q "^rule n_${name}__stack:" "$tmp/Snakefile" || fail "no rule for capture a's stack node"
grep -q "^rule n_${name}_2__stack:" "$tmp/Snakefile" || fail "the second capture's rules are not prefixed"
rules=$(grep -c '^rule n_' "$tmp/Snakefile")
nodes_a=$(grep -o '^ran [0-9]* of [0-9]*' "$tmp/native_a.log" | awk '{print $4}')
[ "$rules" = $((2 * nodes_a)) ] || fail "$rules node rules for 2 captures of $nodes_a nodes"
smk > "$tmp/smk1.log" 2>&1 || { tail -n 40 "$tmp/smk1.log"; fail "first snakemake run"; }
t2=$(date +%s.%N)
same_outputs a "$name" "first run"
same_outputs b "${name}_2" "first run"
[ -s "$tmp/smk/$name/frames/tiny_sky/0003.exr" ] || fail "no frame 0003 after the first run"
[ -s "$tmp/smk/${name}_2/frames/studio_small_03_256/0003.png" ] || fail "no png frame for env 2"
awk -v a="$t0" -v b="$t1" -v c="$t2" -v r="$rules" \
  'BEGIN { printf "native runs: %.1f s, snakemake --cores 2: %.1f s (%d node rules)\n", b - a, c - b, r }'

smk > "$tmp/smk2.log" 2>&1 || { tail -n 20 "$tmp/smk2.log"; fail "second snakemake run"; }
grep -q "Nothing to be done" "$tmp/smk2.log" || { tail -n 20 "$tmp/smk2.log"; fail "second snakemake run did work"; }

# 1. A param in the pipeline file changes; the Snakefile is not exported again.
sed -i 's/rotations: 4/rotations: 2/' "$tmp/ls.yaml"
want=$(native_plan a)
[ -n "$want" ] || fail "the native executor plans nothing after rotations 4 -> 2"
! grep -qx "stack" <<< "$want" || fail "native plans the stack after a rotation change: $want"
smk_dry
got=$(smk_plan a)
[ "$got" = "$want" ] || fail "rotations 4 -> 2: snakemake plans [$(echo $got)], native [$(echo $want)]"
[ "$(smk_plan b)" = "$(native_plan b)" ] || fail "rotations 4 -> 2, capture b: plans differ"
echo "rotations 4 -> 2: both rerun $(echo $want | wc -w) of $nodes_a nodes per capture: $(echo $want)"
native a
native b
smk > "$tmp/smk3.log" 2>&1 || { tail -n 40 "$tmp/smk3.log"; fail "snakemake after the param change"; }
same_outputs a "$name" "rotations 4 -> 2"
same_outputs b "${name}_2" "rotations 4 -> 2"
for d in "$tmp/native/a" "$tmp/smk/$name"; do
  [ -s "$d/frames/tiny_sky/0001.exr" ] || fail "$d: frame 0001 missing"
  [ ! -e "$d/frames/tiny_sky/0002.exr" ] && [ ! -e "$d/frames/tiny_sky/0003.png" ] ||
    fail "$d: frames of the 4-rotation run were left in the published folder"
done

# 2. A --set override, exported again.
export_snakefile --set render.rotations=3
want=$(native_plan a --set render.rotations=3)
smk_dry
got=$(smk_plan a)
[ "$got" = "$want" ] || fail "--set rotations=3: snakemake plans [$(echo $got)], native [$(echo $want)]"
[ "$(smk_plan b)" = "$(native_plan b --set render.rotations=3)" ] || fail "--set rotations=3, capture b: plans differ"
native a --set render.rotations=3
native b --set render.rotations=3
smk > "$tmp/smk5.log" 2>&1 || { tail -n 40 "$tmp/smk5.log"; fail "snakemake after --set"; }
same_outputs a "$name" "--set render.rotations=3"
same_outputs b "${name}_2" "--set render.rotations=3"
smk -n > "$tmp/smk6.log" 2>&1 || fail "snakemake -n after --set"
grep -q "Nothing to be done" "$tmp/smk6.log" || fail "snakemake would rerun after --set was done"

# 3. A change of the graph's shape (one env map less) without a new export is refused.
sed -i "s#, $src/captures/envmaps/studio_small_03_256.hdr##" "$tmp/ls.yaml"
rc=0
smk -n > "$tmp/smk7.log" 2>&1 || rc=$?
[ $rc -ne 0 ] || fail "snakemake accepted a Snakefile exported for another graph"
grep -q "export the Snakefile again" "$tmp/smk7.log" || { cat "$tmp/smk7.log"; fail "no 'export again' message"; }
echo "ok"
