#!/usr/bin/env bash
# Free-form relighting from HDR brackets (thesis 6.1 with the office room's exposure handling):
# a synthetic free-form capture whose every condition is re-shot as two 8-bit gamma-2.2
# brackets two stops apart, a third of the conditions one stop brighter and a third one stop
# darker than the reference (as a hand-held capture in Program mode would be), so every object
# picture and every ball goes through hdr_merge, into the reference picture's units.
# Asserts:
#  - the relit frames against ground truth: relative RMSE per frame below 40%, and within 2%
#    of the error of the one-exposure capture the brackets were made from (24 lights: both
#    measure 0.286; the light count, not the exposures, sets it);
#  - the light directions found on the merged balls agree with truth as well as on the LDR
#    pictures (mean error below 5 degrees);
#  - the test can fail: the same brackets with the shutters written as if every condition had
#    been shot at the reference's (the exposure differences mishandled) are far off truth
#    (relative RMSE above 1.5x the right one).
set -euo pipefail
src="${RELIGHT_SOURCE_DIR:?}"
bin="${RELIGHT_BIN:?}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cd "$src"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$bin" synth --kind free_form --conditions 24 --size 96x72 --out "$tmp/ff" > /dev/null
# Re-shoot: decode each gamma-2.2 PNG, scale its linear values by 2^s and 2^(s-2) (clipped,
# re-encoded) and write a capture with those two brackets per condition.
/usr/bin/python3 - "$tmp/ff" <<'PY'
import re, struct, sys, zlib
d = sys.argv[1]

def read_png(p):
    b = open(p, "rb").read()
    assert b[:8] == b"\x89PNG\r\n\x1a\n", p
    i, idat, w = 8, b"", None
    while i < len(b):
        n, t = struct.unpack(">I4s", b[i:i + 8])
        c = b[i + 8:i + 8 + n]
        if t == b"IHDR":
            w, h, depth, ctype = struct.unpack(">IIBB", c[:10])
            assert depth == 8 and ctype in (0, 2), (p, depth, ctype)
            ch = 3 if ctype == 2 else 1
        elif t == b"IDAT":
            idat += c
        i += 12 + n
    raw, stride, out, prev = zlib.decompress(idat), w * ch, [], bytearray(w * ch)
    for y in range(h):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for x in range(stride):
            a = line[x - ch] if x >= ch else 0
            up = prev[x]
            c0 = prev[x - ch] if x >= ch else 0
            if f == 1: line[x] = (line[x] + a) & 255
            elif f == 2: line[x] = (line[x] + up) & 255
            elif f == 3: line[x] = (line[x] + (a + up) // 2) & 255
            elif f == 4:
                pa, pb, pc = abs(up - c0), abs(a - c0), abs(a + up - 2 * c0)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else up if pb <= pc else c0)) & 255
        out.append(bytes(line))
        prev = line
    return w, h, ch, out

def write_png(p, w, h, ch, rows):
    raw = b"".join(b"\x00" + r for r in rows)
    def chunk(t, c):
        return struct.pack(">I", len(c)) + t + c + struct.pack(">I", zlib.crc32(t + c) & 0xffffffff)
    ctype = 2 if ch == 3 else 0
    open(p, "wb").write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, ctype, 0, 0, 0))
                        + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))

def lut(gain):  # 8-bit gamma code -> code after scaling the linear value by gain
    return bytes(min(255, round(255 * min(1.0, gain * (v / 255) ** 2.2) ** (1 / 2.2))) for v in range(256))

def shutter_s(label):
    m = re.fullmatch(r"1/([0-9.]+)", label)
    return 1 / float(m.group(1)) if m else float(label.rstrip('s"'))

