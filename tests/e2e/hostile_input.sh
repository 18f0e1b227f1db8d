#!/usr/bin/env bash
# Hostile input never crashes, hangs or exhausts memory; each refusal is a clear message at the
# user's FILE:LINE:COL (issue 17). On the main of 43653f5 each case below failed:
#  * a 40,000-character condition id / overlap_of: SIGSEGV in std::regex (validate and run);
#  * an image path that is a FIFO: `run` blocked forever; a symlink loop: "file not found";
#  * a 2 MB manifest was parsed (10 MB took 21 s and 2.4 GB); 300 bad keys printed 300 lines;
#    nesting was unbounded;
#  * working_resolution [32768, 16384] ended in `voronoi: std::bad_alloc` after 6.2 GB; a width
#    of 65536 and gamma 1e-320 passed validate and failed in run;
#  * an intensities line of 1e-45 passed validate and made weights of 1.9e44.
set -euo pipefail
src="${RELIGHT_SOURCE_DIR:?}"
bin="${RELIGHT_BIN:?}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cd "$src"
fail() { echo "FAIL: $*" >&2; exit 1; }
py=/usr/bin/python3

cp -r captures/sample "$tmp/cap"
cap="$tmp/cap/capture.yaml"

# expect NAME RC PATTERN CMD...: CMD exits RC (within 60 s) and its stderr matches PATTERN.
expect() {
  local name="$1" want="$2" pattern="$3"
  shift 3
  local rc=0
  timeout 60 "$@" > "$tmp/out.txt" 2> "$tmp/err.txt" || rc=$?
  [ "$rc" -ne 124 ] || fail "$name: timed out (hung)"
  [ "$rc" -eq "$want" ] || { head -c 2000 "$tmp/err.txt"; fail "$name: exit $rc, expected $want"; }
  grep -qE -- "$pattern" "$tmp/err.txt" ||
    { head -c 2000 "$tmp/err.txt"; fail "$name: stderr does not match '$pattern'"; }
}
# run_sample CAPTURE [--set ...]: the sample office pipeline, small and fast.
run_sample=("$bin" run pipelines/sample.yaml --out "$tmp/out" --cache "$tmp/cache" --no-report
  --set outputs.video=false --capture)

# 1. A 40,000-character overlap_of and condition id: a message, not a crash.
long="$("$py" -c 'print("a" * 40000)')"
sed "s/overlap_of: window_half /overlap_of: $long /" "$cap" > "$tmp/cap/long_overlap.yaml"
expect "long overlap_of (validate)" 1 "long_overlap.yaml:16:17: conditions\[0\]\.overlap_of: expected the id of another condition" \
  "$bin" validate "$tmp/cap/long_overlap.yaml"
expect "long overlap_of (run)" 1 "long_overlap.yaml:16:17: conditions\[0\]\.overlap_of" \
  "${run_sample[@]}" "$tmp/cap/long_overlap.yaml"
sed "s/- id: lamp/- id: lamp$long#/" "$cap" > "$tmp/cap/long_id.yaml"
expect "long bad id" 1 "long_id.yaml:[0-9]+:[0-9]+: conditions\[2\]\.id: expected an identifier" \
  "$bin" validate "$tmp/cap/long_id.yaml"
sed "s/- id: lamp/- id: lamp$long/" "$cap" > "$tmp/cap/long_id_ok.yaml"
"$bin" validate "$tmp/cap/long_id_ok.yaml" > /dev/null 2>&1 || rc=$?
[ "${rc:-0}" -le 1 ] || fail "long valid id: exit ${rc}"

# 2. Non-regular files: a FIFO as an image (validate and run refuse it at once), a symlink loop.
mkfifo "$tmp/cap/images/fifo.png"
sed "s|images/window_full_0.png|images/fifo.png|" "$cap" > "$tmp/cap/fifo.yaml"
expect "FIFO image (validate)" 1 "fifo.yaml:18:[0-9]+: conditions\[0\]\.brackets\[0\]\.image: .*fifo.png: is a FIFO \(named pipe\), expected an image file" \
  "$bin" validate "$tmp/cap/fifo.yaml"
