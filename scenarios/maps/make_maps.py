#!/usr/bin/env python3
"""Draws the example occupancy maps of scenarios/maps (docs/SIMULATOR.md, "Occupancy-grid maps").

Each map is written as map_saver writes them: 254 free, 0 occupied, 205 unknown, with a YAML
beside it. Run from anywhere: python3 scenarios/maps/make_maps.py. The output is deterministic.
"""
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
FREE, OCC, UNKNOWN = 254, 0, 205


class Canvas:
    """A grey image in map coordinates: metres from the lower-left corner, y up."""

    def __init__(self, width_m, height_m, res, fill):
        self.res = res
        self.w = int(round(width_m / res))
        self.h = int(round(height_m / res))
        self.px = [[fill] * self.w for _ in range(self.h)]  # rows from the top

    def rect(self, x0, y0, x1, y1, v):
        i0, i1 = int(round(x0 / self.res)), int(round(x1 / self.res))
        j0, j1 = int(round(y0 / self.res)), int(round(y1 / self.res))
        for j in range(max(0, j0), min(self.h, j1)):
            row = self.px[self.h - 1 - j]
            for i in range(max(0, i0), min(self.w, i1)):
                row[i] = v

    def disc(self, cx, cy, r, v):
        for j in range(self.h):
            y = (j + 0.5) * self.res
            if abs(y - cy) > r:
                continue
            row = self.px[self.h - 1 - j]
            for i in range(self.w):
                x = (i + 0.5) * self.res
                if (x - cx) ** 2 + (y - cy) ** 2 <= r * r:
                    row[i] = v

    def write_pgm(self, path, binary=True):
        with open(path, "wb") as f:
            if binary:
                f.write(b"P5\n# drawn by make_maps.py\n%d %d\n255\n" % (self.w, self.h))
                for row in self.px:
                    f.write(bytes(row))
            else:
                f.write(b"P2\n# drawn by make_maps.py\n%d %d\n255\n" % (self.w, self.h))
                for row in self.px:
                    f.write((" ".join(str(v) for v in row) + "\n").encode())

    def write_png(self, path):
        raw = b"".join(b"\x00" + bytes(row) for row in self.px)
        def chunk(kind, data):
            c = struct.pack(">I", len(data)) + kind + data
            return c + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
        with open(path, "wb") as f:
            f.write(b"\x89PNG\r\n\x1a\n")
            f.write(chunk(b"IHDR", struct.pack(">IIBBBBB", self.w, self.h, 8, 0, 0, 0, 0)))
            f.write(chunk(b"IDAT", zlib.compress(raw, 9)))
            f.write(chunk(b"IEND", b""))


def yaml(path, image, res, origin=(0.0, 0.0, 0.0), extra=""):
    with open(path, "w") as f:
        f.write("image: %s\nresolution: %g\norigin: [%g, %g, %g]\nnegate: 0\n"
                "occupied_thresh: 0.65\nfree_thresh: 0.196\n%s" % ((image, res) + tuple(origin) + (extra,)))


def walls_box(c, x0, y0, x1, y1, t):
    c.rect(x0, y0, x1, y0 + t, OCC)
    c.rect(x0, y1 - t, x1, y1, OCC)
    c.rect(x0, y0, x0 + t, y1, OCC)
    c.rect(x1 - t, y0, x1, y1, OCC)


def rooms():
    """Two 5 x 6 m rooms joined by a 1.2 m door, 0.05 m cells, P5."""
    c = Canvas(10.4, 6.4, 0.05, UNKNOWN)
    c.rect(0.2, 0.2, 10.2, 6.2, FREE)
    walls_box(c, 0.0, 0.0, 10.4, 6.4, 0.2)
    c.rect(5.1, 0.0, 5.3, 6.4, OCC)
    c.rect(5.1, 2.6, 5.3, 3.8, FREE)
    c.rect(2.0, 4.0, 3.0, 5.0, OCC)  # a table
    c.write_pgm(os.path.join(HERE, "rooms.pgm"))
    yaml(os.path.join(HERE, "rooms.yaml"), "rooms.pgm", 0.05)


def corridor():
    """A 12 m corridor, 2 m wide, 0.1 m cells, P2 (text), origin moved."""
    c = Canvas(12.0, 3.0, 0.1, OCC)
    c.rect(0.5, 0.5, 11.5, 2.5, FREE)
    c.write_pgm(os.path.join(HERE, "corridor.pgm"), binary=False)
    yaml(os.path.join(HERE, "corridor.yaml"), "corridor.pgm", 0.1, origin=(-6.0, -1.5, 0.0))


