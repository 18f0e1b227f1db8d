#!/usr/bin/env python3
"""Drives the editor page of `relight-pipeline edit` in headless Chromium (tests/e2e/edit_page.sh).

    edit_page_cdp.py PAGE.html CAPTURE_DIR EDITED_DIR [--chromium BIN]

Talks the DevTools protocol over --remote-debugging-pipe (standard library only). Real mouse
input (Input.dispatchMouseEvent, which Chromium turns into pointer events) paints a stroke and
erases across it on one condition's mask, paints a dot in a new mask set, adds a light point
and a rectangle, moves one light and deletes another; a role is changed through its <select>.
Then Export is clicked, and every Blob download link is fetched and written under EDITED_DIR at
its data-path (a copy of CAPTURE_DIR made by the caller).

Checks, against truths computed here from the dispatched coordinates and brush radii (never
from the page's own arithmetic): the edited mask holds exactly original | stroke - erase; every
other mask is the original pixel for pixel; the new set's mask is exactly the dot; the lights
and roles of the exported manifest are the ones made, every other value as in the original.
Exit 0 when all hold, 1 with one line per problem, 77 when Chromium cannot start.
"""
import argparse
import base64
import json
import math
import os
import select
import shutil
import struct
import subprocess
import sys
import tempfile
import time
import zlib

import yaml


class ChromiumUnavailable(Exception):
    pass


class Cdp:
    def __init__(self, binary, url, profile):
        to_chrome_r, self.to_chrome = os.pipe()
        self.from_chrome, from_chrome_w = os.pipe()

        def fds():
            os.dup2(to_chrome_r, 3)
            os.dup2(from_chrome_w, 4)

        self.log = open(os.path.join(profile, "chrome.log"), "wb")
        try:
            self.proc = subprocess.Popen(
                [binary, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
                 "--remote-debugging-pipe", "--user-data-dir=" + os.path.join(profile, "p"),
                 "--window-size=1280,1000", "--hide-scrollbars", url],
                stdin=subprocess.DEVNULL, stdout=self.log, stderr=self.log,
                preexec_fn=fds, pass_fds=(3, 4))
        except OSError as e:
            raise ChromiumUnavailable("cannot run %s: %s" % (binary, e))
        os.close(to_chrome_r)
        os.close(from_chrome_w)
        self.buf = b""
        self.next_id = 0
        self.session = None

    def close(self):
        try:
            self.call("Browser.close", timeout=5)
        except Exception:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()

    def _read(self, deadline):
        while b"\0" not in self.buf:
            left = deadline - time.time()
            if left <= 0:
                raise TimeoutError("no answer from Chromium")
            ready, _, _ = select.select([self.from_chrome], [], [], left)
            if ready:
                chunk = os.read(self.from_chrome, 1 << 20)
                if not chunk:
                    raise EOFError("Chromium closed the pipe (exit %s)" % self.proc.poll())
                self.buf += chunk
        msg, self.buf = self.buf.split(b"\0", 1)
        return json.loads(msg)

    def call(self, method, params=None, timeout=30, session=True):
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params or {}}
        if session and self.session:
            msg["sessionId"] = self.session
        os.write(self.to_chrome, json.dumps(msg).encode() + b"\0")
        deadline = time.time() + timeout
        while True:
            reply = self._read(deadline)
            if reply.get("id") == self.next_id:
                if "error" in reply:
                    raise RuntimeError("%s: %s" % (method, reply["error"]))
                return reply.get("result", {})

    def js(self, expression, awaiting=False):
        r = self.call("Runtime.evaluate", {"expression": expression, "returnByValue": True,
                                           "awaitPromise": awaiting})
        if "exceptionDetails" in r:
            raise RuntimeError("page script failed: %s\n%s" % (
                r["exceptionDetails"].get("exception", {}).get("description"), expression))
        return r["result"].get("value")

    def mouse(self, kind, x, y, buttons):
        self.call("Input.dispatchMouseEvent", {
            "type": kind, "x": x, "y": y, "button": "left" if kind != "mouseMoved" or buttons else "none",
            "buttons": buttons, "clickCount": 1 if kind != "mouseMoved" else 0})


