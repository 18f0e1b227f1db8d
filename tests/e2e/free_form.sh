#!/usr/bin/env bash
# Free-form relighting end to end (thesis 6.1): a synthetic free-form capture (one gamma-2.2
# LDR picture per position of a hand-held light, a SHINY mirror ball in frame whose glossy
# lobe saturates into a wide blob, plus the table's reflection of the light) relit by
# pipelines/free_form.yaml.
# Asserts:
#  - the light directions found from the ball's highlight are within 5 degrees of synth's true
#    directions on average (median 3.5), and every one more than 12 degrees off says so with a
#    confidence below 0.5 (the ball is 18 px across, so a pixel is 12 degrees near its centre
#    and far more near its rim, where lights from behind show; the brightest pixel of the
#    clipped blob is tens of degrees off, see the unit test). Measured on this capture: mean
#    4.0, median 2.6, max 26 (a light from behind at the rim, confidence 0.26);
#  - relit frames against ground truth: relative RMSE below 15% per frame with point
#    integration (measured 8.9%: 40 lights, none from below, two sectors blocked; a wrong
#    scale, rotation sign or direction convention costs tens of percent); Gaussian
#    integration converges to it as sigma grows (sigma 10 deg is darker: 40%; 40 deg: 8.5%);
#  - an exposure change of +1 stop keeps the frames consistent with truth;
#  - a manual light (lights: [{theta, phi}]) wins over the detector; a ball_pixel light gives
#    the direction of that pixel;
#  - a picture without a highlight fails the run (exit 1) naming the condition and the image
#    and suggesting a manual light.
set -euo pipefail
src="${RELIGHT_SOURCE_DIR:?}"
bin="${RELIGHT_BIN:?}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cd "$src"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$bin" synth --kind free_form --conditions 40 --size 96x72 --out "$tmp/ff" > /dev/null
run() {  # out, extra args...
  local out="$1"
  shift
  "$bin" run pipelines/free_form.yaml --capture "$tmp/ff/capture.yaml" --out "$out" \
    --cache "$tmp/cache" --set render.rotations=2 \
    --set "render.working_resolution=[64, 32]" "$@" > "$tmp/log.txt" 2>&1 ||
    { cat "$tmp/log.txt"; fail "run $out $*"; }
}
directions() {  # highlights.json -> "mean max" direction error in degrees vs truth
  /usr/bin/python3 - "$1" "$tmp/ff/truth/directions.txt" <<'PY'
import json, math, sys
h = json.load(open(sys.argv[1]))
truth = [list(map(float, l.split())) for l in open(sys.argv[2]) if l.strip()]
assert len(h["lights"]) == len(truth), (len(h["lights"]), len(truth))
errs, bins = [], {}
for l, t in zip(h["lights"], truth):
    d = l["direction"]
    c = max(-1.0, min(1.0, sum(a * b for a, b in zip(d, t))))
    e = math.degrees(math.acos(c))
    errs.append(e)
    assert 0 <= l["confidence"] <= 1, l
    assert e < 12 or l["confidence"] < 0.5, f"{l['condition']}: {e:.1f} deg off with confidence {l['confidence']:.2f}"
    # alpha: the highlight's angle from the view axis on the ball (half the light's angle
    # from the camera, +z).
    alpha = math.degrees(math.acos(max(-1.0, min(1.0, t[2])))) / 2
    b = 0 if alpha < 30 else 1 if alpha < 60 else 2 if alpha < 80 else 3
    bins.setdefault(b, []).append((e, l["confidence"]))
with open(sys.argv[1] + ".bins", "w") as f:
    for b, name in enumerate(["0-30", "30-60", "60-80", "80-90"]):
        v = bins.get(b, [])
        if v:
            f.write(f"  alpha {name}: n {len(v)} mean {sum(e for e, _ in v) / len(v):.2f} "
                    f"max {max(e for e, _ in v):.2f} deg, mean confidence "
                    f"{sum(c for _, c in v) / len(v):.2f}\n")
print(f"{sum(errs) / len(errs):.3f} {sorted(errs)[len(errs) // 2]:.3f} {max(errs):.3f}")
PY
}
metrics() {  # metrics.json, tolerance -> mean relative RMSE
  /usr/bin/python3 - "$1" "$2" <<'PY'
import json, math, sys
m = json.load(open(sys.argv[1]))
assert m["mode"] == "truth" and len(m["frames"]) == 2, m
for f in m["frames"]:
    assert math.isfinite(f["relative_rmse"]) and 0 < f["relative_rmse"] < float(sys.argv[2]), f
print(f'{m["summary"]["mean_relative_rmse"]:.4f}')
PY
}

run "$tmp/point" --set render.normalise=none
grep -q " light/light_000 " "$tmp/log.txt" || fail "no highlight node ran: $(cat "$tmp/log.txt")"
stats=$(directions "$tmp/point/highlights.json") || fail "directions: $stats"
read -r mean median max <<< "$stats"
echo "direction error vs truth: mean $mean deg, median $median deg, max $max deg"
cat "$tmp/point/highlights.json.bins"
/usr/bin/python3 -c "import sys; sys.exit(0 if $mean < 5 and $median < 3.5 else 1)" ||
  fail "direction error mean $mean / median $median deg (expected < 5 / < 3.5)"
[ -s "$tmp/point/directions.json" ] || fail "no directions.json published"
ep=$(metrics "$tmp/point/metrics.json" 0.15) || fail "point integration vs truth"
echo "point integration: mean relative RMSE $ep"
[ -s "$tmp/point/frames/tiny_sky/0000.png" ] || fail "no frame 0000.png: $(ls -R "$tmp/point" | head -20)"

