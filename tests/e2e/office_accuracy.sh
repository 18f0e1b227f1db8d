#!/usr/bin/env bash
# Office-room methods against ground truth (issue 6, items 1 and 3), through `bench office`
# (synthetic office capture with ground truth -> pipelines planned and run by the real planner
# and executor -> metrics against the analytic scene). Small: a 48x36 capture, 64x32 working
# map, the real studio env map, rotations 0 and 2 degrees. Pins:
#  - the default method (masks + original-space optimisation: the irradiance the conditions'
#    probes give, weighted, fitted to the env map's, started from x = 1) stays within 0.5
#    relative RMSE and is never worse than masks without optimisation against truth: strictly
#    (<=), on every env map this test uses (the studio, tiny_sky with the low_freq masks, the
#    reference condition's own probe); the optimiser never ends above its objective at x = 1;
#  - eq. 5.12 as the thesis wrote it (objective thesis) stays available and is reported;
#  - a deliberately wrong input (eq. 5.9 weights without the probe units) is far off (> 5x);
#  - masks with and without original-space optimisation change under a 2-degree rotation by at
#    most 3x the true change + 0.02 (bench office reports every method's change, PCA's too);
#  - under an env map that is the reference condition's own probe, the probe projection
#    relights the reference picture within 5% (the truth units are right);
#  - bench office runs from any directory, and a wrong --envmap-dir fails naming it.
set -euo pipefail
src="${RELIGHT_SOURCE_DIR:?}"
bin="${RELIGHT_BIN:?}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
if ! "$bin" bench --help 2>/dev/null | grep -q '^ *office '; then
  echo "skipped: this build has no bench office"
  exit 0
fi
env="$src/captures/envmaps/studio_small_03_256.hdr"
cd "$tmp"
if "$bin" bench office --envmap-dir "$tmp/no_such_dir" > "$tmp/bad.txt" 2>&1; then
  echo "bench office accepted a missing --envmap-dir"; exit 1
fi
grep -q "no_such_dir is not a folder" "$tmp/bad.txt" || { cat "$tmp/bad.txt"; exit 1; }
# From $tmp (not the source tree): the env maps are given, the rest must not need the cwd.
"$bin" bench office --size 48x36 --probe-width 64 --ball-size 64 --working-width 64 \
  --angles 0 2 --envmaps "$env" \
  --methods masks masks_original masks_original_thesis masks_thesis_units \
  --csv "$tmp/acc.csv" --work "$tmp/work" > "$tmp/table.md" 2> "$tmp/err.txt" ||
  { cat "$tmp/table.md" "$tmp/err.txt"; tail -n 40 "$tmp/work/runs.log" || true; exit 1; }
cat "$tmp/table.md"
/usr/bin/python3 - "$tmp/acc.csv" <<'PY'
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
by = {(r["method"], r["env"]): r for r in rows}
envs = sorted({r["env"] for r in rows})
assert len(envs) == 1, envs
f = lambda m, e, k: float(by[(m, e)][k])
for r in rows:
    assert not r["error"], r
    for k in ("mean_relative_rmse", "max_relative_rmse", "change_2deg", "true_change_2deg"):
        assert math.isfinite(float(r[k])), (r["method"], r["env"], k, r[k])
for e in envs:
    none, orig = f("masks", e, "mean_relative_rmse"), f("masks_original", e, "mean_relative_rmse")
    thesis = f("masks_original_thesis", e, "mean_relative_rmse")
    wrong = f("masks_thesis_units", e, "mean_relative_rmse")
    print(f"{e}: masks {none:.4f}, + original-space optimisation {orig:.4f} "
          f"(eq. 5.12 as written {thesis:.4f}), eq. 5.9 as written {wrong:.4f}")
    assert orig < 0.5, (e, orig)
    # Strict: the objective is the irradiance the relit (diffuse) object depends on, started
    # at x = 1 (no optimisation), so the fit cannot end worse than none on it. Eq. 5.12 fits the
    # map's intensity on the masks without seeing the probes: 0.358 vs 0.349 here (2.6% worse).
    assert orig <= none, f"{e}: original-space optimisation {orig} worse than none {none}"
    assert wrong > 5 * orig, f"{e}: wrong units {wrong} not far from {orig}"
    true = f("masks", e, "true_change_2deg")
    for m in ("masks", "masks_original"):
        c = f(m, e, "change_2deg")
        print(f"  {m}: change at 2 deg {c:.4f} (truth {true:.4f})")
        assert c <= 3 * true + 0.02, f"{e}: {m} changes {c} under 2 degrees (truth {true})"
