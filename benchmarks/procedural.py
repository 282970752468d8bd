"""The procedural modules at scale (issue 18, item 4 and its speed goal): a mountain range
(rt.terrain, 2^8 cells a side) with a forest of stochastic L-system trees (rt.lsystem,
each tree expanded from its own seed, so every segment is its own gr calls, nothing
instanced) and a particle fountain (rt.particles), rendered 512x288 at 1 spp by `rt` as a
whole process. Prints, for each size: the segments drawn, the gr calls the script made
(counted in a separate run that wraps every gr function; the timed run has no wrapper),
whole-process time, the build alone (script and flatten, a process of its own), gr calls a
second over the build, and peak RSS.

    python3 benchmarks/procedural.py                      # 10^5 segments (the goal's scene)
    python3 benchmarks/procedural.py --segments 140000    # about 10^6 gr calls

Goal (issue 18): the mountain scene with 10^5 L-system segments builds and renders in under
5 s whole process.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SCENE = """local terrain = require 'rt.terrain'
local lsystem = require 'rt.lsystem'
local particles = require 'rt.particles'
local random = require 'rt.random'
local root = gr.node('root')
local land, land_height = terrain.fractal{{size = 200, levels = 8, roughness = 0.55, height = 30, seed = 1,
                              material = gr.material({{0.4, 0.5, 0.3}}, {{0.05, 0.05, 0.05}}, 5)}}
root:add_child(land)
local bark = gr.material({{0.4, 0.27, 0.15}}, {{0.05, 0.05, 0.05}}, 5)
local rules = {{X = {{{{1, 'F[+X][-X]FX'}}, {{1, 'F[&X]F[^X]X'}}, {{1, 'F[/+X][\\\\-X]X'}}}}, F = 'FF'}}
local rng = random.new(7)
local segments, trees = 0, 0
while segments < {segments} do
  trees = trees + 1
  local s = lsystem.expand('X', rules, 5, trees)
  local x, z = rng:range(-90, 90), rng:range(-90, 90)
  local tree, n = lsystem.turtle(s, {{angle = 24, step = 0.5, radius = 0.12, shrink = 0.8, material = bark,
                                      origin = {{x, land_height(x, z), z}}, name = 'tree' .. trees}})
  root:add_child(tree)
  segments = segments + n
end
local fountain = particles.system{{emitter = {{0, 30, 0}}, rate = 2000, lifetime = 2, velocity = {{0, 8, 0}}, seed = 3,
                                   material = gr.material({{0.5, 0.6, 0.9}}, {{0.5, 0.5, 0.5}}, 50)}}
root:add_child(fountain:at(10))
print('segments', segments, 'particles', #fountain:positions(10))
gr.render(root, 'procedural_bench.png', 512, 288, {{0, 80, 160}}, {{0, -60, -160}}, {{0, 1, 0}}, 50, {{0.3, 0.3, 0.3}},
          {{gr.light({{-100, 200, 150}}, {{0.9, 0.9, 0.9}}, {{1, 0, 0}})}})
"""

BUILD = """import sys, time
from raytracer.lua.runtime import ScriptRun
t = time.perf_counter()
ScriptRun(sys.argv[1]).run()
print(time.perf_counter() - t)
"""


def run(cmd: list[str], cwd: Path) -> tuple[float, int, str]:
    """Wall seconds, peak RSS (bytes) and the stdout then stderr of one child process."""
    t = time.perf_counter()
    p = subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t
    out = p.stdout.read().decode(errors="replace") + p.stderr.read().decode(errors="replace")
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{out}")
    return wall, usage.ru_maxrss * 1024, out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--segments", type=int, nargs="+", default=[100_000])
    ap.add_argument("--runs", type=int, default=1, help="the best of this many timed runs")
    args = ap.parse_args()
    print(f"{'segments':>9} {'gr calls':>10} {'rt s':>6} {'build s':>8} {'calls/s':>10} {'peak MB':>8}  goal")
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        (d / "build.py").write_text(BUILD)
        for n in args.segments:
            scene = SCENE.format(segments=n)
            (d / "forest.lua").write_text(scene)
            (d / "count.lua").write_text(COUNTED + scene)
            out = run([sys.executable, "-m", "raytracer", "count.lua", "-q", "--size", "8x8"], d)[2].split()
            made, segments, particles = (int(out[out.index(k) + 1]) for k in ("gr_made", "segments", "particles"))
            # node methods, from the modules' own counts: a segment's scale, two rotates, translate,
            # set_material and add_child; a particle's set_material and add_child; the terrain's two
            calls = made + 6 * segments + 2 * particles + 2
            best = None
            for _ in range(args.runs):
                wall, peak, _ = run([sys.executable, "-m", "raytracer", "forest.lua", "-q"], d)
                build = float(run([sys.executable, "build.py", "forest.lua"], d)[2].split()[0])
                if best is None or wall < best[0]:
                    best = (wall, peak, build)
            wall, peak, build = best
            goal = ("< 5 s: PASS" if wall < 5 else "< 5 s: FAIL") if n == 100_000 else ""
            print(f"{segments:>9,} {calls:>10,} {wall:>6.2f} {build:>8.2f} {calls / build:>10,.0f} "
                  f"{peak / 2**20:>8.0f}  {goal}")


# The counting run's preamble: every gr constructor counts its calls (node methods are
# reached through a node's locked metatable, so those are counted from the modules' counts).
COUNTED = """local made = 0
for _, k in ipairs({'node', 'cylinder', 'sphere', 'nh_sphere', 'cube', 'mesh', 'material', 'light'}) do
  local f = gr[k]
  gr[k] = function(...) made = made + 1; return f(...) end
end
local render = gr.render
gr.render = function(...) print('gr_made', made); return render(...) end
"""


if __name__ == "__main__":
    main()
