#!/usr/bin/env python3
"""Writes the small meshes of scenes/crosscheck: an icosphere OBJ without normals (so the
loader computes smooth normals) and a torus as a binary little-endian PLY with normals
(triangles: Mitsuba's PLY loader reads triangle meshes only)."""
import math
import os
import struct

out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scenes", "crosscheck")

t = (1 + 5 ** 0.5) / 2
v = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t), (0, 1, -t),
     (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
f = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2), (10, 7, 6),
     (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7),
     (9, 8, 1)]
v = [tuple(c / math.sqrt(sum(x * x for x in p)) for c in p) for p in v]
cache = {}


def mid(a, b):
    k = (min(a, b), max(a, b))
    if k not in cache:
        p = [(v[a][i] + v[b][i]) / 2 for i in range(3)]
        n = math.sqrt(sum(x * x for x in p))
        v.append(tuple(x / n for x in p))
        cache[k] = len(v) - 1
    return cache[k]


for _ in range(2):
    nf = []
    for a, b, c in f:
        ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
        nf += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
    f = nf
with open(os.path.join(out, "icosphere.obj"), "w") as o:
    o.write("# icosphere, 2 subdivisions, from tools/gen_crosscheck_meshes.py (no normals)\n")
    for p in v:
        o.write("v %.6f %.6f %.6f\n" % p)
    for a, b, c in f:
        o.write("f %d %d %d\n" % (a + 1, b + 1, c + 1))

R, r, nu, nv = 1.0, 0.35, 32, 16
verts, norms, faces = [], [], []
for i in range(nu):
    for j in range(nv):
        u, w = 2 * math.pi * i / nu, 2 * math.pi * j / nv
        cx, cy = math.cos(u), math.sin(u)
        verts.append(((R + r * math.cos(w)) * cx, (R + r * math.cos(w)) * cy, r * math.sin(w)))
        norms.append((math.cos(w) * cx, math.cos(w) * cy, math.sin(w)))
for i in range(nu):
    for j in range(nv):
        a, b = i * nv + j, ((i + 1) % nu) * nv + j
        c, d = ((i + 1) % nu) * nv + (j + 1) % nv, i * nv + (j + 1) % nv
        faces += [(a, b, c), (a, c, d)]
with open(os.path.join(out, "torus.ply"), "wb") as o:
    o.write(("ply\nformat binary_little_endian 1.0\ncomment torus from tools/gen_crosscheck_meshes.py\n"
             "element vertex %d\nproperty float x\nproperty float y\nproperty float z\n"
             "property float nx\nproperty float ny\nproperty float nz\nelement face %d\n"
             "property list uchar int vertex_indices\nend_header\n" % (len(verts), len(faces))).encode())
    for p, n in zip(verts, norms):
        o.write(struct.pack("<6f", *p, *n))
    for q in faces:
        o.write(struct.pack("<B3i", 3, *q))

# A small sRGB PNG texture (32×32, colourful, not symmetric) for the bitmap texture.
import zlib

W = H = 32
rows = b""
for y in range(H):
    row = b"\x00"
    for x in range(W):
        r = int(255 * (x / (W - 1)))
        g = int(255 * (y / (H - 1)))
        b = 255 if (x // 8 + y // 8) % 2 == 0 else 40
        row += bytes((r, g, b))
    rows += row


def chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", W, H, 8, 2, 0, 0, 0))
png += chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b"")
with open(os.path.join(out, "grid.png"), "wb") as o:
    o.write(png)
