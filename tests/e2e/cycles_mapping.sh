#!/usr/bin/env bash
# The axis and env-map conventions of scripts/cycles (axes.py) against the pipeline's own
# probe code: Blender Cycles renders a real mirror ball (a mirror sphere filling the frame,
# orthographic camera at project +z) in a world lit by a lat-long map with one bright spot at
# (theta, phi) = (60, 30) deg, the map rotated by a = 70 deg through the world's Mapping node.
# `relight-pipeline probe --from ball` unwraps the ball; the spot's energy centroid must be at
# (60, 30 + 70) deg within 4 deg (a wrong rotation sense puts it at phi = -40, a mirrored
# lookup at phi = -100, a y/z swap at theta 30 or so: all tens of degrees away). The map itself,
# read back through `probe --from latlong`, must show the spot at (60, 30) (EXR rows and our
# lat-long orientation agree). Renders a 96 px ball at 4 samples (a few seconds).
source "$(dirname "${BASH_SOURCE[0]}")/cycles_lib.inc"
cat > "$tmp/scene.yaml" <<'YAML'
kind: mapping
size: [96, 96]
samples: 4
spot: {theta_deg: 60, phi_deg: 30, radius_deg: 8}
rotation_deg: 70
YAML
blender -b --factory-startup --python "$src/scripts/cycles/render.py" -- \
  --scene "$tmp/scene.yaml" --out "$tmp/r" > "$tmp/blender.log" 2>&1 ||
  { tail -20 "$tmp/blender.log"; fail "blender render"; }
"$bin" probe "$tmp/r/ball.exr" --from ball --width 128 --out "$tmp/ball_ll.pfm" > /dev/null
"$bin" probe "$tmp/r/spot.exr" --from latlong --width 128 --out "$tmp/map_ll.pfm" > /dev/null
/usr/bin/python3 - "$tmp/ball_ll.pfm" "$tmp/map_ll.pfm" "$tmp/r/mapping.json" <<'PY'
import json, math, struct, sys

def read_pfm(path):
    with open(path, "rb") as f:
        kind = f.readline().strip()
        w, h = map(int, f.readline().split())
        scale = float(f.readline())
        data = f.read()
    ch = 3 if kind == b"PF" else 1
    vals = struct.unpack(("<" if scale < 0 else ">") + "%df" % (w * h * ch), data[: 4 * w * h * ch])
    rows = [vals[(h - 1 - j) * w * ch:(h - j) * w * ch] for j in range(h)]  # PFM: bottom row first
    return w, h, ch, rows

def centroid(path):
    w, h, ch, rows = read_pfm(path)
    lum = [[sum(rows[j][i * ch:(i + 1) * ch]) / ch for i in range(w)] for j in range(h)]
    peak = max(max(r) for r in lum)
    acc = [0.0, 0.0, 0.0]
    for j in range(h):
        for i in range(w):
            v = lum[j][i]
            if v < 0.5 * peak:
                continue
            phi = 2 * math.pi * (i + 0.5) / w - math.pi
            theta = math.pi * (j + 0.5) / h
            d = (math.sin(theta) * math.sin(phi), math.cos(theta), math.sin(theta) * math.cos(phi))
            wgt = v * math.sin(theta)
            for k in range(3):
                acc[k] += wgt * d[k]
    n = math.sqrt(sum(a * a for a in acc))
    return math.degrees(math.acos(acc[1] / n)), math.degrees(math.atan2(acc[0], acc[2]))

def angle(t1, p1, t2, p2):
    a = [math.radians(v) for v in (t1, p1, t2, p2)]
    d1 = (math.sin(a[0]) * math.sin(a[1]), math.cos(a[0]), math.sin(a[0]) * math.cos(a[1]))
    d2 = (math.sin(a[2]) * math.sin(a[3]), math.cos(a[2]), math.sin(a[2]) * math.cos(a[3]))
    return math.degrees(math.acos(max(-1.0, min(1.0, sum(x * y for x, y in zip(d1, d2))))))

m = json.load(open(sys.argv[3]))
t, p = centroid(sys.argv[2])
err = angle(t, p, m["spot_theta_deg"], m["spot_phi_deg"])
print("map: spot at theta %.2f phi %.2f (expected %.1f %.1f): %.2f deg off" % (t, p, m["spot_theta_deg"], m["spot_phi_deg"], err))
assert err < 4.0, "the env map's spot is not where our lat-long convention puts it"
t, p = centroid(sys.argv[1])
err = angle(t, p, m["expected_theta_deg"], m["expected_phi_deg"])
wrong = angle(t, p, m["spot_theta_deg"], m["spot_phi_deg"] - m["rotation_deg"])
print("ball: spot at theta %.2f phi %.2f (expected %.1f %.1f): %.2f deg off; %.1f deg from the opposite rotation sense"
      % (t, p, m["expected_theta_deg"], m["expected_phi_deg"], err, wrong))
assert err < 4.0, "Cycles' rotated env map is not L_a(theta, phi) = L(theta, phi - a)"
assert wrong > 30.0
PY
