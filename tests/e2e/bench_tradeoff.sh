#!/usr/bin/env bash
# `relight-pipeline bench tradeoff --quick`: every quality preset (pipelines/presets/) runs on
# small synthetic light-stage and office-room captures. Checks that tradeoff.csv and
# tradeoff.svg are well-formed (the SVG parses as XML), every number is finite, on the light
# stage 'final' is at least as accurate as 'draft' and close to truth in the right units
# (measured against the analytic truth), the time ratios are against 'final' of the same
# capture, the Pareto marks (CSV and SVG) say exactly which runs no other run beats in both
# time and error, and the frames' size follows each preset's render.image_scale. The office room's error is measured and shown, not asserted here (its
# accuracy is the office tests' business).
set -euo pipefail
: "${RELIGHT_BIN:?}" "${RELIGHT_SOURCE_DIR:?}"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

if ! "$RELIGHT_BIN" bench tradeoff --help > /dev/null 2>&1; then
  echo "FAIL: bench tradeoff --help failed" >&2
  exit 1
fi
if ! "$RELIGHT_BIN" bench tradeoff --quick --out "$tmp/b" --presets "$RELIGHT_SOURCE_DIR/pipelines/presets" \
  > "$tmp/stdout.txt" 2> "$tmp/stderr.txt"; then
  cat "$tmp/stderr.txt" >&2
  for f in "$tmp"/b/runs/*/run.log; do echo "== $f" >&2; tail -20 "$f" >&2; done
  echo "FAIL: bench tradeoff --quick exited non-zero" >&2
  exit 1
fi
cat "$tmp/stdout.txt"

/usr/bin/python3 - "$tmp/b" "$tmp/stdout.txt" <<'EOF'
import csv, math, sys
import xml.etree.ElementTree as ET

out, stdout = sys.argv[1], sys.argv[2]
fails = []
rows = list(csv.DictReader(open(f"{out}/tradeoff.csv")))
want_cols = ["capture", "preset", "pipeline", "wall_s", "time_vs_final", "peak_rss_mb",
             "mean_relative_rmse", "max_relative_rmse", "mean_psnr_db", "frames", "pareto",
             "gain_vs_truth", "image_scale", "frame_size"]
if not rows or list(rows[0].keys()) != want_cols:
    fails.append(f"CSV columns {list(rows[0].keys()) if rows else None} != {want_cols}")
caps = sorted({r["capture"] for r in rows})
if caps != ["light_stage", "office_room"]:
    fails.append(f"captures {caps}")
for r in rows:
    for k in want_cols[3:10] + ["gain_vs_truth"]:
        v = float(r[k])
        if not math.isfinite(v):
            fails.append(f"{r['capture']}/{r['preset']}: {k} = {r[k]} is not finite")
    if float(r["wall_s"]) <= 0 or float(r["peak_rss_mb"]) <= 1:
        fails.append(f"{r['capture']}/{r['preset']}: time {r['wall_s']} s / memory {r['peak_rss_mb']} MB")
    if not 0 <= float(r["mean_relative_rmse"]) <= float(r["max_relative_rmse"]) + 1e-9:
        fails.append(f"{r['capture']}/{r['preset']}: mean rel RMSE > max")
    # Sanity against truth on the light stage (128 lights, studio map: measured 1.4-2.2%): frames
    # in the wrong units, or lit from the wrong lights, would be off by far more.
    # A preset at a reduced image scale is compared after upsampling its frames to the 48x32
    # truth: the silhouette and shading detail lost at 24x16 count (measured 11.3% at 0.5, gain
    # 0.96), so it gets a looser bound that still catches wrong units or a misaligned upsampling.
    full_res = float(r["image_scale"]) == 1
    if r["capture"] == "light_stage" and (
            float(r["mean_relative_rmse"]) > (0.1 if full_res else 0.2) or
            abs(float(r["gain_vs_truth"]) - 1) > (0.05 if full_res else 0.1)):
        fails.append(f"{r['capture']}/{r['preset']}: mean rel RMSE {r['mean_relative_rmse']}, "
                     f"gain {r['gain_vs_truth']} vs truth")
    # The preset's image scale decides the frames' size (--quick: 48x32 captures).
    sc = float(r["image_scale"])
    if not 0 < sc <= 1 or r["frame_size"] != f"{max(1, int(48 * sc + 0.5))}x{max(1, int(32 * sc + 0.5))}":
        fails.append(f"{r['capture']}/{r['preset']}: image scale {sc}, frames {r['frame_size']}")
    if int(r["frames"]) != 2:
        fails.append(f"{r['capture']}/{r['preset']}: {r['frames']} frames, expected 2 (--quick)")
by = {(r["capture"], r["preset"]): r for r in rows}
for c in caps:
    presets = sorted(p for (cc, p) in by if cc == c)
    if presets != ["draft", "final", "standard"]:
        fails.append(f"{c}: presets {presets}")
        continue
    d, f = by[(c, "draft")], by[(c, "final")]
    # The real claim of the presets: final is not less accurate than draft (1% slack).
    if c == "light_stage" and float(f["mean_relative_rmse"]) > float(d["mean_relative_rmse"]) * 1.01:
        fails.append(f"{c}: final ({f['mean_relative_rmse']}) less accurate than draft ({d['mean_relative_rmse']})")
    for p in presets:
        r = by[(c, p)]
        ratio = float(r["wall_s"]) / float(f["wall_s"])
        if abs(float(r["time_vs_final"]) - ratio) > 1e-3 * max(1, ratio) + 1e-4:
            fails.append(f"{c}/{p}: time_vs_final {r['time_vs_final']} != {ratio:.4f}")
    # Pareto: on the front iff no other run of the capture is both faster and more accurate.
    for p in presets:
        r = by[(c, p)]
        dominated = any(float(o["wall_s"]) < float(r["wall_s"]) and
                        float(o["mean_relative_rmse"]) < float(r["mean_relative_rmse"])
                        for (cc, q), o in by.items() if cc == c and q != p)
        if r["pareto"] != ("0" if dominated else "1"):
            fails.append(f"{c}/{p}: pareto mark {r['pareto']} but dominated={dominated}")

# The SVG: XML, one point per row with the same numbers and marks, one front line per capture
# through exactly the front points.
ns = {"s": "http://www.w3.org/2000/svg"}
root = ET.parse(f"{out}/tradeoff.svg").getroot()
if root.tag != "{http://www.w3.org/2000/svg}svg":
    fails.append(f"SVG root is {root.tag}")
points = [e for e in root.iter("{http://www.w3.org/2000/svg}circle") if e.get("class") == "point"]
if len(points) != len(rows):
    fails.append(f"SVG has {len(points)} points for {len(rows)} CSV rows")
for e in points:
    r = by.get((e.get("data-capture"), e.get("data-preset")))
    if r is None:
        fails.append(f"SVG point {e.attrib} not in the CSV")
        continue
    if e.get("data-pareto") != r["pareto"]:
        fails.append(f"SVG point {e.get('data-capture')}/{e.get('data-preset')}: pareto {e.get('data-pareto')} vs CSV {r['pareto']}")
    if abs(float(e.get("data-time")) - float(r["wall_s"])) > 1e-3 or \
       abs(float(e.get("data-error")) - float(r["mean_relative_rmse"])) > 1e-4 * max(1, float(r["mean_relative_rmse"])):
        fails.append(f"SVG point {e.get('data-capture')}/{e.get('data-preset')} numbers differ from the CSV")
labels = {t.text for t in root.iter("{http://www.w3.org/2000/svg}text")}
for p in ("draft", "standard", "final"):
    if p not in labels:
        fails.append(f"SVG has no label '{p}'")
fronts = {e.get("data-capture"): e for e in root.iter("{http://www.w3.org/2000/svg}polyline") if e.get("class") == "front"}
for c in caps:
    if c not in fronts:
        fails.append(f"SVG has no front line for {c}")
        continue
    n = len(fronts[c].get("points").split())
    want = sum(1 for (cc, _), r in by.items() if cc == c and r["pareto"] == "1")
    if n != want:
        fails.append(f"SVG front of {c} has {n} vertices, CSV {want} front points")
    # Drawn left to right (time order).
    xs = [float(p.split(",")[0]) for p in fronts[c].get("points").split()]
    if xs != sorted(xs):
        fails.append(f"SVG front of {c} is not in time order")

# The printed markdown table has a row per run.
table = [l for l in open(stdout) if l.startswith("| light_stage") or l.startswith("| office_room")]
if len(table) != len(rows):
    fails.append(f"printed table has {len(table)} rows, CSV {len(rows)}")

if fails:
    print("FAIL:\n  " + "\n  ".join(fails))
    sys.exit(1)
print("ok:", {c: {p: (by[(c, p)]["wall_s"], by[(c, p)]["mean_relative_rmse"]) for p in ("draft", "standard", "final")} for c in caps})
EOF
