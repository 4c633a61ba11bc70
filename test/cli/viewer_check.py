#!/usr/bin/env python3
"""Helpers of viewer_test.sh (no third-party modules).

  viewer_check.py data PAGE.html              print the page's embedded data as JSON
  viewer_check.py panel DOM.html PAGE.html K  check that the decision panel of the DOM shows
                                              decision K's recorded values (exit 1 if not)
  viewer_check.py diff A.png B.png X0 Y0 X1 Y1  print how many pixels differ in the box
  viewer_check.py rows DOM.html               print the table's rows: kind and first column
"""
import json
import re
import struct
import sys
import zlib


def page_data(path):
    text = open(path, encoding="utf-8").read()
    m = re.search(r'<script type="application/json" id="data">(.*?)</script>', text, re.S)
    return json.loads(m.group(1))


def read_png(path):
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    at, idat, w = 8, b"", 0
    while at < len(data):
        n, kind = struct.unpack(">I4s", data[at:at + 8])
        body = data[at + 8:at + 8 + n]
        if kind == b"IHDR":
            w, h, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and interlace == 0, "unsupported PNG"
            bpp = {2: 3, 6: 4, 0: 1, 4: 2}[ctype]
        elif kind == b"IDAT":
            idat += body
        at += 12 + n
    raw = zlib.decompress(idat)
    stride = w * bpp
    rows, prev, k = [], bytearray(stride), 0
    for _ in range(h):
        f = raw[k]
        line = bytearray(raw[k + 1:k + 1 + stride])
        k += 1 + stride
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            if f == 1: line[i] = (line[i] + a) & 255
            elif f == 2: line[i] = (line[i] + b) & 255
            elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        prev = line
    return w, h, bpp, rows


def main():
    cmd = sys.argv[1]
    if cmd == "data":
        print(json.dumps(page_data(sys.argv[2])))
    elif cmd == "panel":
        dom = open(sys.argv[2], encoding="utf-8").read()
        d = page_data(sys.argv[3])["entries"][0]["episode"]["decisions"][int(sys.argv[4]) - 1]
        bad = 0
        for pol in ("local", "global"):
            for term in ("U", "h", "J", "D", "P"):
                m = re.search(r'id="term-%s-%s"[^>]*>([^<]*)<' % (pol, term), dom)
                v = d[pol][term]
                want = "-" if v is None else "%.3f" % v
                got = m.group(1) if m else None
                if got != want:
                    print("%s %s: shown %r, recorded %r" % (pol, term, got, want))
                    bad += 1
        for field, key in (("dec-reason", "reason"), ("dec-chosen", "chosen")):
            m = re.search(r'id="%s"[^>]*>([^<]*)<' % field, dom)
            if not m or m.group(1) != d[key]:
                print("%s: shown %r, recorded %r" % (field, m.group(1) if m else None, d[key]))
                bad += 1
        sys.exit(1 if bad else 0)
    elif cmd == "diff":
        wa, ha, ba, ra = read_png(sys.argv[2])
        wb, hb, bb, rb = read_png(sys.argv[3])
        x0, y0, x1, y1 = (int(v) for v in sys.argv[4:8])
        n = 0
        for y in range(y0, min(y1, ha, hb)):
            la, lb = ra[y], rb[y]
            for x in range(x0, min(x1, wa, wb)):
                if la[x * ba:x * ba + 3] != lb[x * bb:x * bb + 3]:
                    n += 1
        print(n)
    elif cmd == "rows":
        dom = open(sys.argv[2], encoding="utf-8").read()
        body = re.search(r'<tbody id="table-body"[^>]*>(.*?)</tbody>', dom, re.S).group(1)
        for m in re.finditer(r'<tr[^>]*data-kind="([^"]*)"[^>]*><td>([^<]*)</td>', body):
            print(m.group(1), m.group(2))


main()
