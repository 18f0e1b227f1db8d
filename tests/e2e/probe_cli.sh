#!/usr/bin/env bash
# e2e: the `probe` verb's contract: outputs (float map + PNG preview), default sizes, round
# trips through ball and angular images, the real Debevec angular probe, and error messages
# (exit 1, naming the file and the option).
set -euo pipefail
: "${RELIGHT_BIN:?}" "${RELIGHT_SOURCE_DIR:?}"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
map=$RELIGHT_SOURCE_DIR/captures/envmaps/studio_small_03_256.hdr
cmp=(python3 "$RELIGHT_SOURCE_DIR/tests/e2e/probe_compare.py")
bad() { echo "FAIL: $*" >&2; exit 1; }

# expect_error "substring" "substring" ... -- command...: exit code 1 and every substring on
# stderr.
expect_error() {
  local wants=()
  while [[ $1 != -- ]]; do wants+=("$1"); shift; done
  shift
  local rc=0
  "$@" >"$tmp/out.txt" 2>"$tmp/err.txt" || rc=$?
  [[ $rc == 1 ]] || bad "exit $rc (expected 1) from: $* ; stderr: $(cat "$tmp/err.txt")"
  for w in "${wants[@]}"; do
    grep -qF -- "$w" "$tmp/err.txt" || bad "stderr lacks '$w': $(cat "$tmp/err.txt")"
  done
  echo "ok (exit 1): $(cat "$tmp/err.txt")"
}

# Round trip through an angular map and a mirror ball, against the original map.
"$RELIGHT_BIN" probe "$map" --from latlong --out "$tmp/original.pfm" --no-png
"$RELIGHT_BIN" probe "$map" --to angular --size 768 --out "$tmp/angular.exr"
[[ -s $tmp/angular.png ]] || bad "no PNG preview beside angular.exr"
"$RELIGHT_BIN" probe "$tmp/angular.exr" --from angular --width 256 --out "$tmp/from_angular.pfm"
[[ -s $tmp/from_angular.png ]] || bad "no PNG preview beside from_angular.pfm"
"${cmp[@]}" "$tmp/from_angular.pfm" "$tmp/original.pfm" --rim-deg 10 --max 0.1 \
  --label "angular round trip vs original"
"$RELIGHT_BIN" probe "$map" --to ball --size 1024 --out "$tmp/ball.exr" --no-png
"$RELIGHT_BIN" probe "$tmp/ball.exr" --from ball --width 256 --out "$tmp/from_ball.pfm" --no-png
"${cmp[@]}" "$tmp/from_ball.pfm" "$tmp/original.pfm" --rim-deg 45 --max 0.15 \
  --label "ball round trip vs original"

# Default width: twice the probe diameter (a 100 px ball gives 200x100).
"$RELIGHT_BIN" probe "$map" --to ball --size 100 --out "$tmp/small_ball.exr" --no-png
"$RELIGHT_BIN" probe "$tmp/small_ball.exr" --from ball --out "$tmp/small.exr" --no-png |
  tee "$tmp/line.txt"
grep -q "small.exr 200x100" "$tmp/line.txt" || bad "default width is not 2x the diameter"

# The real Debevec probe (angular map with a caption outside the disk).
beach=${RELIGHT_SHARED_DATA:-/nonexistent}/envmaps/debevec_angular/beach_probe.hdr
if [[ -f $beach ]]; then
  "$RELIGHT_BIN" probe "$beach" --from angular --width 512 --out "$tmp/beach.exr"
  [[ -s $tmp/beach.exr && -s $tmp/beach.png ]] || bad "beach outputs missing"
else
  echo "SKIP: beach probe (RELIGHT_SHARED_DATA not available)"
fi

# Errors: exit 1, message names the file and the option.
expect_error "in.hdr" "--from" "'bal'" "did you mean 'ball'" -- \
  "$RELIGHT_BIN" probe in.hdr --from bal --out "$tmp/x.exr"
expect_error "small_ball.exr" "--circle 90,50,20" "does not fit inside the 100x100 image" -- \
  "$RELIGHT_BIN" probe "$tmp/small_ball.exr" --from ball --circle 90,50,20 --out "$tmp/x.exr"
expect_error "small_ball.exr" "--circle expects CX,CY,R" -- \
  "$RELIGHT_BIN" probe "$tmp/small_ball.exr" --from ball --circle 50,50 --out "$tmp/x.exr"
expect_error "$tmp/missing.hdr" -- \
  "$RELIGHT_BIN" probe "$tmp/missing.hdr" --from ball --out "$tmp/x.exr"
printf '#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 8 +X 8\n\x01\x02' >"$tmp/corrupt.hdr"
expect_error "$tmp/corrupt.hdr" -- \
  "$RELIGHT_BIN" probe "$tmp/corrupt.hdr" --from angular --out "$tmp/x.exr"
expect_error "--out" ".exr, .hdr or .pfm" -- \
  "$RELIGHT_BIN" probe "$map" --from latlong --out "$tmp/x.png"
expect_error "--width" "even" -- \
  "$RELIGHT_BIN" probe "$map" --from latlong --width 255 --out "$tmp/x.exr"
expect_error "exactly one of --from" -- \
  "$RELIGHT_BIN" probe "$map" --out "$tmp/x.exr"
[[ ! -e $tmp/x.exr ]] || bad "a failed run wrote an output"
echo "probe_cli: all checks passed"
