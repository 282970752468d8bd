"""The radiosity integrator's pre-pass (integrator='radiosity', docs/integrators.md): the
scene's solution is solved by the core once a render (`_core.RadiositySolution`, GIL
released) or read back from a file it was saved to (`RenderSettings.radiosity_file`, the
`--radiosity-file` flag): the solution is view-independent, so another camera view of the
same scene costs a camera pass only. Also the one warning line naming what the integrator
cannot carry in a scene."""
from __future__ import annotations

import os
import time
from dataclasses import dataclass

from raytracer import _core, settings
from raytracer.errors import warn_scene
from raytracer.scene.job import RenderJob

FIELDS = settings.SETTINGS["radiosity"].fields


@dataclass
class Solved:
    solution: _core.RadiositySolution
    seconds: float       # solving it, or reading it back
    loaded: bool         # read back from the file


def params(table: dict | None, seed: int, threads: int, shutter: tuple[float, float] = (0.0, 0.0)) -> dict:
    """The core's keywords from the render option `radiosity={...}` (its defaults the
    schema's); `shutter` is the rays' times (driver.core_shutter): a moving solid's shadow
    in the solution is its blur over it."""
    t = table or {}
    return {"patch_size": float(t.get("patch_size") or 0.0),
            "tolerance": float(t.get("tolerance", FIELDS["tolerance"].default)),
            "max_patches": int(t.get("max_patches", FIELDS["max_patches"].default)),
            "seed": seed, "threads": threads, "shutter": shutter}


def solve(scene: _core.Scene, table: dict | None, seed: int, threads: int, file: str | None = None,
          shutter: tuple[float, float] = (0.0, 0.0)) -> Solved:
    """The solution of `scene`: read from `file` when it holds this scene's solution with
    these settings, else solved (and then written to `file`, if given)."""
    kw = params(table, seed, threads, shutter)
    t0 = time.perf_counter()
    if file and os.path.isfile(file):
        sol = _core.RadiositySolution.load(file, scene, **kw)
        if sol is not None:
            return Solved(sol, time.perf_counter() - t0, True)
    sol = _core.RadiositySolution(scene, **kw)
    seconds = time.perf_counter() - t0
    if file:
        tmp = f"{file}.tmp{os.getpid()}"
        sol.save(tmp)
        os.replace(tmp, file)
    return Solved(sol, seconds, False)


# The light samples and gather rays a pixel takes, over its camera samples, where the
# camera gathers (surfaces the mesh does not carry, a fine mesh's clusters).
GATHERS_A_PIXEL = 16


def gathers(spp: int) -> int:
    """Gathers a camera sample takes: GATHERS_A_PIXEL over the pixel's spp, at least one
    (a classic scene's 1 spp gathers 16 times; 16 spp or more, once)."""
    return max(1, -(-GATHERS_A_PIXEL // max(1, spp)))


def counted(n: int, kind: str) -> str:
    """'1 torus', '2 toruses', '3 surfaces beyond max_patches': the kind's first word in the plural."""
    if n == 1:
        return f"1 {kind}"
    head, sep, tail = kind.partition(" ")
    return f"{n} {head}{'es' if head.endswith(('s', 'sh', 'x')) else 's'}{sep}{tail}"


def warn_unsupported(job: RenderJob, solution: _core.RadiositySolution, background) -> None:
    """One warning line listing what the scene has that radiosity does not carry (nothing
    when it has nothing of the kind)."""
    materials = job.flat.materials
    left = []
    if any(max(m.ks) > 0 for m in materials):
        left.append("Phong highlights (ks)")
    if any(m.roughness > 0 for m in materials):
        left.append("roughness (mirrors and glass are traced smooth)")
    if any(max(m.reflect) > 0 or max(m.transmit) > 0 for m in materials):
        left.append("light reflected by mirrors or passed through glass (they cast shadows in the solution)")
    if any(light.radius > 0 for light in job.lights):
        left.append("spherical lights' size (they shoot as points)")
    if isinstance(background, str) or any(max(c) > 0 for c in background):
        left.append("light from the background")
    if any(m.medium is not None for m in materials) or job.options.get("medium") is not None:
        left.append("participating media")
    skipped = solution.skipped
    if skipped:
        kinds = ", ".join(counted(n, k) for k, n in sorted(skipped.items()))
        left.append(f"the light passed on by surfaces it does not mesh ({kinds}: lit where seen by final "
                    f"gathering, {GATHERS_A_PIXEL} samples a pixel, with their noise)")
    if left:
        warn_scene("integrator 'radiosity' carries diffuse light only; left out: " + "; ".join(left),
                   job.where.path, job.where.line)
