"""What the BDPT and MLT tests share (test_bdpt.py, test_bdpt_media.py, test_bdpt_strategies.py,
test_mlt.py, test_mlt_direct.py): a small room's script, rendering a script, and the mean of two seeds' renders with its
standard error. Only plumbing: no expected values are made here."""
from __future__ import annotations

import numpy as np

from raytracer.api import load
from raytracer.driver import RenderSettings, render_job

# A small diffuse room: walls of three colours, an emissive rectangle under the ceiling, a
# diffuse ball (BALL_SIZE, at BALL_AT), then INSIDE; the camera looks in through the open
# front. INTEGRATOR, SPP and OPTIONS are left for the tests to fill in.
ROOM = """
root = gr.node('root')
local function wall(name, kd, sx, sz, rx, rz, tx, ty, tz)
  local r = gr.rectangle(name)
  r:scale(sx, 1, sz)
  if rx ~= 0 then r:rotate('x', rx) end
  if rz ~= 0 then r:rotate('z', rz) end
  r:translate(tx, ty, tz)
  r:set_material(gr.material{kd = kd})
  root:add_child(r)
  return r
end
wall('floor', {0.7, 0.7, 0.7}, 1, 1, 0, 0, 0, -1, 0)
wall('ceiling', {0.7, 0.7, 0.7}, 1, 1, 180, 0, 0, 1, 0)
wall('back', {0.7, 0.7, 0.7}, 1, 1, 90, 0, 0, 0, -1)
wall('left', {0.6, 0.1, 0.1}, 1, 1, 0, -90, -1, 0, 0)
wall('right', {0.1, 0.6, 0.1}, 1, 1, 0, 90, 1, 0, 0)
lamp = gr.rectangle('lamp')
lamp:scale(0.3, 1, 0.3)
lamp:rotate('x', 180)
lamp:translate(0, 0.99, 0)
lamp:set_material(gr.material{kd = {0, 0, 0}, emission = {12, 12, 12}})
root:add_child(lamp)
ball = gr.sphere('ball')
ball:scale(BALL_SIZE, BALL_SIZE, BALL_SIZE)
ball:translate(BALL_AT)
ball:set_material(gr.material{kd = {0.5, 0.5, 0.8}})
root:add_child(ball)
INSIDEgr.render(root, 'o.png', 24, 24, {0, 0, 3.4}, {0, 0, -1}, {0, 1, 0}, 40, {0, 0, 0}, {},
  {integrator = 'INTEGRATOR', spp = SPP, max_depth = DEPTH, background = {0, 0, 0}OPTIONS})
"""


def room(ball_size: str, ball_at: str, max_depth: int, inside: str = "", options: str = "") -> str:
    """ROOM with its ball of radius ball_size at ball_at ('x, y, z'), the lines `inside`
    (each ending in a newline) after it, max_depth, and `options` after the background
    (', name = value', or a placeholder of the test's own)."""
    return (ROOM.replace("BALL_SIZE", ball_size).replace("BALL_AT", ball_at).replace("INSIDE", inside)
            .replace("DEPTH", str(max_depth)).replace("OPTIONS", options))


def image(job, **settings) -> np.ndarray:
    """A loaded job rendered with RenderSettings(**settings), as float64."""
    return render_job(job, RenderSettings(**settings)).image.astype(np.float64)


def render(write, lua: str, name="s.lua", **settings) -> np.ndarray:
    """The script `lua`, written to `name` (the `write` fixture), rendered: its first job."""
    return image(load(write(name, lua))[0], **settings)


def mean_and_se(write, lua: str, rows=slice(None), cols=slice(None), **settings):
    """The mean (per channel) of two seeds' renders over the pixels [rows, cols], its
    standard error, and the first render: per pixel, (a - b)^2 / 2 estimates one render's
    variance, pixels are independent, so the variance of the image mean is the mean of
    those over the pixel count, halved for the two renders' average."""
    a = render(write, lua, seed=1, **settings)[rows, cols]
    b = render(write, lua, seed=2, **settings)[rows, cols]
    n = a.shape[0] * a.shape[1]
    var_pixel = ((a - b) ** 2 / 2).reshape(-1, 3).mean(axis=0)   # one render's, per pixel
    return (a + b).reshape(-1, 3).mean(axis=0) / 2, np.sqrt(var_pixel / n / 2), a
