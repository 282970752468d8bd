"""Non-photorealistic rendering: the render option `npr` (docs/gr-api.md
"Non-photorealistic rendering"). Cel shading is the core's (the Whitted integrator's Phong
terms quantised: ext/shading/phong.h `toon`, `IntegratorOptions.toon_bands`); the rest are
image-space passes over the final image, in this order:

1. hatching (hatching.py): pen-and-ink strokes on white paper, denser where the image is
   darker;
2. lines (lines.py): silhouette, boundary and crease lines found from a geometry buffer the
   core ray-traces for the same camera (`_core.primary_hits`, 4x4 rays a pixel), drawn
   anti-aliased, `width` pixels wide;
3. painterly (painterly.py): the result painted in layers of curved brush strokes of
   decreasing size (Hertzmann 1998), the same strokes for the same seed.

The options' fields and defaults are the core's schema (`_core.render_settings['npr']`)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from raytracer import settings

FIELDS = settings.SETTINGS["npr"].fields
BAND_ROWS = 64   # pixel rows of the outlines' geometry buffer at a time (16 rays a pixel, 44 bytes a ray)


def _defaults(fields) -> dict:
    return {n: s.default for n, s in fields.items() if s.type != settings.Type.table}


@dataclass(frozen=True)
class Npr:
    shading: str                 # 'toon' or 'phong'
    bands: int                   # toon: levels of the diffuse term
    width: float                 # outline width in pixels (0: no lines)
    colour: tuple                # the lines' and the hatching's ink, linear RGB
    crease: float                # degrees
    hatching: bool
    painterly: dict | None       # brush, layers, seed; None: not painted


def resolve(table: dict | None) -> Npr | None:
    """The npr option's table (as gr.render's checks return it) with the schema's defaults
    filled in; None when the render has no npr option."""
    if table is None:
        return None
    top = {**_defaults(FIELDS), **{k: v for k, v in table.items() if k not in ("outline", "painterly")}}
    outline = {**_defaults(FIELDS["outline"].fields), **table.get("outline", {})}
    paint = table.get("painterly")
    paint = None if paint is None else {**_defaults(FIELDS["painterly"].fields), **paint}
    return Npr(shading=top["shading"], bands=int(top["bands"]), width=float(outline["width"]),
               colour=tuple(float(c) for c in outline["colour"]), crease=float(outline["crease"]),
               hatching=bool(top["hatching"]), painterly=paint)


def toon_bands(n: Npr | None, integrator: str) -> int:
    """IntegratorOptions.toon_bands: the bands under toon shading with the Whitted
    integrator (whose Phong terms it quantises), else 0."""
    return n.bands if n is not None and n.shading == "toon" and integrator == "whitted" else 0


def needs_geometry(n: Npr) -> bool:
    return n.width > 0 or n.hatching


def finish(image: np.ndarray, n: Npr, scene, camera: dict, time: float, threads: int,
           exposure: float = 0.0) -> np.ndarray:
    """The final (H, W, 3) linear image after npr's image-space passes. scene: the render's
    core scene; camera: its camera dict; time: the shutter fraction the outlines are found at."""
    from raytracer.npr import hatching, lines, painterly  # the passes: only a render with npr loads them
    out = np.asarray(image, np.float32)
    height, width = out.shape[:2]
    if needs_geometry(n):
        # The geometry buffer band by band (memory), each with the rows around it whose
        # rays can ink it: the same lines as one buffer of the whole image.
        surface, cover = np.zeros((height, width), np.float32), np.zeros((height, width), np.float32)
        m = lines.margin(n.width)
        for y0 in range(0, height, BAND_ROWS):
            y1 = min(height, y0 + BAND_ROWS)
            a, b = max(0, y0 - m), min(height, y1 + m)
            g = lines.geometry(scene, camera, width, (a, b), time, threads)
            surface[y0:y1] = g.hit_fraction()[y0 - a:y1 - a]
            if n.width > 0:
                cover[y0:y1] = lines.coverage(g, n.width, n.crease)[y0 - a:y1 - a]
        if n.hatching:
            out = hatching.hatch(out, surface, n.colour, exposure)
        if n.width > 0:
            out = lines.draw(out, cover, n.colour)
    if n.painterly is not None:
        out = painterly.paint(out, float(n.painterly["brush"]), int(n.painterly["layers"]),
                              int(n.painterly["seed"]), exposure)
    return out.astype(np.float32)
