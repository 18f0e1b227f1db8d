#!/usr/bin/env python3
"""Compare two lat-long maps (PFM files) for the probe e2e tests, standard library only.

relative RMSE = sqrt(sum_w |a - b|^2 / sum_w |b|^2) over RGB, each pixel weighted by its solid
angle (sin theta), using only pixels whose centre direction is more than --rim-deg degrees away
from -z (the mirror ball's rim, where it compresses a whole ring of directions into a pixel)
and more than --pole-deg away from +-y. Pixel (i, j) of a W x H map has
phi = 2 pi (i + 0.5) / W - pi, theta = pi (j + 0.5) / H and d = (sin t sin p, cos t, sin t cos p)
(DESIGN.md "Conventions"). Prints one line; exits 1 when the error exceeds --max.
"""
import argparse
import math
import struct
import sys


def read_pfm(path):
    with open(path, "rb") as f:
        data = f.read()
    tokens, pos = [], 0
    while len(tokens) < 4:
        while data[pos:pos + 1].isspace():
            pos += 1
        start = pos
        while not data[pos:pos + 1].isspace():
            pos += 1
        tokens.append(data[start:pos].decode("ascii"))
    pos += 1  # the single whitespace byte after the scale
    kind, w, h, scale = tokens[0], int(tokens[1]), int(tokens[2]), float(tokens[3])
    ch = {"PF": 3, "Pf": 1}[kind]
    fmt = ("<" if scale < 0 else ">") + "f" * (w * h * ch)
    values = struct.unpack_from(fmt, data, pos)
    rows = []
    for j in range(h):  # PFM rows are bottom-up: flip to top-first
        base = (h - 1 - j) * w * ch
        rows.append([values[base + i * ch: base + i * ch + ch] for i in range(w)])
    return w, h, rows


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("a")
    ap.add_argument("b", help="reference")
    ap.add_argument("--rim-deg", type=float, default=30.0)
    ap.add_argument("--pole-deg", type=float, default=0.0)
    ap.add_argument("--max", type=float, required=True, help="largest relative RMSE allowed")
    ap.add_argument("--label", default="")
    o = ap.parse_args()
    wa, ha, a = read_pfm(o.a)
    wb, hb, b = read_pfm(o.b)
    if (wa, ha) != (wb, hb):
        print(f"{o.label}: size mismatch {wa}x{ha} vs {wb}x{hb}")
        return 1
    num = den = 0.0
    used = 0
    cos_rim = math.cos(math.radians(o.rim_deg))
    pole = math.radians(o.pole_deg)
    for j in range(ha):
        theta = math.pi * (j + 0.5) / ha
        if theta < pole or theta > math.pi - pole:
            continue
        w = math.sin(theta)
        for i in range(wa):
            phi = 2 * math.pi * (i + 0.5) / wa - math.pi
            z = math.sin(theta) * math.cos(phi)
            if -z > cos_rim:  # within rim-deg of -z
                continue
            used += 1
            for c in range(len(a[j][i])):
                num += w * (a[j][i][c] - b[j][i][c]) ** 2
                den += w * b[j][i][c] ** 2
    err = math.sqrt(num / den) if den > 0 else float("inf")
    verdict = "ok" if err <= o.max else "FAIL"
    print(f"{o.label}: relative RMSE {err:.4g} (max {o.max}) over {used} of {wa * ha} pixels "
          f"(rim {o.rim_deg} deg, poles {o.pole_deg} deg excluded) {verdict}")
    return 0 if err <= o.max else 1


if __name__ == "__main__":
    sys.exit(main())