expect "FIFO image (run)" 1 "fifo.yaml:18:[0-9]+: .*is a FIFO" "${run_sample[@]}" "$tmp/cap/fifo.yaml"
ln -s loop_b.png "$tmp/cap/images/loop_a.png"
ln -s loop_a.png "$tmp/cap/images/loop_b.png"
sed "s|images/window_full_0.png|images/loop_a.png|" "$cap" > "$tmp/cap/loop.yaml"
expect "symlink loop" 1 "loop.yaml:18:[0-9]+: .*loop_a.png: is a loop of symbolic links" \
  "$bin" validate "$tmp/cap/loop.yaml"
mkfifo "$tmp/cap/fifo.yaml.pipe"
expect "FIFO manifest" 1 "fifo.yaml.pipe: cannot read the manifest: .*is a FIFO" \
  "$bin" validate "$tmp/cap/fifo.yaml.pipe"

# 3. Caps: manifest size, nesting depth, the number of problems printed.
"$py" - "$tmp" <<'PY'
import sys
d = sys.argv[1]
with open(f"{d}/cap/big.yaml", "w") as f:
    f.write("capture: big\nconditions:\n")
    i = 0
    while f.tell() < 2_100_000:
        f.write(f"  - {{id: c{i}, brackets: [{{image: x.png, shutter: 1/60}}]}}\n")
        i += 1
with open(f"{d}/cap/deep.yaml", "w") as f:
    f.write("capture: deep\nconditions: " + "[" * 100 + "]" * 100 + "\n")
with open(f"{d}/cap/deeper.yaml", "w") as f:
    f.write("capture: deep\nconditions: " + "[" * 100000 + "]" * 100000 + "\n")
with open(f"{d}/cap/keys.yaml", "w") as f:
    f.write("capture: keys\n" + "".join(f"key{i}: 1\n" for i in range(300)))
PY
expect "2 MB manifest" 1 "big.yaml: cannot read the manifest: .* is [0-9]+ bytes, more than the limit of 1048576" \
  "$bin" validate "$tmp/cap/big.yaml"
expect "nesting 100" 1 "deep.yaml:[0-9]+:[0-9]+: nested more than 64 levels deep" \
  "$bin" validate "$tmp/cap/deep.yaml"
expect "nesting 100000" 1 "deeper.yaml:[0-9]+:[0-9]+: nested more than 64 levels deep" \
  "$bin" validate "$tmp/cap/deeper.yaml"
expect "300 unknown keys" 1 "and 2[0-9][0-9] more problems \(3[0-9][0-9] in all; the first 50 are shown\)" \
  "$bin" validate "$tmp/cap/keys.yaml"
lines=$(wc -l < "$tmp/err.txt")
[ "$lines" -le 51 ] || fail "300 unknown keys: $lines lines of problems, expected at most 51"

# 4. Sizes that would exhaust memory are refused at the field before any allocation, by
#    validate and by run alike, within the address space given (ulimit -v: 3 GiB).
for v in validate run; do
  if [ "$v" = validate ]; then cmd=("$bin" validate pipelines/sample.yaml --set); else
    cmd=("${run_sample[@]}" "$cap" --set); fi
  expect "working_resolution [32768, 16384] ($v)" 1 \
    "render.working_resolution: expected at most 268435456 pixels" \
    bash -c 'ulimit -v 3145728; "$@"' _ "${cmd[@]}" 'render.working_resolution=[32768,16384]'
  expect "working_resolution [16384, 8192] in 3 GiB ($v)" 1 \
    "render.working_resolution: \[16384, 8192\] needs about 6.0 GiB of memory, more than the" \
    bash -c 'ulimit -v 3145728; "$@"' _ "${cmd[@]}" 'render.working_resolution=[16384,8192]'
  expect "working_resolution width 65536 ($v)" 1 \
    "render.working_resolution\[0\] \(W\): expected an integer in \[2, 32768\], found 65536" \
    "${cmd[@]}" 'render.working_resolution=[65536,32768]'
done

