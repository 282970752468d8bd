"""Progressive passes and row bands: render_job(rows=(y0, y1)) gives exactly those rows of
the full render, whatever the filter's reach; previews show whole passes."""
from __future__ import annotations

import numpy as np
import pytest

from raytracer.driver import RenderSettings, render_job
from raytracer.sampling.filters import parse_filter

SCENE = """\
m = gr.material({0.7, 0.5, 0.2}, {0.5, 0.5, 0.5}, 20, 0.4)
root = gr.node('root')
for i = 0, 3 do
  local s = gr.nh_sphere('s' .. i, {i * 1.6 - 2.4, (i % 2) * 0.8 - 0.4, -6}, 0.7)
  s:set_material(m)
  root:add_child(s)
end
gr.render(root, 'p.png', 30, 20, {0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 40, {0.2, 0.2, 0.2},
          {gr.light({3, 4, 2}, {0.9, 0.9, 0.9}, {1, 0, 0})})
"""


@pytest.mark.parametrize("filt", ["box", "tent", "gaussian:2.3", "mitchell"])
@pytest.mark.parametrize("rows", [(0, 3), (7, 8), (5, 20), (0, 20)])
def test_a_row_band_equals_the_same_rows_of_the_full_render(write, load, filt, rows):
    job = load(write("p.lua", SCENE))[0]
    s = RenderSettings(spp=8, filter=parse_filter(filt))
    full = render_job(job, s)
    band = render_job(job, s, rows=rows)
    assert band.image.shape == (rows[1] - rows[0], 30, 3) and band.y0 == rows[0]
    assert np.array_equal(band.image, full.image[rows[0]:rows[1]])
    assert np.array_equal(band.layers["samples"], full.layers["samples"][rows[0]:rows[1]])


def test_rows_outside_the_image_are_refused(write, load):
    job = load(write("p.lua", SCENE))[0]
    with pytest.raises(ValueError):
        render_job(job, RenderSettings(), rows=(10, 25))


def test_previews_show_whole_passes(write, load):
    job = load(write("p.lua", SCENE))[0]
    seen = []
    r = render_job(job, RenderSettings(spp=16, preview_every=1e-9),
                   preview=lambda res: seen.append((res.passes_done, res.spp_done, res.image.copy())))
    # Passes of 1, 1, 2, 4, 8: a preview after each but the last, each the image of a
    # render with that many samples.
    assert [(p, s) for p, s, _ in seen] == [(1, 1), (2, 2), (3, 4), (4, 8)]
    for _, spp, img in seen[1:]:
        assert np.array_equal(img, render_job(job, RenderSettings(spp=spp)).image)
    assert r.complete and r.passes_done == 5


def test_wider_filters_blur_a_sharp_edge_more(write, load):
    job = load(write("p.lua", SCENE))[0]
    grad = {}
    for f in ("box", "tent", "gaussian", "mitchell"):
        img = render_job(job, RenderSettings(spp=16, filter=parse_filter(f))).image.mean(axis=2)
        grad[f] = np.abs(np.diff(img, axis=1)).max()
    assert grad["box"] > grad["gaussian"] and grad["box"] > grad["tent"]
