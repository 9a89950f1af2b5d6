"""Writes scenes/crosscheck/sky.exr: a small latitude-longitude environment map for the
envmap cross-check (a blue-to-white sky gradient, a dim brown ground, and a small bright
warm "sun" 35 degrees above the horizon), with Mitsuba 3's Bitmap (run with the peer's
Python: .venv-peer/bin/python tools/gen_envmap.py)."""
import os
import numpy as np
import mitsuba as mi

mi.set_variant("scalar_rgb")
W, H = 64, 32
img = np.zeros((H, W, 3), dtype=np.float32)
sun_theta, sun_phi = np.radians(55.0), np.radians(120.0)
sun = np.array([np.sin(sun_phi) * np.sin(sun_theta), np.cos(sun_theta),
                -np.cos(sun_phi) * np.sin(sun_theta)])
for y in range(H):
    theta = np.pi * y / (H - 1)
    for x in range(W):
        phi = 2 * np.pi * (x + 0.5) / W
        d = np.array([np.sin(phi) * np.sin(theta), np.cos(theta), -np.cos(phi) * np.sin(theta)])
        if d[1] > 0:
            t = d[1]
            c = (1 - t) * np.array([0.9, 0.9, 1.0]) + t * np.array([0.25, 0.45, 1.0])
        else:
            c = np.array([0.12, 0.09, 0.06])
        if np.dot(d, sun) > np.cos(np.radians(9.0)):
            c = c + np.array([40.0, 32.0, 22.0])
        img[y, x] = c
out = os.path.join(os.path.dirname(__file__), "..", "scenes", "crosscheck", "sky.exr")
mi.Bitmap(img).write(out)
print("wrote", os.path.abspath(out))
