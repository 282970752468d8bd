#!/usr/bin/env python3
"""Writes sky.exr (256x128, latitude-longitude, linear RGB, row 0 the zenith), the
environment of scenes/environment.lua: a blue sky brightening towards the horizon, a small
sun of radiance 40 (to show off tone mapping), and a checkered ground below the horizon.

    python3 scenes/envs/make_sky.py          # writes scenes/envs/sky.exr
"""
from pathlib import Path

import numpy as np
import OpenEXR

W, H = 256, 128
v = (np.arange(H) + 0.5) / H                     # 0 at the zenith, 1 at the nadir
u = (np.arange(W) + 0.5) / W
theta = v * np.pi
phi = (u - 0.5) * 2 * np.pi                      # 0 looks along -z, pi/2 along +x
uu, tt = np.meshgrid(phi, theta)
d = np.stack([np.sin(tt) * np.sin(uu), np.cos(tt), -np.sin(tt) * np.cos(uu)], -1)

elev = np.clip(d[..., 1], 0, 1)[..., None]
sky = (1 - elev) * np.array([0.75, 0.85, 1.0]) + elev * np.array([0.15, 0.3, 0.7])
ground = np.where(((np.floor(uu * 6 / np.pi) + np.floor(tt * 12 / np.pi)) % 2 == 0)[..., None],
                  np.array([0.35, 0.3, 0.25]), np.array([0.15, 0.13, 0.1]))
img = np.where((d[..., 1] >= 0)[..., None], sky, ground)
sun = np.array([0.5, 0.55, -0.67])
sun /= np.linalg.norm(sun)
img[d @ sun > np.cos(np.radians(4))] = 40.0
out = Path(__file__).with_name("sky.exr")
with OpenEXR.File({"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage},
                  {"RGB": img.astype(np.float32)}) as f:
    f.write(str(out))
print(out)
