#!/usr/bin/env bash
# Office room, manual lights given as a pixel of the mirror-ball image (`lights: [{ball_pixel:
# [x, y]}]`, as the free-form planner takes them): the planner turns the pixel into the
# direction that pixel of the ball shows and hands it to find_lights. Checks: a ball pixel
# placed on the ball where a known direction (the synth capture's own theta/phi light) shows
# gives that direction within 1 degree (run.json decisions), the run with method manual
# completes with finite weights, and a pixel outside the ball's circle fails naming the
# manifest line and the field.
set -euo pipefail
src="${RELIGHT_SOURCE_DIR:?}"
bin="${RELIGHT_BIN:?}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
if ! "$bin" synth --help > /dev/null 2>&1; then
  echo "skipped: this build has no synth verb"
  exit 0
fi
"$bin" synth --kind office_room --out "$tmp/cap" --size 32x24 --probe-width 32 --ball-size 64 \
  > "$tmp/synth.txt"
# The reference condition's light {theta: 72.5, phi: 92.5} -> the ball pixel showing it
# (DESIGN: camera at +z; the ball's normal is the half vector of d and +z; integer pixel
# coordinates are pixel centres).
/usr/bin/python3 - "$tmp/cap/capture.yaml" > "$tmp/expected.txt" <<'PY'
import math, re, sys
p = sys.argv[1]
text = open(p).read()
m = re.search(r"probe: \{image: probes/right_window_full_ball\.exr, circle: \[(\d+), (\d+), (\d+)\]\}"
              r"\n    lights:\n      - (\{theta: ([0-9.]+), phi: ([0-9.-]+)\})", text)
assert m, "synth capture layout changed"
cx, cy, r = (float(m.group(i)) for i in (1, 2, 3))
th, ph = math.radians(float(m.group(5))), math.radians(float(m.group(6)))
d = (math.sin(th) * math.sin(ph), math.cos(th), math.sin(th) * math.cos(ph))
h = (d[0], d[1], d[2] + 1.0)
n = math.sqrt(sum(c * c for c in h))
a, b = h[0] / n, h[1] / n
x, y = cx + a * r - 0.5, cy - b * r - 0.5
good = text[:m.start(4)] + f"{{ball_pixel: [{x:.4f}, {y:.4f}]}}" + text[m.end(4):]
open(p, "w").write(good)
bad = good.replace(f"{{ball_pixel: [{x:.4f}, {y:.4f}]}}", "{ball_pixel: [1, 1]}")
open(p.replace("capture.yaml", "bad.yaml"), "w").write(bad)
print(math.degrees(th), math.degrees(ph))
PY
grep -q "ball_pixel" "$tmp/cap/capture.yaml"
cd "$src"
run=("$bin" run pipelines/office_room.yaml --cache "$tmp/cache" --set render.working_resolution=[32,16]
  --set 'render.rotations=[0]' --set outputs.video=no --set stages.find_lights.method=manual
  --set stages.probe_unwrap.resolution=[32,16])
"${run[@]}" --capture "$tmp/cap/capture.yaml" --out "$tmp/out" > "$tmp/run.txt" 2>&1 ||
  { cat "$tmp/run.txt"; exit 1; }
/usr/bin/python3 - "$tmp" <<'PY'
import json, math, sys
t = sys.argv[1]
th, ph = (float(v) for v in open(f"{t}/expected.txt").read().split())
run = json.load(open(f"{t}/out/run.json"))
dec = run["decisions"]["find_lights.right_window_full.ball_pixel"][0]
print(f"ball_pixel {dec['ball_pixel']} -> theta {dec['theta_deg']:.3f}, phi {dec['phi_deg']:.3f} "
      f"(expected {th:.3f}, {ph:.3f})")
assert abs(dec["theta_deg"] - th) < 1.0 and abs(dec["phi_deg"] - ph) < 1.0, (dec, th, ph)
opt = json.load(open(f"{t}/out/optimise/tiny_sky.json"))
for r in opt:
    assert all(math.isfinite(x) and x >= 0 for x in r["x"]), r
PY
if "${run[@]}" --capture "$tmp/cap/bad.yaml" --out "$tmp/bad" > "$tmp/bad.txt" 2>&1; then
  echo "a ball_pixel outside the ball was accepted"; exit 1
fi
grep -Eq "bad\.yaml:[0-9]+:[0-9]+: condition 'right_window_full': lights\[\]\.ball_pixel \[1, 1\] lies outside" \
  "$tmp/bad.txt" || { cat "$tmp/bad.txt"; exit 1; }
echo ok
