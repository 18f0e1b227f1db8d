#!/usr/bin/env bash
# A real light-stage capture: the UW photometric-stereo 'gray' sphere
# (captures/uw_psm/gray.yaml, 12 lights, 8-bit TGA) relit with pipelines/light_stage.yaml, and
# its leave-one-light-out metrics. Skips when ../shared/data is absent.
set -euo pipefail
src="${RELIGHT_SOURCE_DIR:?}"
bin="${RELIGHT_BIN:?}"
data="$src/../shared/data/reflectance/uw_psm/psmImages"
if [ ! -f "$data/lights.txt" ]; then
  echo "skipped: $data is absent"
  exit 0
fi
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cd "$src"
"$bin" validate captures/uw_psm/gray.yaml captures/uw_psm/buddha.yaml captures/uw_psm/cat.yaml
"$bin" run pipelines/light_stage.yaml --capture captures/uw_psm/gray.yaml --out "$tmp/out" \
  --cache "$tmp/cache" --set render.rotations=4 > "$tmp/log.txt" 2>&1 ||
  { cat "$tmp/log.txt"; exit 1; }
tail -n 1 "$tmp/log.txt" | grep -Eq '^ran ([0-9]+) of \1 nodes' || { cat "$tmp/log.txt"; exit 1; }
for f in 0000.exr 0003.png contact_sheet.png; do
  [ -s "$tmp/out/frames/tiny_sky/$f" ] || { echo "FAIL: missing $f"; exit 1; }
done
/usr/bin/python3 - "$tmp/out/leave_one_light_out.json" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))["leave_one_light_out"]
for method, v in m.items():
    s = v["summary"]
    print(f"uw_psm gray leave-one-light-out {method}: mean relative RMSE "
          f"{s['mean_relative_rmse']:.3f}, mean PSNR {s['mean_psnr_db']:.1f} dB")
    # A matte sphere under 12 nearby lights: predicting one light from its neighbours is
    # rough but far from random (a black prediction would give relative RMSE 1).
    assert s["count"] == 12 and s["mean_relative_rmse"] < 0.5, s
PY
echo "ok"