PY
cd "$src"
# The office runs below are radiometric (render.normalise none): the truth of an office room is
# the scene in image units, and max_channel_sum's per-frame factor (the weights' sum) has no
# independent counterpart in it.
# Units: under an env map that IS the reference condition's true probe, the probe projection
# (optimise basis probes) must relight the reference picture: the truth chain (merged units,
# synth's linear_scale, the normalisation) is right only if this error is small; eq. 5.9 weights
# without the probe units are far off.
cap="$tmp/work/capture"
ref_env="$cap/truth/probes/right_window_full.exr"
grep -v '^  optimise:' pipelines/office_room.yaml |
  sed "s#envmaps/tiny_sky.hdr#$src/pipelines/envmaps/tiny_sky.hdr#" > "$tmp/noopt.yaml"
for v in probes envmap none original; do
  extra=()
  pipe=pipelines/office_room.yaml
  if [ "$v" = probes ]; then extra=(--set stages.optimise.basis=probes); fi
  # Units envmap without optimisation: the irradiance fit would rescale wrong units away.
  if [ "$v" = envmap ]; then extra=(--set stages.lighting_basis.units=envmap); fi
  if [ "$v" = none ] || [ "$v" = envmap ]; then pipe="$tmp/noopt.yaml"; fi
  "$bin" run "$pipe" --capture "$cap/capture.yaml" --out "$tmp/ref_$v" \
    --cache "$tmp/work/cache" --set "render.envmaps=[$ref_env]" --set 'render.rotations=[0]' \
    --set render.working_resolution=[64,32] --set outputs.video=no --set render.normalise=none \
    "${extra[@]}" \
    > "$tmp/ref_$v.txt" 2>&1 || { cat "$tmp/ref_$v.txt"; exit 1; }
done
/usr/bin/python3 - "$tmp" <<'PY'
import json, sys
t = sys.argv[1]
good = json.load(open(f"{t}/ref_probes/metrics.json"))["summary"]["mean_relative_rmse"]
bad = json.load(open(f"{t}/ref_envmap/metrics.json"))["summary"]["mean_relative_rmse"]
print(f"reference probe as env map: probe projection {good:.4f}, eq. 5.9 as written {bad:.4f}")
assert good < 0.05, good
assert bad > 0.5, bad
m = {v: json.load(open(f"{t}/ref_{v}/metrics.json"))["summary"]["mean_relative_rmse"]
     for v in ("none", "original")}
print(f"reference probe as env map: masks {m['none']:.4f}, "
      f"+ original-space optimisation {m['original']:.4f}")
assert m["original"] <= m["none"], m
for r in json.load(open(f"{t}/ref_original/optimise/right_window_full.json")):
    assert r["objective"] <= r["objective_at_start"], r
PY
# Wide (low_freq) masks with overlap removal: the full window's mask minus the half window's
# once left a strip with almost none of the full window's (full - half) probe light, and units
# probe divided by it: relative RMSE 18-47 against truth (masks, with or without optimisation,
# tiny_sky at 64x32) where the high_freq masks give 0.3-0.6.
for v in none original; do
  pipe=pipelines/office_room.yaml
  if [ "$v" = none ]; then pipe="$tmp/noopt.yaml"; fi
  "$bin" run "$pipe" --capture "$cap/capture.yaml" --out "$tmp/low_$v" \
    --cache "$tmp/work/cache" --set render.rotations=4 --set render.working_resolution=[64,32] \
    --set stages.find_lights.mask_set=low_freq --set outputs.video=no --set render.normalise=none \
    > "$tmp/low_$v.txt" 2>&1 || { cat "$tmp/low_$v.txt"; exit 1; }
done
/usr/bin/python3 - "$tmp" <<'PY'
import json, sys
t = sys.argv[1]
s = {v: json.load(open(f"{t}/low_{v}/metrics.json"))["summary"] for v in ("none", "original")}
r = {v: s[v]["max_relative_rmse"] for v in s}
mean = {v: s[v]["mean_relative_rmse"] for v in s}
print(f"low_freq masks, tiny_sky: mean (max) relative RMSE masks {mean['none']:.4f} "
      f"({r['none']:.4f}), + original-space optimisation {mean['original']:.4f} "
      f"({r['original']:.4f})")
assert r["none"] < 2.0, r
assert r["original"] < 2.0, r
assert mean["original"] <= mean["none"], mean
for q in json.load(open(f"{t}/low_original/optimise/tiny_sky.json")):
    assert q["objective"] <= q["objective_at_start"], q
PY
echo ok
