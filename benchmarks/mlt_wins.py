#!/usr/bin/env python3
"""Where MLT wins (issue 16 item 5b): a scene rendered by the path tracer, BDPT and MLT in
equal CPU time, each image's RMSE against a converged reference; prints figures, asserts
nothing.

    python3 benchmarks/mlt_wins.py ref [--scene S] [--spp N]    the converged image (cached)
    python3 benchmarks/mlt_wins.py compare [--scene S] [--seconds 60]

The scenes (160x120, max_depth 10):
- door (benchmarks/door.lua): a closed room lit only through a slit in its back wall. Its
  reference is BDPT (seed 99, default 4096 spp): every integrator finds its light, BDPT
  best per second.
- mirror_caustic (benchmarks/mirror_caustic.lua): a room seen in a mirror, lit by a shaded
  lamp shining at a glass ball; the ball's caustic and the light it sends on reach the
  camera by paths that only a camera path hitting the lamp through the ball can find (no
  join works next to a specular vertex). Its reference is MLT (seed 99, default 16384
  mutations a pixel), the one integrator that converges on it in reasonable time; `ref`
  also prints BDPT's and the path tracer's means at a few thousand samples against it, to
  show that they agree where they are not noise.

`ref` writes benchmarks/out/SCENE_ref_SPP.exr. `compare` first times each integrator at a
few samples (mutations) a pixel, then renders each at the count that fills --seconds of
CPU time (--seed, default 0; every renderer in its own child process, as cornell.py), and prints its
RMSE over the reference's mean and MLT's ratio to the others'.
Goal: MLT's RMSE at most 0.6 times the path tracer's and BDPT's.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import child  # noqa: E402  (benchmarks/child.py: the render in a child process)
import cornell  # noqa: E402  (load_exr, block_means, rmse, write_png)

OUT = HERE / "out"
# scene -> (its script, the reference's integrator, the reference's default spp)
SCENES = {
    "door": (HERE / "door.lua", "bdpt", 4096),
    "mirror_caustic": (HERE / "mirror_caustic.lua", "mlt", 16384),
}
INTEGRATORS = ("path", "bdpt", "mlt")
PROBE_SPP = {"path": 32, "bdpt": 8, "mlt": 8}
CHECK_SPP = {"path": 8192, "bdpt": 2048}  # ref's agreement check of an MLT reference
GOAL = 0.6


def render(scene: str, integrator: str, spp: int, out: Path, seed: int) -> dict:
    return child.run(__file__, "_rt", scene, integrator, spp, out, seed)


def _rt_child(scene: str, integrator: str, spp: str, out: str, seed: str) -> None:
    child.render_rt(SCENES[scene][0], out, int(spp), seed=int(seed), integrator=integrator)


def find_ref(scene: str) -> Path:
    refs = sorted(OUT.glob(f"{scene}_ref_*.exr"), key=lambda p: int(p.stem.split("_")[-1]))
    if not refs:
        sys.exit(f"no reference: run `python3 benchmarks/mlt_wins.py ref --scene {scene}` first")
    return refs[-1]


def cmd_ref(a) -> None:
    OUT.mkdir(exist_ok=True)
    _, integrator, default_spp = SCENES[a.scene]
    spp = a.spp or default_spp
    out = OUT / f"{a.scene}_ref_{spp}.exr"
    if out.is_file():
        print(f"{out} exists")
    else:
        info = render(a.scene, integrator, spp, out, 99)
        print(f"{integrator} reference at {spp} spp: {info['render_s']:.0f} s ({info['cpu_s']:.0f} CPU s) -> {out}")
    if integrator != "mlt":
        return
    # An MLT reference is checked against the unbiased integrators: the image's mean and
    # the means of its four quarters, each with its standard error (from the spread of the
    # 8x8-pixel blocks of the difference, so the image's own content cancels), so a bias of
    # MLT's would show.
    ref = cornell.load_exr(out)
    print(f"reference mean {ref.mean():.5f}; other integrators' means against it, ± one standard error:")
    for name, n in CHECK_SPP.items():
        check = OUT / f"{a.scene}_check_{name}_{n}.exr"
        if not check.is_file():
            render(a.scene, name, n, check, 98)
        img = cornell.load_exr(check)
        parts = []
        for label, sl in regions(img.shape):
            diff, se = block_mean_se(img[sl] - ref[sl])
            parts.append(f"{label} {diff / ref[sl].mean():+.2%} ± {se / ref[sl].mean():.2%}")
        print(f"  {name:5} {n:5d} spp: " + ", ".join(parts))


def regions(shape):
    h, w = shape[0] // 2, shape[1] // 2
    yield "all", np.s_[:, :]
    for label, (ys, xs) in {"top-left": (0, 0), "top-right": (0, w), "bottom-left": (h, 0),
                            "bottom-right": (h, w)}.items():
        yield label, np.s_[ys:ys + h, xs:xs + w]


def block_mean_se(img: np.ndarray, b: int = 8) -> tuple[float, float]:
    """The mean of `img` and its standard error from the spread of its b x b blocks' means
    (the blocks as independent samples of the mean)."""
    blocks = cornell.block_means(img, b).mean(axis=2).ravel()
    return float(img.mean()), float(blocks.std(ddof=1) / np.sqrt(blocks.size))


def cmd_compare(a) -> None:
    ref_file = find_ref(a.scene)
    ref = cornell.load_exr(ref_file)
    OUT.mkdir(exist_ok=True)
    errors, spps, infos = {}, {}, {}
    for name in INTEGRATORS:
        # Two probes, at n and 3n samples a pixel: CPU time = fixed + slope * spp (MLT's
        # bootstrap is a fixed cost that one short probe would take for a per-sample one).
        n = PROBE_SPP[name]
        probe = OUT / f"{a.scene}_probe_{name}.exr"
        c1 = render(a.scene, name, n, probe, 0)["cpu_s"]
        c3 = render(a.scene, name, 3 * n, probe, 0)["cpu_s"]
        slope = max((c3 - c1) / (2 * n), 1e-9)
        fixed = max(0.0, c1 - slope * n)
        spps[name] = max(1, round((a.seconds - fixed) / slope))
        infos[name] = info = render(a.scene, name, spps[name], OUT / f"{a.scene}_{name}.exr", a.seed)
        img = cornell.load_exr(OUT / f"{a.scene}_{name}.exr")
        errors[name] = cornell.rmse(img, ref) / float(ref.mean())
        cornell.write_png(OUT / f"{a.scene}_{name}.png", img)
        print(f"  {name:5} {spps[name]:6d} spp  {info['cpu_s']:7.1f} CPU s  {info['render_s']:7.1f} s  "
              f"mean {img.mean() / ref.mean() - 1:+.2%}  RMSE/mean {errors[name]:.4f}", flush=True)
    print(f"{a.scene} 160x120 against {ref_file.relative_to(cornell.REPO)}, about {a.seconds:g} CPU s each:")
    for name in ("path", "bdpt"):
        r = errors["mlt"] / errors[name]
        print(f"  mlt / {name} RMSE: {r:.3f}  {'PASS' if r <= GOAL else 'FAIL'} (goal <= {GOAL})")


def main(argv=None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] == "_rt":
        return _rt_child(*argv[1:])
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("ref")
    r.add_argument("--scene", choices=SCENES, default="door")
    r.add_argument("--spp", type=int, default=0, help="default: the scene's (door 4096, mirror_caustic 16384)")
    c = sub.add_parser("compare")
    c.add_argument("--scene", choices=SCENES, default="door")
    c.add_argument("--seconds", type=float, default=60.0)
    c.add_argument("--seed", type=int, default=0, help="the compared renders' seed (the reference's is 99)")
    a = p.parse_args(argv)
    {"ref": cmd_ref, "compare": cmd_compare}[a.cmd](a)


if __name__ == "__main__":
    main()
