#!/usr/bin/env bash
# e2e (issue 2, done criterion): a real env map (bundled Poly Haven CC0 down-sample) is rendered
# to a mirror-ball image by our code, unwrapped by `relight-pipeline probe --from ball` and by
# pfstools' `pfspanoramic mirrorball+polar` (an independent implementation), and compared.
#
# pfstools' conventions, read from its projection code and confirmed here numerically:
#  - polar (lat-long): u' = 2 pi (0.75 - u), d = (cos u' sin t, cos t, sin u' sin t) with
#    t = pi v: identical to ours (phi = 2 pi u - pi, d = (sin t sin phi, cos t, sin t cos phi)),
#    no flip, no shift; output pixel centres at (x + 0.5) / W as ours.
#  - mirrorball: the ball fills the image, direction at disk point (a right, b up) is at angle
#    2 asin(rho) from +z with the point's azimuth: identical to ours (r = 2 (n.v) n - v).
#  - the one difference: pfspanoramic samples its SOURCE image with pixel (k) at coordinate k,
#    where we put it at k + 0.5, so it reads the ball half a pixel up-left of us. Our unwrap
#    with --circle N/2+0.5,N/2+0.5,N/2 therefore reproduces it (expected: relative RMSE ~ 0).
# Prints every number; fails when a tolerance is exceeded.
set -euo pipefail
: "${RELIGHT_BIN:?}" "${RELIGHT_SOURCE_DIR:?}"
if ! command -v pfspanoramic >/dev/null || ! command -v pfsin >/dev/null; then
  echo "SKIP: pfstools (pfsin, pfspanoramic, pfsout) not installed"
  exit 0
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
map=$RELIGHT_SOURCE_DIR/captures/envmaps/st_fagans_interior_256.hdr
cmp=(python3 "$RELIGHT_SOURCE_DIR/tests/e2e/probe_compare.py")
N=1024  # ball size in pixels
W=256   # lat-long width of every unwrap (the original's width)

"$RELIGHT_BIN" probe "$map" --from latlong --width $W --out "$tmp/original.pfm" --no-png
"$RELIGHT_BIN" probe "$map" --to ball --size $N --out "$tmp/ball.pfm"
"$RELIGHT_BIN" probe "$tmp/ball.pfm" --from ball --width $W --out "$tmp/ours.pfm" --no-png
"$RELIGHT_BIN" probe "$tmp/ball.pfm" --from ball --width $W --no-png \
  --circle "$((N / 2)).5,$((N / 2)).5,$((N / 2))" --out "$tmp/ours_pfs_centre.pfm"
pfsin "$tmp/ball.pfm" | pfspanoramic mirrorball+polar --interpolate --width $W |
  pfsout "$tmp/pfs.pfm"

status=0
# Same maths once the half-pixel convention is mapped: must agree to float rounding.
"${cmp[@]}" "$tmp/ours_pfs_centre.pfm" "$tmp/pfs.pfm" --rim-deg 20 --max 1e-3 \
  --label "ours (circle shifted +0.5 px) vs pfspanoramic" || status=1
# Default circle vs pfspanoramic: differs only by that half pixel (sharp ceiling lights make
# it visible); bounded, printed.
"${cmp[@]}" "$tmp/ours.pfm" "$tmp/pfs.pfm" --rim-deg 45 --max 0.3 \
  --label "ours (default circle) vs pfspanoramic" || status=1
# Both against the original map (double resampling blurs the sharp lights; the error halves
# with each doubling of the ball size, so it is interpolation, not geometry).
"${cmp[@]}" "$tmp/ours.pfm" "$tmp/original.pfm" --rim-deg 45 --max 0.2 \
  --label "ours vs original (rim 45 deg excluded)" || status=1
"${cmp[@]}" "$tmp/ours.pfm" "$tmp/original.pfm" --rim-deg 90 --max 0.08 \
  --label "ours vs original (front hemisphere)" || status=1
"${cmp[@]}" "$tmp/pfs.pfm" "$tmp/original.pfm" --rim-deg 45 --max 0.4 \
  --label "pfspanoramic vs original (rim 45 deg excluded)" || status=1
exit $status