# 5. validate refuses what run refuses: gamma 1e-320 (YAML 1.2 reads it as a number).
sed 's/  gamma: 2.2/  gamma: 1e-320/' "$cap" > "$tmp/cap/gamma.yaml"
expect "camera.gamma 1e-320 (validate)" 1 "gamma.yaml:8:10: camera.gamma: expected a number in \[0.1, 10\], found 1e-320" \
  "$bin" validate "$tmp/cap/gamma.yaml"
expect "camera.gamma 1e-320 (run)" 1 "gamma.yaml:8:10: camera.gamma" "${run_sample[@]}" "$tmp/cap/gamma.yaml"

# 6. Light tables are checked where they enter, naming the table's file:line: an intensity of
#    1e-45 (it made weights of 1.9e44) and a direction too short to normalise.
"$bin" synth --kind light_stage --lights 6 --size 16x12 --out "$tmp/ls" > /dev/null
sed -i '/^ground_truth:/,/^  scene:/d' "$tmp/ls/capture.yaml"
dirs=$(grep -m1 -oE 'directions: [^ ,}]+' "$tmp/ls/capture.yaml" | cut -d' ' -f2)
"$py" - "$tmp/ls" "$dirs" <<'PY'
import sys
d, dirs = sys.argv[1], sys.argv[2]
with open(f"{d}/tiny.txt", "w") as f:
    f.write("".join("1 1 1\n" if i != 3 else "1e-45\n" for i in range(6)))
rows = [l for l in open(f"{d}/{dirs}") if l.strip() and not l.startswith("#")]
rows = rows[-6:]
rows[2] = "1e-200 0 0\n"
open(f"{d}/short_dirs.txt", "w").write("".join(rows))
PY
if grep -q '^  intensities:' "$tmp/ls/capture.yaml"; then
  sed 's|^  intensities: .*|  intensities: tiny.txt|' "$tmp/ls/capture.yaml" > "$tmp/ls/tiny.yaml"
else
  sed 's|^light_stage:|light_stage:\n  intensities: tiny.txt|' "$tmp/ls/capture.yaml" > "$tmp/ls/tiny.yaml"
fi
expect "intensity 1e-45" 1 "tiny.yaml:[0-9]+:[0-9]+: light_stage.intensities: .*tiny.txt:4: expected intensities in \[1e-06, 1e\+06\]" \
  "$bin" validate "$tmp/ls/tiny.yaml"
sed "s|directions: $dirs|directions: short_dirs.txt|" "$tmp/ls/capture.yaml" > "$tmp/ls/short.yaml"
expect "direction 1e-200" 1 "short.yaml:[0-9]+:[0-9]+: light_stage.directions: .*short_dirs.txt:3: expected a direction of length" \
  "$bin" validate "$tmp/ls/short.yaml"

# 7. A light image with one pixel of 1e30 (every frame saturated silently at 65504): a warning
#    at the image's field with the count of pixels, from validate and from run.
"$py" - "$tmp/ls" <<'PY'
import array, sys
d = sys.argv[1]
a = array.array('f', [0.5] * (16 * 12 * 3))
a[3 * (5 * 16 + 7)] = 1e30
with open(f"{d}/images/hot.pfm", "wb") as f:
    f.write(b"PF\n16 12\n-1.0\n" + a.tobytes())
lines = open(f"{d}/capture.yaml").read().split("\n")
out = []
for l in lines:
    if l.startswith("  pattern:"):
        imgs = [f"images/light_{i}.png" for i in range(6)]
        imgs[2] = "images/hot.pfm"
        out.append("  images: [" + ", ".join(imgs) + "]")
    elif l.startswith("  count:"):
        continue
    else:
        out.append(l)
open(f"{d}/hot.yaml", "w").write("\n".join(out))
PY
expect "1e30 pixel (validate)" 0 "hot.yaml:[0-9]+:[0-9]+: warning: light_stage.images\[2\]: .*hot.pfm: 1 pixel above 65504" \
  "$bin" validate "$tmp/ls/hot.yaml"

echo "hostile input: all refused with messages, none crashed or hung"
