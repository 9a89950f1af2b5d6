#!/usr/bin/env python3
"""Writes scenes/builtin/statue.ply: a procedural statue-like mesh that stands in for the
Stanford bunny in the `buddha` scene when ../shared/data/meshes/bunny.ply is absent.

A robed figure as a surface of revolution (plinth, body, shoulders, neck, head) whose
radius carries deep spiral folds, with two arm-like rings around the body: tight
creases and overhangs give the deep occlusion and self-shadowing of a statue. It fills
the same bounding box as the bunny (base at y = 0.033, height 0.154, centred at
x = -0.017, z = -0.0015), so one transform in the scene fits both. Binary little-endian
PLY with per-vertex normals, triangles only. Pure Python, deterministic.
"""
import math
import os
import struct

NU, NV = 128, 200  # around × up
out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scenes", "builtin", "statue.ply")


def profile(t):
    """Radius of the figure at height fraction t in [0, 1] (before folds)."""
    def bump(c, w, a):
        return a * math.exp(-((t - c) / w) ** 2)
    r = 0.30 + bump(0.04, 0.06, 0.35)          # plinth
    r += bump(0.30, 0.18, 0.25)                 # lap / body
    r += bump(0.58, 0.07, 0.18)                 # shoulders
    r -= bump(0.72, 0.04, 0.22)                 # neck
    r += bump(0.84, 0.08, 0.05)                 # head
    r = max(r, 0.08)
    # Close the top smoothly.
    if t > 0.9:
        r *= math.sqrt(max(0.0, 1 - ((t - 0.9) / 0.1) ** 2))
    return r


def radius(t, phi):
    folds = max(0.0, math.sin(7 * phi + 14 * t)) ** 3
    crease = 1.0 - 0.22 * folds * (1.0 if 0.1 < t < 0.66 else 0.3)
    curls = 1.0 + 0.06 * math.sin(23 * phi) * math.sin(31 * t) * (1.0 if t > 0.74 else 0.0)
    return profile(t) * crease * curls


def surface(t, phi):
    r = radius(t, phi)
    return (r * math.cos(phi), t * 1.6, r * math.sin(phi) * 0.8)


verts = []
for j in range(NV + 1):
    t = j / NV
    for i in range(NU):
        verts.append(surface(t, 2 * math.pi * i / NU))
faces = []
for j in range(NV):
    for i in range(NU):
        a, b = j * NU + i, j * NU + (i + 1) % NU
        c, d = a + NU, b + NU
        faces += [(a, c, b), (b, c, d)]
# Bottom cap.
verts.append((0.0, 0.0, 0.0))
bottom = len(verts) - 1
for i in range(NU):
    faces.append((bottom, i, (i + 1) % NU))
# Two rings ("arms") around the body.
RU, RV = 96, 24
for (cy, R, r, tilt) in [(0.62, 0.52, 0.09, 0.35), (0.46, 0.55, 0.08, -0.3)]:
    base = len(verts)
    for i in range(RU):
        u = 2 * math.pi * i / RU
        for k in range(RV):
            v = 2 * math.pi * k / RV
            x = (R + r * math.cos(v)) * math.cos(u)
            z = (R + r * math.cos(v)) * math.sin(u) * 0.8
            y = cy + r * math.sin(v) + tilt * 0.2 * math.cos(u)
            verts.append((x, y, z))
    for i in range(RU):
        for k in range(RV):
            a = base + i * RV + k
            b = base + ((i + 1) % RU) * RV + k
            c = base + i * RV + (k + 1) % RV
            d = base + ((i + 1) % RU) * RV + (k + 1) % RV
            faces += [(a, c, b), (c, d, b)]

# Fit into the bunny's bounding box.
ys = [v[1] for v in verts]
h = max(ys) - min(ys)
s = 0.154 / h
verts = [((x * s) - 0.017, (y - min(ys)) * s + 0.033, (z * s) - 0.0015) for (x, y, z) in verts]

# Smooth normals: area-weighted face normals.
normals = [[0.0, 0.0, 0.0] for _ in verts]
for (a, b, c) in faces:
    pa, pb, pc = verts[a], verts[b], verts[c]
    e1 = [pb[k] - pa[k] for k in range(3)]
    e2 = [pc[k] - pa[k] for k in range(3)]
    n = [e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]]
    for idx in (a, b, c):
        for k in range(3):
            normals[idx][k] += n[k]
for n in normals:
    ln = math.sqrt(sum(x * x for x in n)) or 1.0
    for k in range(3):
        n[k] /= ln

with open(out, "wb") as f:
    f.write(("ply\nformat binary_little_endian 1.0\ncomment procedural statue, tools/gen_statue.py\n"
             f"element vertex {len(verts)}\nproperty float x\nproperty float y\nproperty float z\n"
             "property float nx\nproperty float ny\nproperty float nz\n"
             f"element face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n").encode())
    for v, n in zip(verts, normals):
        f.write(struct.pack("<6f", *v, *n))
    for fc in faces:
        f.write(struct.pack("<B3i", 3, *fc))
print(f"wrote {out}: {len(verts)} vertices, {len(faces)} triangles")