y = open(f"{d}/capture.yaml").read()
label = re.search(r"shutter: '([^']+)'", y).group(1)
t = shutter_s(label)
ok, wrong, stops_of = [], [], {}
for line in y.split("\n"):
    m = re.match(r"      - \{image: images/(light_\d+)\.png, shutter: '[^']+'\}", line)
    if not m:
        ok.append(line); wrong.append(line)
        continue
    cid = m.group(1)
    k = int(cid.split("_")[1])
    s = 0 if k == 0 else (k % 3) - 1  # the reference at 0; then +0, +1, -1 stops
    stops_of[cid] = s
    w, h, ch, rows = read_png(f"{d}/images/{cid}.png")
    for name, stops in (("a", s), ("b", s - 2)):
        table = lut(2.0 ** stops)
        write_png(f"{d}/images/{cid}_{name}.png", w, h, ch, [r.translate(table) for r in rows])
    for name, stops in (("a", s), ("b", s - 2)):
        ok.append(f"      - {{image: images/{cid}_{name}.png, shutter: {t * 2.0 ** stops!r}}}")
        wrong.append(f"      - {{image: images/{cid}_{name}.png, shutter: {t * 2.0 ** (stops - s)!r}}}")
# The balls: the same two brackets, merged before the highlight is looked for.
def probes(lines, mishandle):
    out = []
    for l in lines:
        m = re.match(r"    probe: \{image: images/(light_\d+)\.png, (circle: \[[^]]*\])\}", l)
        if not m:
            out.append(l)
            continue
        cid, s = m.group(1), stops_of[m.group(1)]
        base = -s if mishandle else 0
        out.append(f"    probe: {{{m.group(2)}, brackets: [{{image: images/{cid}_a.png, "
                   f"shutter: {t * 2.0 ** (s + base)!r}}}, {{image: images/{cid}_b.png, "
                   f"shutter: {t * 2.0 ** (s - 2 + base)!r}}}]}}")
    return out
open(f"{d}/capture_hdr.yaml", "w").write("\n".join(probes(ok, False)))
open(f"{d}/capture_wrong.yaml", "w").write("\n".join(probes(wrong, True)))
PY
for c in capture capture_hdr capture_wrong; do
  "$bin" validate "$tmp/ff/$c.yaml" > "$tmp/validate.txt" 2>&1 || { cat "$tmp/validate.txt"; fail "$c.yaml invalid"; }
done
run() {  # capture, out
  "$bin" run pipelines/free_form.yaml --capture "$tmp/ff/$1.yaml" --out "$2" \
    --cache "$tmp/cache" --set render.rotations=2 --set render.normalise=none \
    --set "render.working_resolution=[64, 32]" > "$tmp/log.txt" 2>&1 ||
    { cat "$tmp/log.txt"; fail "run $1"; }
}
metric() {  # metrics.json -> max relative RMSE over frames
  /usr/bin/python3 -c "import json,sys; m=json.load(open(sys.argv[1])); print(max(f['relative_rmse'] for f in m['frames']))" "$1"
}
directions() {  # highlights.json -> mean direction error vs truth, degrees
  /usr/bin/python3 - "$1" "$tmp/ff/truth/directions.txt" <<'PY'
import json, math, sys
h = json.load(open(sys.argv[1]))["lights"]
t = [list(map(float, l.split())) for l in open(sys.argv[2]) if l.strip()]
e = [math.degrees(math.acos(max(-1, min(1, sum(a * b for a, b in zip(l["direction"], v)))))) for l, v in zip(h, t)]
print(f"{sum(e) / len(e):.3f}")
PY
}
run capture "$tmp/ldr"
run capture_hdr "$tmp/hdr"
ldr=$(metric "$tmp/ldr/metrics.json")
hdr=$(metric "$tmp/hdr/metrics.json")
dl=$(directions "$tmp/ldr/highlights.json")
dh=$(directions "$tmp/hdr/highlights.json")
echo "one exposure: max relative RMSE $ldr, directions $dl deg; brackets at +-1 stop: $hdr, directions $dh deg"
/usr/bin/python3 -c "import sys; sys.exit(0 if $hdr < 0.4 and $hdr < $ldr + 0.02 else 1)" ||
  fail "HDR brackets relit with max relative RMSE $hdr (one exposure: $ldr)"
/usr/bin/python3 -c "import sys; sys.exit(0 if $dh < 5 else 1)" || fail "directions on merged balls $dh deg off"
run capture_wrong "$tmp/wrong"
wrong=$(metric "$tmp/wrong/metrics.json")
echo "shutters mishandled: max relative RMSE $wrong"
/usr/bin/python3 -c "import sys; sys.exit(0 if $wrong > 1.5 * $hdr else 1)" ||
  fail "mishandled exposures ($wrong) should be far worse than handled ($hdr)"
echo "ok"
