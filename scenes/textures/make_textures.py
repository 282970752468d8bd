"""Writes the small texture images the bundled scenes use. Run from anywhere:

    python3 scenes/textures/make_textures.py

  checker.png        128x128, 8x8 checks (sRGB colour image: decoded to linear on load)
  bricks.png         128x128 running-bond bricks, colour varying brick by brick
  bricks_height.png  the same bricks as a height map: 1 on a brick, 0 in the mortar,
                     bevelled edges (read as data by set_bump)
  bricks_normal.png  the tangent-space normal map of that height (OpenGL convention:
                     red +u, green +v, blue out of the surface; gr.normal_map)
  glow.exr           64x64 linear float RGB with values above 1 (EXR is read as linear)

Everything is computed with numpy from fixed formulas and a fixed seed: running the
script again writes the same files.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

HERE = Path(__file__).resolve().parent
N = 128


def save_png(name: str, rgb: np.ndarray) -> None:
    """rgb in [0, 1], (H, W, 3) or (H, W), written as 8-bit."""
    a = (np.clip(rgb, 0, 1) * 255 + 0.5).astype(np.uint8)
    Image.fromarray(a, "RGB" if a.ndim == 3 else "L").save(HERE / name, optimize=True)


def checker() -> np.ndarray:
    y, x = np.indices((N, N))
    odd = ((x // 16) + (y // 16)) % 2
    light, dark = np.array([0.92, 0.90, 0.85]), np.array([0.15, 0.17, 0.22])
    return np.where(odd[..., None] == 1, dark, light)


def bricks() -> tuple[np.ndarray, np.ndarray]:
    """4 courses of 2 bricks (each 64x32 texels) with 4-texel mortar: colour and height."""
    y, x = np.indices((N, N)).astype(float) + 0.5
    course = (y // 32).astype(int)
    xs = x + 32 * (course % 2)                         # every other course shifted half a brick
    brick = (xs // 64).astype(int) % 2 + 2 * course
    fx, fy = xs % 64, y % 32
    # Distance into the brick from its nearest edge (mortar half-width 2 texels).
    d = np.minimum(np.minimum(fx, 64 - fx), np.minimum(fy, 32 - fy)) - 2
    height = np.clip(d / 3.0, 0, 1)                    # 3-texel bevel
    rng = np.random.default_rng(7)
    tints = rng.uniform(0.75, 1.1, size=(8, 1))
    base = np.array([0.62, 0.25, 0.16])
    colour = base * tints[brick]
    speckle = rng.uniform(0.9, 1.1, size=(N, N, 1))
    mortar = np.array([0.72, 0.70, 0.66])
    colour = np.where(height[..., None] > 0, colour * speckle, mortar)
    return colour, height


def normal_map(height: np.ndarray, strength: float = 4.0) -> np.ndarray:
    """Tangent-space normals of the surface strength * h, encoded as 0.5 n + 0.5. Row 0 is
    the top of the image, where v = 1: so d/dv is minus the derivative down the rows."""
    dhdx = (np.roll(height, -1, axis=1) - np.roll(height, 1, axis=1)) / 2
    dhdv = -(np.roll(height, -1, axis=0) - np.roll(height, 1, axis=0)) / 2
    n = np.stack([-strength * dhdx, -strength * dhdv, np.ones_like(height)], -1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    return 0.5 * n + 0.5


def glow() -> np.ndarray:
    """A warm spot of light on a blue ground, peaking at 4 (HDR)."""
    y, x = (np.indices((64, 64)) + 0.5) / 64
    r2 = (x - 0.5) ** 2 + (y - 0.5) ** 2
    spot = 4.0 * np.exp(-r2 / 0.02)
    return np.stack([0.1 + spot, 0.15 + 0.6 * spot, 0.5 + 0.15 * spot], -1).astype(np.float32)


def main() -> None:
    save_png("checker.png", checker())
    colour, height = bricks()
    save_png("bricks.png", colour ** (1 / 2.2))        # stored sRGB-ish: decoded on load
    save_png("bricks_height.png", height)
    save_png("bricks_normal.png", normal_map(height))
    import OpenEXR
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    with OpenEXR.File(header, {"RGB": glow()}) as f:
        f.write(str(HERE / "glow.exr"))


if __name__ == "__main__":
    main()