def unknown_space():
    """An 8 x 8 m room whose far half was never seen (unknown), 0.05 m cells, PNG, nav2 style."""
    c = Canvas(8.0, 8.0, 0.05, UNKNOWN)
    c.rect(0.2, 0.2, 7.8, 4.0, FREE)
    walls_box(c, 0.0, 0.0, 8.0, 8.0, 0.2)
    c.rect(0.2, 4.0, 3.0, 7.8, FREE)  # part of the far half seen
    c.write_png(os.path.join(HERE, "unknown.png"))
    yaml(os.path.join(HERE, "unknown.yaml"), "unknown.png", 0.05, extra="mode: trinary\n")


def building():
    """A building floor, 48 x 32 m at 0.05 m (960 x 640 cells): offices on two sides of a
    corridor, a hall with pillars, a stair well never mapped (unknown), furniture; with a
    keep-out mask over the stair landing and a speed mask over a loading ramp."""
    W, H, t = 48.0, 32.0, 0.25
    c = Canvas(W, H, 0.05, UNKNOWN)
    c.rect(0.0, 0.0, W, H, FREE)
    walls_box(c, 0.0, 0.0, W, H, t)
    # The corridor runs along y = 14..17; offices below and above it, 6 m wide.
    for y0, y1 in ((0.0, 14.0), (17.0, 32.0)):
        wall_y = 14.0 if y0 == 0.0 else 17.0
        c.rect(0.0, wall_y - t / 2, 30.0, wall_y + t / 2, OCC)
        for k in range(5):
            x = 6.0 * (k + 1)
            c.rect(x - t / 2, y0, x + t / 2, y1, OCC)
        for k in range(5):
            xd = 6.0 * k + 2.0
            c.rect(xd, wall_y - t, xd + 1.0, wall_y + t, FREE)  # a door per office
            # a desk in each office
            if y0 == 0.0:
                c.rect(6.0 * k + 1.0, 4.0, 6.0 * k + 4.0, 5.0, OCC)
            else:
                c.rect(6.0 * k + 2.5, 26.0, 6.0 * k + 5.0, 27.5, OCC)
    # The hall (x 30..48) with pillars; the stair well (unknown) in its corner.
    c.rect(30.0 - t / 2, 0.0, 30.0 + t / 2, 14.0, OCC)
    c.rect(30.0 - t / 2, 17.0, 30.0 + t / 2, 32.0, OCC)
    for px in (35.0, 41.0):
        for py in (6.0, 12.0, 20.0, 26.0):
            c.disc(px, py, 0.35, OCC)
    c.rect(44.0, 27.0, 48.0 - t, 32.0 - t, UNKNOWN)
    walls_box(c, 43.8, 26.8, 48.0, 32.0, 0.2)
    c.rect(44.5, 26.8, 46.5, 27.0, FREE)  # the stair well's opening
    c.write_png(os.path.join(HERE, "building.png"))
    yaml(os.path.join(HERE, "building.yaml"), "building.png", 0.05)
    # Keep-out: the landing in front of the stair well (lethal ground); 0.1 m cells.
    k = Canvas(W, H, 0.1, FREE)
    k.rect(43.5, 24.5, 47.5, 26.8, OCC)
    k.write_png(os.path.join(HERE, "building-keepout.png"))
    yaml(os.path.join(HERE, "building-keepout.yaml"), "building-keepout.png", 0.1, extra="mode: trinary\n")
    # Speed: a loading ramp in the hall, darker (slower) toward its foot; scale mode, 0.2 m.
    s = Canvas(W, H, 0.2, FREE)
    for step in range(8):
        s.rect(33.0 + step * 0.5, 1.0, 33.5 + step * 0.5, 4.0, 255 - 20 * (step + 2))
    s.write_pgm(os.path.join(HERE, "building-speed.pgm"))
    with open(os.path.join(HERE, "building-speed.yaml"), "w") as f:
        f.write("image: building-speed.pgm\nresolution: 0.2\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
                "occupied_thresh: 0.99\nfree_thresh: 0.01\nmode: scale\n")


if __name__ == "__main__":
    rooms()
    corridor()
    unknown_space()
    building()
