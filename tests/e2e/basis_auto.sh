#!/usr/bin/env bash
# stages.basis.kind=auto on a small synthetic light stage (12 lights, no ground truth): the
# `basis` stage scores every candidate by leave-one-light-out, basis_choice.json lists them
# all and names the lowest, relight_basis relights with that model, and its voronoi score
# agrees with the evaluate stage's nearest-light leave-one-light-out (a separate
# implementation, on every pixel instead of a sample). A model the lights cannot determine
# (ptm, 6 terms, from 5 lights) fails with a clear error and exit 1 (issue 18).
set -euo pipefail
src="${RELIGHT_SOURCE_DIR:?}"
bin="${RELIGHT_BIN:?}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cd "$src"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$bin" synth --kind light_stage --lights 12 --size 48x32 --out "$tmp/cap" > /dev/null
sed -i '/^ground_truth:/,/^  scene:/d' "$tmp/cap/capture.yaml"
"$bin" run pipelines/light_stage.yaml --capture "$tmp/cap/capture.yaml" --out "$tmp/out" \
  --cache "$tmp/cache" --set stages.basis.kind=auto --set render.rotations=2 \
  --set outputs.video=no > "$tmp/log.txt" 2>&1 || { cat "$tmp/log.txt"; fail "auto run"; }
[ -s "$tmp/out/frames/tiny_sky/0001.exr" ] || fail "no relit frames"
/usr/bin/python3 - "$tmp/out" <<'PY'
import json, math, sys
out = sys.argv[1]
c = json.load(open(f"{out}/basis_choice.json"))
used = json.load(open(f"{out}/basis_used.json"))
lolo = json.load(open(f"{out}/leave_one_light_out.json"))["leave_one_light_out"]
names = [x["name"] for x in c["candidates"]]
assert names == ["voronoi", "lambertian", "ptm", "hsh1", "hsh2", "hsh3", "rbf"], names
scored = {x["name"]: x["error"] for x in c["candidates"] if "error" in x}
for x in c["candidates"]:
    assert "error" in x or x.get("skipped"), x
for v in scored.values():
    assert math.isfinite(v) and 0 < v < 10, scored
assert c["method"] == "leave-one-light-out", c["method"]
best = min(scored, key=scored.get)
assert c["chosen"] == best, (c["chosen"], scored)
assert c["summary"].startswith(best + " chosen: LOLO"), c["summary"]
assert used["name"] == best, used
nearest = lolo["nearest"]["summary"]["mean_relative_rmse"]
assert abs(scored["voronoi"] - nearest) <= 0.15 * nearest, (scored["voronoi"], nearest)
print(f"basis auto: {c['summary']} (evaluate's nearest LOLO {nearest:.3f})")
PY
grep -q '"basis"' "$tmp/out/run.json" || fail "run.json lacks the basis decision"
for m in voronoi lambertian ptm hsh1 hsh2 hsh3 rbf; do
  grep -q "<tr[^>]*><td>$m</td>" "$tmp/out/report.html" || fail "report.html lacks candidate $m"
done
grep -q 'id="basis-summary">[a-z0-9]* chosen: LOLO' "$tmp/out/report.html" ||
  fail "report.html lacks the choice's summary"

"$bin" synth --kind light_stage --lights 5 --size 32x24 --out "$tmp/cap5" > /dev/null
sed -i '/^ground_truth:/,/^  scene:/d' "$tmp/cap5/capture.yaml"
set +e
"$bin" run pipelines/light_stage.yaml --capture "$tmp/cap5/capture.yaml" --out "$tmp/out5" \
  --cache "$tmp/cache" --set stages.basis.kind=ptm --set render.rotations=2 \
  --set outputs.video=no > "$tmp/log5.txt" 2>&1
rc=$?
set -e
[ "$rc" = 1 ] || { cat "$tmp/log5.txt"; fail "ptm on 5 lights: exit $rc, expected 1"; }
grep -q "fit_ptm: the 5 light directions determine only 5 of the 6 ptm terms" "$tmp/log5.txt" ||
  grep -q "fit_ptm: the 5 lights determine only" "$tmp/log5.txt" ||
  { cat "$tmp/log5.txt"; fail "no clear error for ptm on 5 lights"; }
echo "ok"