def start(binary, url, profile):
    try:
        cdp = Cdp(binary, url, profile)
        targets = cdp.call("Target.getTargets", timeout=30, session=False)
    except (ChromiumUnavailable, TimeoutError, EOFError, OSError) as e:
        raise ChromiumUnavailable(str(e))
    pages = [t for t in targets["targetInfos"] if t["type"] == "page"]
    if not pages:
        raise RuntimeError("Chromium opened no page")
    cdp.session = cdp.call("Target.attachToTarget", {"targetId": pages[0]["targetId"],
                                                     "flatten": True}, session=False)["sessionId"]
    return cdp


# ---- PNG reading (any filter, 8-bit grey/grey+alpha/RGB/RGBA, or 16-bit) --------------------
def read_png(data):
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, ihdr = 8, b"", None
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos:pos + 4])
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + n]
        (crc,) = struct.unpack(">I", data[pos + 8 + n:pos + 12 + n])
        assert zlib.crc32(kind + body) & 0xFFFFFFFF == crc, "CRC of %r" % kind
        if kind == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        elif kind == b"IEND":
            break
        pos += 12 + n
    w, h, depth, colour, _, _, interlace = ihdr
    assert interlace == 0 and depth in (8, 16), "unsupported PNG %r" % (ihdr,)
    channels = {0: 1, 2: 3, 4: 2, 6: 4}[colour]
    bpp = channels * depth // 8
    stride = w * bpp
    raw = zlib.decompress(idat)
    assert len(raw) == h * (stride + 1), "IDAT size"
    rows, prev = [], bytearray(stride)
    for j in range(h):
        f, line = raw[j * (stride + 1)], bytearray(raw[j * (stride + 1) + 1:(j + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        prev = line
    # Channel 0 of each pixel, as a fraction of full scale.
    full = 255.0 if depth == 8 else 65535.0
    out = []
    for line in rows:
        for i in range(w):
            at = i * bpp
            v = line[at] if depth == 8 else (line[at] << 8) | line[at + 1]
            out.append(v / full)
    return w, h, out, (depth, colour)


def mask_bits(path):
    with open(path, "rb") as f:
        w, h, v, kind = read_png(f.read())
    return w, h, [1 if x > 0.5 else 0 for x in v], kind


# ---- the truth ------------------------------------------------------------------------------
def capsule(W, H, a, b, r):
    """Pixels (i, j) of a W x H grid whose centre lies within r of segment a-b (grid units)."""
    out = set()
    du, dv = b[0] - a[0], b[1] - a[1]
    n2 = du * du + dv * dv
    for j in range(H):
        for i in range(W):
            cu, cv = i + 0.5, j + 0.5
            t = 0.0 if n2 == 0 else max(0.0, min(1.0, ((cu - a[0]) * du + (cv - a[1]) * dv) / n2))
            eu, ev = cu - (a[0] + t * du), cv - (a[1] + t * dv)
            d2 = eu * eu + ev * ev
            # A centre this close to the rim would make the comparison a matter of rounding.
            assert abs(d2 - r * r) > 1e-6, "pixel (%d, %d) on the brush rim: pick other points" % (i, j)
            if d2 <= r * r:
                out.add((i, j))
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("page")
    ap.add_argument("capture_dir")
    ap.add_argument("edited_dir")
    ap.add_argument("--chromium", default="chromium")
    ap.add_argument("--roundtrip", action="store_true",
                    help="no edits: export at once; the manifest must load as the original and "
                         "every mask must be the original")
    a = ap.parse_args()
    problems = []
    profile = tempfile.mkdtemp(prefix="edit_cdp_")
    try:
        try:
            cdp = start(a.chromium, "file://" + os.path.abspath(a.page), profile)
        except ChromiumUnavailable as e:
            print("SKIP: Chromium cannot start (%s)" % e)
            return 77
        try:
            (roundtrip if a.roundtrip else run)(cdp, a, problems)
        finally:
            cdp.close()
    finally:
        shutil.rmtree(profile, ignore_errors=True)
    for p in problems:
        print("FAIL: " + p)
    return 1 if problems else 0


def wait_ready(cdp):
    deadline = time.time() + 30
    while cdp.js("!!(document.body && document.body.dataset.ready === '1')") is not True:
        if time.time() > deadline:
            raise RuntimeError("the page never became ready (script error?)")
        time.sleep(0.1)


def export(cdp, a):
    """Clicks Export; writes every download under a.edited_dir; returns (text, {path: bytes})."""
    cdp.js("document.getElementById('export-button').click()")
    text = cdp.js("document.getElementById('exported-manifest').textContent")
    files = json.loads(cdp.js(
        "Promise.all([...document.querySelectorAll('#downloads a')].map(a => fetch(a.href)"
        ".then(r => r.arrayBuffer()).then(b => { const u = new Uint8Array(b); let s = '';"
        " for (let q = 0; q < u.length; ++q) s += String.fromCharCode(u[q]);"
        " return {path: a.dataset.path, name: a.download, b64: btoa(s)}; })))"
        ".then(x => JSON.stringify(x))", awaiting=True))
    by_path = {}
    for f in files:
        body = base64.b64decode(f["b64"])
        by_path[f["path"]] = body
        out = os.path.join(a.edited_dir, f["path"])
        os.makedirs(os.path.dirname(out), exist_ok=True)
        with open(out, "wb") as fh:
            fh.write(body)
    print("exported %d files: %s" % (len(files), ", ".join(sorted(by_path))))
    return text, by_path


def roundtrip(cdp, a, problems):
    wait_ready(cdp)
    text, by_path = export(cdp, a)
    name = os.path.basename(a.edited_dir.rstrip("/"))
    original = yaml.safe_load(open(os.path.join(a.capture_dir, "capture.yaml")))
    if yaml.safe_load(text) != original:
        problems.append("the exported manifest does not load as the original")
    for set_name, entries in original.get("mask_sets", {}).items():
        for cid, path in entries.items():
            if path not in by_path:
                problems.append("mask %s was not exported" % path)
                continue
            before = mask_bits(os.path.join(a.capture_dir, path))
            after = mask_bits(os.path.join(a.edited_dir, path))
            if before[:3] != after[:3]:
                problems.append("mask %s differs after a round trip" % path)
    print("round trip of %s: %d files" % (name, len(by_path)))


def run(cdp, a, problems):
    wait_ready(cdp)
    data = cdp.js("JSON.stringify({w: relightEdit.data.width, h: relightEdit.data.height, "
                  "ids: relightEdit.data.conditions.map(c => c.id), "
                  "sets: relightEdit.data.mask_sets.map(s => s.name)})")
    info = json.loads(data)
    W, H, ids = info["w"], info["h"], info["ids"]
    print("page: %d conditions, grid %dx%d, mask sets %s" % (len(ids), W, H, info["sets"]))
    # Every probe was drawn (its canvas is not black).
    for k in range(len(ids)):
        lit = cdp.js("(function(){const c=document.getElementById('canvas-%d');"
                     "const d=c.getContext('2d').getImageData(0,0,c.width,c.height).data;"
                     "let s=0;for(let q=0;q<d.length;q+=4)s+=d[q]+d[q+1]+d[q+2];return s;})()" % k)
        if not lit:
            problems.append("condition %s: its canvas shows no probe" % ids[k])

    def rect(k):
        return json.loads(cdp.js(
            "(function(){const c=document.getElementById('canvas-%d');c.scrollIntoView({block:'center'});"
            "const r=c.getBoundingClientRect();return JSON.stringify([r.left,r.top,r.width,r.height]);})()" % k))

    def grid(r, x, y):
        return ((x - r[0]) * W / r[2], (y - r[1]) * H / r[3])

    def css(r, u, v):
        return (round(r[0] + u * r[2] / W), round(r[1] + v * r[3] / H))

    def drag(points):
        cdp.mouse("mouseMoved", points[0][0], points[0][1], 0)
        cdp.mouse("mousePressed", points[0][0], points[0][1], 1)
        for x, y in points[1:]:
            cdp.mouse("mouseMoved", x, y, 1)
        cdp.mouse("mouseReleased", points[-1][0], points[-1][1], 0)

    def tool(name):
        cdp.js("document.getElementById('tool-%s').click()" % name)

    def radius(r):
        cdp.js("(function(){const e=document.getElementById('brush-radius');e.value='%s';"
               "e.dispatchEvent(new Event('input'));})()" % r)

    edited, dot_k = 1, 0
    # 1. Paint a straight stroke (collinear integer CSS points, so however Chromium coalesces
    #    the moves the painted set is one capsule) and erase across it.
    r = rect(edited)
    tool("paint")
    radius(2.7)
    x0, y0 = css(r, 9.3, 9.2)
    stroke = [(x0 + 9 * n, y0 + 4 * n) for n in range(0, 31)]
    drag(stroke)
    tool("erase")
    radius(1.6)
    ex, ey = css(r, 21.0, 10.0)
    erase = [(ex, ey + 5 * n) for n in range(0, 15)]  # across the stroke
    drag(erase)
    fx, fy = css(r, 40.3, 15.2)
    erase2 = [(fx + 7 * n, fy) for n in range(0, 21)]  # through the window's own mask
    drag(erase2)
    sa, sb = grid(r, *stroke[0]), grid(r, *stroke[-1])
    painted = capsule(W, H, sa, sb, 2.7)
    erased = capsule(W, H, grid(r, *erase[0]), grid(r, *erase[-1]), 1.6) | \
        capsule(W, H, grid(r, *erase2[0]), grid(r, *erase2[-1]), 1.6)
    # 2. A new mask set with one dot on condition 0.
    cdp.js("document.getElementById('new-set').value='edited';document.getElementById('add-set').click()")
    r0 = rect(dot_k)
    tool("paint")
    radius(3.3)
    dx, dy = css(r0, 50.4, 12.6)
    drag([(dx, dy)])
    dot = capsule(W, H, grid(r0, dx, dy), grid(r0, dx, dy), 3.3)
    # 3. Lights: a point on condition 2, a rectangle on 3, move 4's first light, delete 5's.
    r2 = rect(2)
    tool("point")
    px, py = css(r2, 20.5, 10.5)
    drag([(px, py)])
    pu, pv = grid(r2, px, py)
    r3 = rect(3)
    tool("rect")
    qa, qb = css(r3, 5.2, 5.3), css(r3, 12.7, 9.9)
    drag([qa, (qa[0] + 20, qa[1] + 10), qb])
    ga, gb = grid(r3, *qa), grid(r3, *qb)
    want_rect = [math.floor(min(ga[0], gb[0])), math.floor(min(ga[1], gb[1]))]
    want_rect += [math.ceil(max(ga[0], gb[0])) - want_rect[0], math.ceil(max(ga[1], gb[1])) - want_rect[1]]
    original = yaml.safe_load(open(os.path.join(a.capture_dir, "capture.yaml")))
    conds0 = original["conditions"]

    def light_uv(l):
        return ((l["phi"] + 180) / 360 * W, l["theta"] / 180 * H)

    r4 = rect(4)
    tool("move")
    l4 = conds0[4]["lights"][0]
    fu, fv = light_uv(l4)
    m0 = css(r4, fu, fv)
    m1 = (m0[0] + 33, m0[1] + 22)
    drag([m0, (m0[0] + 10, m0[1] + 5), m1])
    mu, mv = grid(r4, *m1)
    r5 = rect(5)
    tool("delete")
    l5 = conds0[5]["lights"][0]
    d0 = css(r5, *light_uv(l5))
    drag([d0])
    # 4. Roles: condition 2 becomes the reference (the old reference becomes normal).
    cdp.js("(function(){const s=document.getElementById('role-2');s.value='reference';"
           "s.dispatchEvent(new Event('change'));})()")
    # 5. Export, and fetch every download link.
    text, by_path = export(cdp, a)
    if "capture.yaml" not in by_path:
        problems.append("no download link for capture.yaml")
        return
    if by_path["capture.yaml"].decode() != text:
        problems.append("the manifest download differs from #exported-manifest")

    # ---- masks: exactly the truth ------------------------------------------------------------
    sets = original.get("mask_sets", {})
    for set_name, entries in sets.items():
        for cid, path in entries.items():
            if path not in by_path:
                problems.append("mask %s/%s (%s) was not exported" % (set_name, cid, path))
                continue
            w0, h0, before, _ = mask_bits(os.path.join(a.capture_dir, path))
            w1, h1, after, kind = mask_bits(os.path.join(a.edited_dir, path))
            if (w1, h1) != (W, H) or (w0, h0) != (W, H):
                problems.append("mask %s: %dx%d exported, %dx%d before, grid %dx%d" % (path, w1, h1, w0, h0, W, H))
                continue
            want = list(before)
            if set_name == info["sets"][0] and cid == ids[edited]:
                for (i, j) in painted:
                    want[j * W + i] = 1
                for (i, j) in erased:
                    want[j * W + i] = 0
                n_before = sum(before)
                n_painted = sum(1 for (i, j) in painted if not before[j * W + i])
                n_erased = sum(1 for (i, j) in erased if (i, j) in painted or before[j * W + i])
                print("edited mask %s: %d pixels before, stroke %d px (%d new), erase %d px (%d removed), %d after"
                      % (path, n_before, len(painted), n_painted, len(erased), n_erased, sum(want)))
                if n_painted < 50 or n_erased < 5:
                    problems.append("the strokes changed too little to test anything")
            bad = [(q % W, q // W) for q in range(W * H) if want[q] != after[q]]
            if bad:
                problems.append("mask %s: %d pixels differ from the truth, e.g. %s" % (path, len(bad), bad[:8]))
    new_path = "masks/edited/%s.png" % ids[dot_k]
    if new_path not in by_path:
        problems.append("the new set's mask %s was not exported (links: %s)" % (new_path, sorted(by_path)))
    else:
        w1, h1, after, kind = mask_bits(os.path.join(a.edited_dir, new_path))
        got = {(q % W, q // W) for q in range(W * H) if after[q]}
        print("new set 'edited': dot of %d pixels, %d exported (PNG depth/colour %s)" % (len(dot), len(got), kind))
        if got != dot or not dot:
            problems.append("new mask %s: %d pixels, expected the %d of the dot; differ at %s"
                            % (new_path, len(got), len(dot), sorted(got ^ dot)[:8]))

    # ---- manifest: what was made, and everything else as it was ---------------------------------
    m = yaml.safe_load(text)
    for key in original:
        if key not in ("conditions", "mask_sets") and m.get(key) != original[key]:
            problems.append("top-level %s changed: %r -> %r" % (key, original[key], m.get(key)))
    if len(m["conditions"]) != len(conds0):
        problems.append("condition count %d -> %d" % (len(conds0), len(m["conditions"])))
        return
    old_ref = [k for k, c in enumerate(conds0) if c.get("role") == "reference"]
    new_ref = [k for k, c in enumerate(m["conditions"]) if c.get("role") == "reference"]
    if new_ref != [2]:
        problems.append("references %s after making condition 2 the reference (before: %s)" % (new_ref, old_ref))
    for k, (c0, c1) in enumerate(zip(conds0, m["conditions"])):
        rest0 = {x: y for x, y in c0.items() if x not in ("lights", "role")}
        rest1 = {x: y for x, y in c1.items() if x not in ("lights", "role")}
        if rest0 != rest1:
            problems.append("condition %s: fields changed: %r -> %r" % (c0["id"], rest0, rest1))
        if k not in (2, 3, 4, 5) and c0.get("lights") != c1.get("lights"):
            problems.append("condition %s: lights changed without an edit" % c0["id"])
        if k not in (2,) + tuple(old_ref) and c0.get("role") != c1.get("role"):
            problems.append("condition %s: role changed without an edit" % c0["id"])
    l2 = m["conditions"][2]["lights"]
    if l2[:-1] != conds0[2].get("lights", []) or "theta" not in l2[-1]:
        problems.append("condition 2: expected the old lights and one point more, found %r" % l2)
    else:
        want = (180 * pv / H, 360 * pu / W - 180)
        if abs(l2[-1]["theta"] - want[0]) > 1e-3 or abs(l2[-1]["phi"] - want[1]) > 1e-3:
            problems.append("condition 2: new point %r, expected theta %.4f phi %.4f" % (l2[-1], *want))
    l3 = m["conditions"][3]["lights"]
    if l3[:-1] != conds0[3].get("lights", []) or l3[-1] != {"rect": want_rect}:
        problems.append("condition 3: expected the old lights and rect %s, found %r" % (want_rect, l3))
    l4n = m["conditions"][4]["lights"]
    want4 = (180 * mv / H, 360 * mu / W - 180)
    if len(l4n) != len(conds0[4]["lights"]) or abs(l4n[0]["theta"] - want4[0]) > 1e-3 or \
            abs(l4n[0]["phi"] - want4[1]) > 1e-3 or l4n[1:] != conds0[4]["lights"][1:]:
        problems.append("condition 4: first light should move to theta %.4f phi %.4f: %r -> %r"
                        % (want4[0], want4[1], conds0[4]["lights"], l4n))
    l5n = m["conditions"][5].get("lights", [])
    if l5n != conds0[5]["lights"][1:]:
        problems.append("condition 5: first light should be deleted: %r -> %r" % (conds0[5]["lights"], l5n))
    print("lights: point theta %.2f phi %.2f; rect %s; moved to theta %.2f phi %.2f; deleted one of %d"
          % (180 * pv / H, 360 * pu / W - 180, want_rect, want4[0], want4[1], len(conds0[5]["lights"])))


if __name__ == "__main__":
    sys.exit(main())
