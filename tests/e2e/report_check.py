#!/usr/bin/env python3
"""Checks a report.html written by `relight-pipeline run` (used by tests/e2e/report_*.sh).

    report_check.py REPORT.html [--id ID]... [--missing TEXT]... [--status ok|no-work|failed]
                    [--dom DUMPED_DOM.html]

Static checks: every <img> is a data:image/png;base64 URI holding a valid PNG (signature, chunk
CRCs, IDAT inflating to exactly the bytes its IHDR needs); every <video> is a data: URI or a
relative link to a file that exists; nothing references an external URL (http:, https:, file:);
each --id exists; each --missing TEXT appears in a placeholder (data-missing attribute);
--status matches the run-status element. With --dom (Chromium's --dump-dom of the page): the
page's own script found every image loaded (img.complete && naturalWidth > 0).
Exits 1 with one line per problem.
"""
import argparse
import base64
import html.parser
import os
import re
import struct
import sys
import zlib


class Collect(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.imgs, self.videos, self.ids, self.missing, self.links = [], [], set(), [], []
        self.attrs_of = {}

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
            self.attrs_of[a["id"]] = a
        if tag == "img":
            self.imgs.append(a)
        if tag == "video":
            self.videos.append(a)
        if "data-missing" in a:
            self.missing.append(a["data-missing"])
        if tag == "a" and "href" in a:
            self.links.append(a["href"])


def png_problem(data):
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        return "not a PNG signature"
    pos, idat, ihdr = 8, b"", None
    while pos + 8 <= len(data):
        (n,) = struct.unpack(">I", data[pos:pos + 4])
        kind = data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + n]
        if len(body) != n or pos + 12 + n > len(data):
            return "truncated chunk %r" % kind
        (crc,) = struct.unpack(">I", data[pos + 8 + n:pos + 12 + n])
        if zlib.crc32(kind + body) & 0xFFFFFFFF != crc:
            return "CRC mismatch in chunk %r" % kind
        if kind == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", body)
        if kind == b"IDAT":
            idat += body
        if kind == b"IEND":
            break
        pos += 12 + n
    if ihdr is None:
        return "no IHDR"
    w, h, depth, colour, _, _, interlace = ihdr
    channels = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}.get(colour)
    if channels is None or w == 0 or h == 0:
        return "bad IHDR %r" % (ihdr,)
    try:
        raw = zlib.decompress(idat)
    except zlib.error as e:
        return "IDAT does not inflate: %s" % e
    if interlace == 0:
        need = h * (1 + (w * channels * depth + 7) // 8)
        if len(raw) != need:
            return "IDAT holds %d bytes, IHDR needs %d" % (len(raw), need)
    return None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("report")
    ap.add_argument("--id", action="append", default=[])
    ap.add_argument("--missing", action="append", default=[])
    ap.add_argument("--status")
    ap.add_argument("--dom")
    ap.add_argument("--min-images", type=int, default=1)
    args = ap.parse_args()
    text = open(args.report, encoding="utf-8").read()
    problems = []
    c = Collect()
    c.feed(text)
    # No external references of any kind: no scheme other than data: in src/href, no URL text.
    for m in re.finditer(r'(?:src|href)\s*=\s*"([^"]*)"', text):
        v = m.group(1)
        if re.match(r"^[a-zA-Z][a-zA-Z0-9+.-]*:", v) and not v.startswith("data:"):
            problems.append("external reference: %s" % v[:80])
    for pat in (r"https?://", r"file://", r"url\(\s*['\"]?(?!data:)"):
        if re.search(pat, text):
            problems.append("external URL pattern %r found" % pat)
    if len(c.imgs) < args.min_images:
        problems.append("%d images, expected at least %d" % (len(c.imgs), args.min_images))
    for a in c.imgs:
        src, name = a.get("src", ""), a.get("data-name", "?")
        prefix = "data:image/png;base64,"
        if not src.startswith(prefix):
            problems.append("image %s: src is not a PNG data URI" % name)
            continue
        try:
            data = base64.b64decode(src[len(prefix):], validate=True)
        except Exception as e:  # noqa: BLE001
            problems.append("image %s: bad base64: %s" % (name, e))
            continue
        p = png_problem(data)
        if p:
            problems.append("image %s: %s" % (name, p))
    base = os.path.dirname(os.path.abspath(args.report))
    for v in c.videos:
        src = v.get("src", "")
        if not (src.startswith("data:video/") or os.path.exists(os.path.join(base, src))):
            problems.append("video %s: neither embedded nor a relative file" % v.get("data-name"))
    for href in c.links:
        if not href.startswith("data:") and not os.path.exists(os.path.join(base, href)):
            problems.append("link to a missing file: %s" % href)
    for i in args.id:
        if i not in c.ids:
            problems.append("no element with id %r" % i)
    for m in args.missing:
        if not any(m in x for x in c.missing):
            problems.append("no placeholder for %r (placeholders: %s)" % (m, c.missing))
    if args.status:
        got = c.attrs_of.get("run-status", {}).get("data-status")
        if got != args.status:
            problems.append("run status %r, expected %r" % (got, args.status))
    if args.dom:
        d = Collect()
        d.feed(open(args.dom, encoding="utf-8", errors="replace").read())
        st = d.attrs_of.get("load-status")
        if st is None or "data-images" not in st:
            problems.append("the page's load check did not run in the browser")
        else:
            n, ok = int(st["data-images"]), int(st["data-images-loaded"])
            if n != len(c.imgs) or ok != n:
                problems.append("browser: %d of %d images loaded (page has %d)" % (ok, n, len(c.imgs)))
            bad = [a.get("data-name") for a in d.imgs if a.get("data-loaded") != "yes"]
            if bad:
                problems.append("browser: not loaded: %s" % bad)
            print("browser: %s of %s images loaded; videos %s of %s ready" % (
                ok, n, st.get("data-videos-loaded"), st.get("data-videos")))
    print("report: %d images, %d videos, %d placeholders, %d ids, %d KB" % (
        len(c.imgs), len(c.videos), len(c.missing), len(c.ids), len(text) // 1024))
    for p in problems:
        print("FAIL:", p)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
