#!/usr/bin/env bash
# Near lights (issue 18 item 4): a synthetic light stage of point lights at 2.2x the object's
# size (`synth --light-distance`), a flat matte disk the capture's geometry plane describes,
# relit against its analytic truth (metrics.json) with near-light handling (light_stage
# positions + geometry) and, from the same images, with the lights treated as distant
# (directions from the reference point, no falloff). Near handling must be within its
# tolerance and clearly better, for the Voronoi path (integrate) and a fitted basis
# (fit_rbf; fit_lambertian is printed). Then basis: {kind: auto} on it: every candidate's cross-validation error
# is in basis_choice.json, metrics.json and run.json (issue 18 item 3), scored with each pixel's
# own directions and gains. The same capture with a bounding-box geometry instead of the plane.
set -euo pipefail
src="${RELIGHT_SOURCE_DIR:?}"
bin="${RELIGHT_BIN:?}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cd "$src"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$bin" synth --kind light_stage --scene captures/scenes/disk.yaml --lights 96 --light-distance 4 \
  --out "$tmp/near" > /dev/null
grep -q '^  positions: light_positions.txt' "$tmp/near/capture.yaml" || fail "no positions"
"$bin" validate "$tmp/near/capture.yaml" > /dev/null || fail "the near capture does not validate"

# The same images as distant lights: directions from the reference point (the geometry plane
# at the image centre), no falloff.
cp -r "$tmp/near" "$tmp/far"
/usr/bin/python3 - "$tmp/far" <<'PY'
import re, sys
d = sys.argv[1]
y = open(f"{d}/capture.yaml").read()
z = float(re.search(r"point: \[0, 0, ([-0-9.e]+)\]", y).group(1))
lines = [l.split() for l in open(f"{d}/light_positions.txt") if l.strip()]
out = [lines[0][0]] + [f"{float(a)} {float(b)} {float(c) - z}" for a, b, c in lines[1:]]
open(f"{d}/light_directions.txt", "w").write("\n".join(out) + "\n")
y = re.sub(r"  positions: .*\n  geometry: .*\n", "  directions: light_directions.txt\n  convention: from_object\n", y)
open(f"{d}/capture.yaml", "w").write(y)
PY
grep -q '^  directions: light_directions.txt' "$tmp/far/capture.yaml" || fail "far manifest"

run() {  # capture out kind
  "$bin" run pipelines/light_stage.yaml --capture "$1/capture.yaml" --out "$2" \
    --cache "$tmp/cache" --set stages.basis.kind="$3" --set render.rotations=2 \
    --set outputs.video=no --set outputs.png=false --no-report > "$2.log" 2>&1 ||
    { cat "$2.log"; fail "run $1 $3"; }
}
for kind in voronoi rbf lambertian; do
  run "$tmp/near" "$tmp/out_near_$kind" "$kind"
  run "$tmp/far" "$tmp/out_far_$kind" "$kind"
done
/usr/bin/python3 - "$tmp" <<'PY'
import json, sys
t = sys.argv[1]
def err(side, kind):
    return json.load(open(f"{t}/out_{side}_{kind}/metrics.json"))["summary"]["mean_relative_rmse"]
# Lambertian is printed, not held to the tolerance: with lights all around the disk, half its
# samples are attached shadows (README "Measured: synthetic light stages": 0.23-0.27 there).
for kind, tol in (("voronoi", 0.03), ("rbf", 0.03), ("lambertian", None)):
    near, far = err("near", kind), err("far", kind)
    print(f"near lights, {kind}: mean relative RMSE against truth near {near:.4f}, as far {far:.4f}")
    if tol is not None:
        assert near < tol, (kind, near, tol)
        assert far > 3.0 * near, (kind, near, far)
    else:
        assert near < far, (kind, near, far)
PY

# The same capture with a bounding box instead of the plane (the disk's own box: each
# pixel's ray meets its top face z = 0.06, pixels beside it the plane z = 0): as good as
# the plane at the disk's mean depth.
cp -r "$tmp/near" "$tmp/box"
sed -i 's|^  geometry: .*|  geometry: {view_width: 2.4, centre: [0, 0], box: {min: [-0.9, -0.9, -0.06], max: [0.9, 0.9, 0.06]}}|' \
  "$tmp/box/capture.yaml"
grep -q 'box: {min' "$tmp/box/capture.yaml" || fail "box manifest"
"$bin" validate "$tmp/box/capture.yaml" > /dev/null || fail "the box capture does not validate"
for kind in voronoi rbf; do run "$tmp/box" "$tmp/out_box_$kind" "$kind"; done
/usr/bin/python3 - "$tmp" <<'PY'
import json, sys
t = sys.argv[1]
def err(side, kind):
    return json.load(open(f"{t}/out_{side}_{kind}/metrics.json"))["summary"]["mean_relative_rmse"]
for kind in ("voronoi", "rbf"):
    box, plane, far = err("box", kind), err("near", kind), err("far", kind)
    print(f"near lights, box geometry, {kind}: mean relative RMSE against truth {box:.4f} "
          f"(plane {plane:.4f}, as far {far:.4f})")
    assert box < 0.03, (kind, box)
    assert far > 3.0 * box, (kind, box, far)
PY

# basis: auto records every candidate in basis_choice.json, metrics.json and run.json.
"$bin" run pipelines/light_stage.yaml --capture "$tmp/near/capture.yaml" --out "$tmp/auto" \
  --cache "$tmp/cache" --set stages.basis.kind=auto --set render.rotations=2 \
  --set outputs.video=no --set outputs.png=false > "$tmp/auto.log" 2>&1 ||
  { cat "$tmp/auto.log"; fail "auto run"; }
/usr/bin/python3 - "$tmp/auto" <<'PY'
import json, sys
o = sys.argv[1]
c = json.load(open(f"{o}/basis_choice.json"))
m = json.load(open(f"{o}/metrics.json"))["basis_choice"]
r = json.load(open(f"{o}/run.json"))["basis_choice"]
assert len(c["candidates"]) == 7, c
assert c.get("near_lights"), c  # scored with the pixels' own directions and gains
for x in (m, r):
    assert x["candidates"] == c["candidates"], (x, c)
    assert x["chosen"] == c["chosen"] and x["summary"] == c["summary"], x
print("basis auto:", c["summary"], "(in basis_choice.json, metrics.json and run.json)")
PY
echo "ok"
