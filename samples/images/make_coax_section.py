#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Writes coax_section.png: the cross-section of a coaxial cable (thesis Figure 6.13) as an
image, 0.1 mm per pixel, 4x4 supersampled so its edges are antialiased: a jacket, a braided shield
of 24 strands, the dielectric, and a stranded copper core of 7 wires. samples/coax_image_sweep.json
sweeps it along a snaking curve. (python3 make_coax_section.py writes the file beside this script.)"""
import math, os, struct, zlib

SIZE, PIXEL = 170, 0.1
WHITE, JACKET, SHIELD, DIELECTRIC, COPPER = (255, 255, 255), (47, 52, 64), (185, 188, 196), (236, 231, 218), (200, 120, 60)

def colour(x, y):
    r = math.hypot(x, y)
    if r > 7.5:
        return WHITE
    if r > 6.6:
        return JACKET
    for k in range(24):  # the braid
        a = 2 * math.pi * k / 24
        if math.hypot(x - 6.1 * math.cos(a), y - 6.1 * math.sin(a)) < 0.45:
            return SHIELD
    wires = [(0.0, 0.0)] + [(2.3 * math.cos(math.pi * k / 3), 2.3 * math.sin(math.pi * k / 3)) for k in range(6)]
    if any(math.hypot(x - cx, y - cy) < 1.12 for cx, cy in wires):
        return COPPER
    return DIELECTRIC

rows = []
for j in range(SIZE):
    row = bytearray([0])
    for i in range(SIZE):
        acc = [0, 0, 0]
        for sj in range(4):
            for si in range(4):
                x = (i + (si + 0.5) / 4 - SIZE / 2) * PIXEL
                y = (SIZE / 2 - (j + (sj + 0.5) / 4)) * PIXEL
                c = colour(x, y)
                for n in range(3):
                    acc[n] += c[n]
        row += bytes(round(a / 16) for a in acc)
    rows.append(bytes(row))

def chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", SIZE, SIZE, 8, 2, 0, 0, 0))
png += chunk(b"IDAT", zlib.compress(b"".join(rows), 9)) + chunk(b"IEND", b"")
with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "coax_section.png"), "wb") as f:
    f.write(png)