run "$tmp/gauss" --set render.normalise=none --set stages.integrate.kind=gaussian \
  --set stages.integrate.sigma=10
eg=$(metrics "$tmp/gauss/metrics.json" 0.8) || fail "gaussian integration vs truth"
run "$tmp/gauss40" --set render.normalise=none --set stages.integrate.kind=gaussian \
  --set stages.integrate.sigma=40
eg40=$(metrics "$tmp/gauss40/metrics.json" 0.15) || fail "gaussian integration (40) vs truth"
echo "gaussian integration: sigma 10 deg $eg, sigma 40 deg $eg40"
/usr/bin/python3 -c "import sys; sys.exit(0 if $eg40 < $eg else 1)" ||
  fail "a wider Gaussian ($eg40) should be closer to truth than sigma 10 ($eg)"
# The directions are cached: only weights and what follows reran.
! grep -q " light/light_000 " "$tmp/log.txt" || fail "highlight nodes reran for a new integration"

# The stack holds only the object's pixels (object mask + background): the relit frames
# inside the mask are the full stack's, so the metrics against truth (within the mask) agree.
run "$tmp/full" --set render.normalise=none --set stages.background.enabled=false
/usr/bin/python3 - "$tmp/point/metrics.json" "$tmp/full/metrics.json" <<'PY' ||
import json, sys
a, b = (json.load(open(p))["frames"] for p in sys.argv[1:3])
assert len(a) == len(b) == 2
for x, y in zip(a, b):
    assert abs(x["relative_rmse"] - y["relative_rmse"]) <= 1e-4 * max(1e-6, y["relative_rmse"]), (x, y)
print(f'compacted vs full stack: relative RMSE {a[0]["relative_rmse"]:.6f} vs {b[0]["relative_rmse"]:.6f}')
PY
  fail "compacted and full stacks disagree inside the mask"

run "$tmp/stops" --set render.exposure_stops=1
es=$(metrics "$tmp/stops/metrics.json" 0.15) || fail "exposure +1 stop vs truth"
echo "max_channel_sum, +1 stop: mean relative RMSE $es"

# Manual overrides win: light_003 by theta/phi, light_004 by a pixel of the ball.
/usr/bin/python3 - "$tmp/ff/capture.yaml" <<'PY'
import sys
p = sys.argv[1]
lines = open(p).read().split("\n")
out = []
for l in lines:
    out.append(l)
    if l == "  - id: light_003":
        out.append("    lights: [{theta: 33, phi: -77}]")
    if l == "  - id: light_004":
        out.append("    lights: [{ball_pixel: [80, 60]}]")
open(p, "w").write("\n".join(out))
PY
sed -i '/^ground_truth:/,/^  scene:/d' "$tmp/ff/capture.yaml"  # no truth frames needed here
"$bin" validate "$tmp/ff/capture.yaml" > /dev/null || fail "capture with manual lights invalid"
run "$tmp/manual" --set render.normalise=none
/usr/bin/python3 - "$tmp/manual/highlights.json" "$tmp/ff/truth/free_form.json" <<'PY' ||
import json, math, sys
h = json.load(open(sys.argv[1]))["lights"]
l3, l4 = h[3], h[4]
assert l3["condition"] == "light_003" and l3["source"] == "manual direction", l3
t, p = math.radians(33), math.radians(-77)
want = [math.sin(t) * math.sin(p), math.cos(t), math.sin(t) * math.cos(p)]
assert max(abs(a - b) for a, b in zip(l3["direction"], want)) < 1e-9, (l3, want)
assert abs(l3["theta_deg"] - 33) < 1e-9 and abs(l3["phi_deg"] + 77) < 1e-9, l3
assert l4["source"] == "manual ball pixel", l4
cx, cy, r = json.load(open(sys.argv[2]))["ball_circle"]
a, b = (80.5 - cx) / r, (cy - 60.5) / r
n = [a, b, math.sqrt(max(0.0, 1 - a * a - b * b))]
want = [2 * n[2] * n[0], 2 * n[2] * n[1], 2 * n[2] * n[2] - 1]
assert max(abs(x - y) for x, y in zip(l4["direction"], want)) < 1e-9, (l4, want)
assert l4["ball_pixel"] == [80, 60] or max(abs(x - y) for x, y in zip(l4["ball_pixel"], [80, 60])) < 1e-6, l4
PY
  fail "manual lights did not win"
echo "manual theta/phi and ball_pixel lights win over the detector"

# A picture without a highlight: the run fails naming the condition and the image.
/usr/bin/python3 - "$tmp/ff/images/light_010.png" <<'PY'
import struct, sys, zlib
w, h = 96, 72
raw = b"".join(b"\x00" + bytes([90, 90, 90]) * w for _ in range(h))
def chunk(t, d):
    return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) \
    + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")
open(sys.argv[1], "wb").write(png)
PY
set +e
"$bin" run pipelines/free_form.yaml --capture "$tmp/ff/capture.yaml" --out "$tmp/bad" \
  --cache "$tmp/cache" --set render.rotations=2 > "$tmp/bad.txt" 2>&1
rc=$?
set -e
[ "$rc" = 1 ] || { cat "$tmp/bad.txt"; fail "expected exit 1 without a highlight, got $rc"; }
grep -q "condition 'light_010': no highlight found on the mirror ball in .*light_010.png" \
  "$tmp/bad.txt" || { cat "$tmp/bad.txt"; fail "error does not name the condition and image"; }
grep -q "lights: \[{theta: T, phi: P}\]" "$tmp/bad.txt" || fail "error suggests no override"
echo "ok"
