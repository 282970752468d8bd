"""MLT's separate pass for what the camera sees directly (mlt={direct=N}, raytracer/driver.py
mlt_direct; ext/integrators/bdpt.h skip_direct).

The paths of one segment (an emitter or the background seen from the camera) are left out of
the chains and drawn by the path tracer at max_depth 1 with N camera samples a pixel (the
default: the mutations a pixel). The chains' splats and the pass's filtered samples add up in
the film, so the image's expectation is the same either way; what changes is the noise.
"""
from __future__ import annotations

import numpy as np
import pytest
from bdpt_helpers import render

# A lamp on the back wall facing the camera (black: it reflects nothing), a grey floor it
# lights, a black background. The lamp (x and y within 0.5 of (0, 0.2) at z = -1, 4.4 from
# the eye) spans pixels 8.25..15.75 across and 6.75..14.25 down of the 24x24 image (7.5
# pixels a unit there); INSIDE's pixels, with the default filter's reach, stay within it.
FLOOR = """
local floor = gr.rectangle('floor')
floor:translate(0, -0.8, 0)
floor:set_material(gr.material{kd = {0.7, 0.7, 0.7}})
root:add_child(floor)
"""
SCENE = """
root = gr.node('root')
""" + FLOOR + """local lamp = gr.rectangle('lamp')
lamp:scale(0.5, 1, 0.5)
lamp:rotate('x', 90)
lamp:translate(0, 0.2, -1)
lamp:set_material(gr.material{kd = {0, 0, 0}, emission = {5, 5, 5}})
root:add_child(lamp)
gr.render(root, 'o.png', 24, 24, {0, 0, 3.4}, {0, 0, -1}, {0, 1, 0}, 40, {0, 0, 0}, {},
  {integrator = 'mlt', spp = SPP, max_depth = 4, background = {0, 0, 0}OPTS})
"""
INSIDE = (slice(9, 13), slice(10, 14))   # pixels whose every sample sees the lamp


def scene(spp: int, opts: str = "") -> str:
    return SCENE.replace("SPP", str(spp)).replace("OPTS", opts)


@pytest.mark.slow
def test_the_lamp_seen_directly_is_exact_and_the_chains_draw_the_rest(write):
    """With the pass (the default) a pixel inside the lamp is its emission, 5, to float
    precision: every camera sample there sees it, and the chains add nothing to it (the
    lamp reflects nothing, and paths of one segment are not theirs). Left to the chains
    (direct = 0) the same pixels are Metropolis estimates, noisy around 5. The lit floor is
    the chains' either way, so its mean agrees within the chains' noise: 64 mutations a
    pixel with the pass, 1024 without it (the chains then spend most of their mutations on
    the lamp: the floor's mean spread by 10.6% over six seeds at 64, 3.0% at 1024; 2.9%
    with the pass at 64), so 10% is 2.4 times their combined spread."""
    img = render(write, scene(64))
    assert np.isfinite(img).all()
    np.testing.assert_allclose(img[INSIDE], 5.0, rtol=1e-6)
    chains = render(write, scene(1024, ", mlt = {direct = 0}"))
    inside = chains[INSIDE]
    assert abs(inside.mean() - 5.0) < 0.5, inside.mean()
    assert inside.std() > 1e-3, inside.std()   # a Metropolis estimate, not the exact value
    floor = (slice(20, 24), slice(0, 24))
    assert img[floor].mean() > 0.01
    assert img[floor].mean() == pytest.approx(chains[floor].mean(), rel=0.1)


def test_the_pass_is_the_path_tracer_at_max_depth_one(write):
    """With nothing for the chains to draw (the lamp alone, in the dark: no light reaches
    the camera after a bounce) the image is the pass alone: the path tracer's max_depth 1
    image with the pass's samples a pixel, the same seed and filter."""
    mlt = render(write, scene(8, ", mlt = {direct = 16}").replace(FLOOR, ""), seed=3)
    path = render(write, scene(16).replace(FLOOR, ""), integrator="path", max_depth=1, seed=3)
    assert path.max() == pytest.approx(5.0)
    np.testing.assert_allclose(mlt, path, rtol=1e-6, atol=1e-7)


@pytest.mark.slow
def test_more_samples_in_the_pass_leave_the_interior_and_smooth_the_edges(write):
    """The lamp's outline is drawn by the pass's samples: at 4 a pixel the edge pixels are
    coarse fractions, at 256 close to the converged coverage (the 1024-sample render);
    the interior is exact at any count."""
    edges = lambda im: im[3:13, 7:17] * (np.abs(im[3:13, 7:17] - 5) > 1e-3)   # noqa: E731
    few, many, ref = (render(write, scene(4, f", mlt = {{direct = {n}}}")) for n in (4, 256, 1024))
    for im in (few, many, ref):
        np.testing.assert_allclose(im[INSIDE], 5.0, rtol=1e-6)
    assert np.abs(edges(many) - edges(ref)).mean() < np.abs(edges(few) - edges(ref)).mean()


@pytest.mark.slow
@pytest.mark.parametrize("opts, message", [
    ("mlt = {direct = -1}", "options.mlt.direct: number >= 0 expected, got -1"),
    ("mlt = {direct = 2.5}", "options.mlt.direct: "),
])
def test_bad_direct_is_a_one_line_error(write, run_rt, tmp_path, opts, message):
    write("s.lua", scene(1, ", " + opts))
    r = run_rt("s.lua", "-q", cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    line = next(i for i, t in enumerate(SCENE.splitlines(), 1) if t.startswith("gr.render"))
    assert r.stderr.startswith(f"s.lua:{line}: gr.render: ") and message in r.stderr, r.stderr
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr
