#!/usr/bin/env bash
# A free-form torch given by position (near lights): `synth --kind free_form --light-distance`
# writes each condition's light as `lights: [{position}]` with the capture's `geometry`; the
# free-form pipeline relights it with per-pixel directions and inverse-square gains (integrate
# for Voronoi, the fit stages for a basis), against the analytic truth (metrics.json). The same
# pictures with the lights given as their directions from the reference point (theta/phi, no
# geometry: distant lights) must be clearly worse. Then basis: auto scores the near capture
# with the pixels' own directions and gains (basis_choice.json says so).
set -euo pipefail
src="${RELIGHT_SOURCE_DIR:?}"
bin="${RELIGHT_BIN:?}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cd "$src"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$bin" synth --kind free_form --scene captures/scenes/disk.yaml --conditions 60 --light-distance 4 \
  --out "$tmp/near" > /dev/null
grep -q "^geometry: {view_width: 2.4" "$tmp/near/capture.yaml" || fail "no geometry"
grep -q 'lights: \[{position: ' "$tmp/near/capture.yaml" || fail "no positions"
"$bin" validate "$tmp/near/capture.yaml" > /dev/null || fail "the near capture does not validate"

# The same pictures as distant lights: theta/phi of the direction from the reference point.
cp -r "$tmp/near" "$tmp/far"
/usr/bin/python3 - "$tmp/far" <<'PY'
import math, re, sys
d = sys.argv[1]
y = open(f"{d}/capture.yaml").read()
z = float(re.search(r"^geometry: .*point: \[0, 0, ([-0-9.e]+)\]", y, re.M).group(1))
def angles(m):
    x, yy, zz = (float(v) for v in m.group(1).split(","))
    zz -= z
    r = math.sqrt(x * x + yy * yy + zz * zz)
    theta = math.degrees(math.acos(yy / r))
    phi = math.degrees(math.atan2(x, zz))
    return f"lights: [{{theta: {theta:.9f}, phi: {phi:.9f}}}]"
y = re.sub(r"lights: \[\{position: \[([^\]]*)\]\}\]", angles, y)
y = re.sub(r"^geometry: .*\n", "", y, flags=re.M)
open(f"{d}/capture.yaml", "w").write(y)
PY
grep -q 'theta: ' "$tmp/far/capture.yaml" || fail "far manifest"

# free_form.yaml with a basis section (kind set per run).
sed "s|^stages:|stages:\n  basis: {kind: voronoi}|; s|envmaps/tiny_sky.hdr|$src/pipelines/envmaps/tiny_sky.hdr|" \
  pipelines/free_form.yaml > "$tmp/pipeline.yaml"
run() {  # capture out kind
  "$bin" run "$tmp/pipeline.yaml" --capture "$1/capture.yaml" --out "$2" \
    --cache "$tmp/cache" --set stages.basis.kind="$3" --set render.rotations=2 \
    --set render.normalise=none --set outputs.video=no --set outputs.png=false --no-report \
    > "$2.log" 2>&1 || { cat "$2.log"; fail "run $1 $3"; }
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
for kind, tol in (("voronoi", 0.08), ("rbf", 0.08), ("lambertian", None)):
    near, far = err("near", kind), err("far", kind)
    print(f"free-form torch by position, {kind}: mean relative RMSE against truth near "
          f"{near:.4f}, as far {far:.4f}")
    if tol is not None:
        assert near < tol, (kind, near, tol)
        assert far > 3.0 * near, (kind, near, far)
    else:
        assert near < far, (kind, near, far)
d = json.load(open(f"{t}/out_near_voronoi/directions.json"))
assert "near" in d and len(d["near"]["positions"]) == 60, "directions.json has no near block"
PY

"$bin" run "$tmp/pipeline.yaml" --capture "$tmp/near/capture.yaml" --out "$tmp/auto" \
  --cache "$tmp/cache" --set stages.basis.kind=auto --set render.rotations=2 \
  --set outputs.video=no --set outputs.png=false --no-report > "$tmp/auto.log" 2>&1 ||
  { cat "$tmp/auto.log"; fail "auto run"; }
/usr/bin/python3 - "$tmp/auto" <<'PY'
import json, sys
c = json.load(open(f"{sys.argv[1]}/basis_choice.json"))
assert c.get("near_lights"), c
assert len(c["candidates"]) == 7, c
print("free-form torch by position, basis auto:", c["summary"])
PY
echo "ok"
