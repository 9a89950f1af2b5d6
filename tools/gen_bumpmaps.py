"""Writes the inputs of the bump- and normal-map cross-check (scenes/crosscheck/bumps.xml):
normals.png, a normal map of 4x4 domes encoded as (n + 1) / 2; heights.png, a height field
of 3x3 sine bumps (grey, 8 bits); and bumpgrid.obj, a gently curved 8x8 grid with texture
coordinates and vertex normals (so the mesh's dp/du, dp/dv and shading normals are used).
Run with the peer's Python: .venv-peer/bin/python tools/gen_bumpmaps.py"""
import math
import os

import numpy as np
import mitsuba as mi

mi.set_variant("scalar_rgb")
out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scenes", "crosscheck")

N = 64
normals = np.zeros((N, N, 3), dtype=np.float32)
heights = np.zeros((N, N, 3), dtype=np.float32)
for y in range(N):
    for x in range(N):
        u, v = (x + 0.5) / N, (y + 0.5) / N
        # Domes: inside each of 4x4 cells a spherical cap tilting the normal up to 40 degrees.
        cx, cy = (u * 4) % 1 - 0.5, (v * 4) % 1 - 0.5
        r = math.hypot(cx, cy) / 0.45
        if r < 1:
            s = math.sin(math.radians(40)) * r
            nx, ny = s * cx / max(math.hypot(cx, cy), 1e-9), s * cy / max(math.hypot(cx, cy), 1e-9)
        else:
            nx = ny = 0.0
        nz = math.sqrt(max(0.0, 1 - nx * nx - ny * ny))
        normals[y, x] = [(nx + 1) / 2, (ny + 1) / 2, (nz + 1) / 2]
        h = 0.5 + 0.5 * math.sin(2 * math.pi * 3 * u) * math.sin(2 * math.pi * 3 * v)
        heights[y, x] = [h, h, h]


def write_png(img, name):
    b = mi.Bitmap(np.round(img * 255).astype(np.uint8), mi.Bitmap.PixelFormat.RGB)
    b.set_srgb_gamma(False)
    b.write(os.path.join(out, name))


write_png(normals, "normals.png")
write_png(heights, "heights.png")

# A curved grid over [-1, 1]^2 (z = 0.15 (x^2 + y^2)), uv over [0, 2]^2, analytic normals.
K = 8
lines = ["# 8x8 curved grid with uvs and normals, from tools/gen_bumpmaps.py"]
for j in range(K + 1):
    for i in range(K + 1):
        x, y = -1 + 2 * i / K, -1 + 2 * j / K
        z = 0.15 * (x * x + y * y)
        lines.append(f"v {x:.6f} {y:.6f} {z:.6f}")
for j in range(K + 1):
    for i in range(K + 1):
        lines.append(f"vt {2 * i / K:.6f} {2 * j / K:.6f}")
for j in range(K + 1):
    for i in range(K + 1):
        x, y = -1 + 2 * i / K, -1 + 2 * j / K
        n = np.array([-0.3 * x, -0.3 * y, 1.0])
        n /= np.linalg.norm(n)
        lines.append(f"vn {n[0]:.6f} {n[1]:.6f} {n[2]:.6f}")
for j in range(K):
    for i in range(K):
        a = j * (K + 1) + i + 1
        b, c, d = a + 1, a + K + 2, a + K + 1
        lines.append(f"f {a}/{a}/{a} {b}/{b}/{b} {c}/{c}/{c}")
        lines.append(f"f {a}/{a}/{a} {c}/{c}/{c} {d}/{d}/{d}")
with open(os.path.join(out, "bumpgrid.obj"), "w") as f:
    f.write("\n".join(lines) + "\n")
print("wrote normals.png, heights.png, bumpgrid.obj in", os.path.abspath(out))
