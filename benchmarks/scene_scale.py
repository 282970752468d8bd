"""Building a scene at scale (issue 13, part 1): N `gr.nh_box` nodes made in a Lua loop,

    b = gr.nh_box('b' .. i, {x, 0, z}, 1); b:set_material(m); root:add_child(b)

rendered by `rt` as a whole process, next to POV-Ray 3.7 parsing and rendering the same
boxes from its own `#while` loop (the .pov written beside the .lua). Prints, for each N:
the whole-process time of each, their ratio, the CPU time (user + system) of each (less
moved by a shared machine's load), rt's scene build alone (the script and the flatten at
gr.render, in a process of its own), gr calls a second over that build, and rt's peak
resident memory (whole process, and per box).

    python3 benchmarks/scene_scale.py                    # 10^4, 10^5, 10^6
    python3 benchmarks/scene_scale.py --sizes 8000000    # the 8 M scene (POV-Ray skipped past 10^6)

Goals (issue 13): 10^5 boxes <= 0.3x POV-Ray's time; 10^6 <= 4 s and <= 1.5 GiB peak,
<= 400 bytes a box; 8 * 10^6 <= 30 s.
"""
from __future__ import annotations

import argparse
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SIZE = (256, 192)
CALLS_PER_BOX = 3   # gr.nh_box, set_material, add_child

LUA = """local m = gr.material({{0.7, 0.6, 0.5}}, {{0.2, 0.2, 0.2}}, 10)
local root = gr.node('root')
local side = {side}
for i = 0, {n} - 1 do
  local b = gr.nh_box('b' .. i, {{(i % side) * 1.5, 0, (i // side) * 1.5}}, 1)
  b:set_material(m)
  root:add_child(b)
end
local l = gr.light({{side * 0.75, side * 2, side * 2}}, {{0.9, 0.9, 0.9}}, {{1, 0, 0}})
gr.render(root, 'boxes.png', {w}, {h}, {{side * 0.75, side * 0.8, side * 2.2}}, {{0, -0.6, -1}}, {{0, 1, 0}}, 50,
          {{0.3, 0.3, 0.3}}, {{l}})
"""

POV = """#declare N = {n};
#declare Side = {side};
camera {{ location <Side*0.75, Side*0.8, Side*2.2> look_at <Side*0.75, Side*0.8 - 0.6, Side*2.2 - 1>
         angle 50*{w}/{h} right x*{w}/{h} }}
light_source {{ <Side*0.75, Side*2, Side*2> color rgb 0.9 }}
#declare I = 0;
#while (I < N)
  box {{ <mod(I, Side)*1.5, 0, div(I, Side)*1.5>, <mod(I, Side)*1.5 + 1, 1, div(I, Side)*1.5 + 1>
        pigment {{ color rgb <0.7, 0.6, 0.5> }} finish {{ ambient 0.3 diffuse 1 specular 0.2 }} }}
  #declare I = I + 1;
#end
"""

BUILD = """import sys, time
from raytracer.lua.runtime import ScriptRun
t = time.perf_counter()
jobs = ScriptRun(sys.argv[1]).run()
print(time.perf_counter() - t, jobs[0].flat.instance_count)
"""


# rt's children may write their bytecode (an installed rt has it), so no run but the
# warm-up one compiles rt's modules (PYTHONDONTWRITEBYTECODE would make every run do so).
ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


def run(cmd: list[str], cwd: Path) -> tuple[float, int, float]:
    """Wall seconds, peak RSS (bytes) and CPU seconds (user + system) of one child process."""
    t = time.perf_counter()
    p = subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=ENV)
    _, status, usage = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t
    err = p.stderr.read().decode(errors="replace")
    p.stderr.close()
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{err}")
    return wall, usage.ru_maxrss * 1024, usage.ru_utime + usage.ru_stime


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[10_000, 100_000, 1_000_000])
    ap.add_argument("--runs", type=int, default=1, help="runs of each; the fastest is kept")
    ap.add_argument("--pov-max", type=int, default=1_000_000, help="largest N given to POV-Ray")
    args = ap.parse_args()
    rt = [sys.executable, "-m", "raytracer"]
    povray = shutil.which("povray")
    print(f"{'boxes':>9} {'rt s':>7} {'POV s':>7} {'rt/POV':>7} {'rt CPU':>7} {'POV CPU':>7} {'build s':>8} "
          f"{'gr calls/s':>11} {'peak MB':>8} {'B/box':>6}")
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        (d / "warm.lua").write_text(LUA.format(n=10, side=4, w=SIZE[0], h=SIZE[1]))
        run([*rt, "warm.lua", "-o", "warm.png", "--spp", "1"], d)   # bytecode written, caches warm
        for n in args.sizes:
            side = math.ceil(math.sqrt(n))
            (d / "boxes.lua").write_text(LUA.format(n=n, side=side, w=SIZE[0], h=SIZE[1]))
            (d / "boxes.pov").write_text(POV.format(n=n, side=side, w=SIZE[0], h=SIZE[1]))
            (d / "build.py").write_text(BUILD)
            best = min((run([*rt, "boxes.lua", "-o", "boxes.png", "--spp", "1"], d) for _ in range(args.runs)),
                       key=lambda r: r[0])
            builds = []
            for _ in range(args.runs):
                out = subprocess.run([sys.executable, "build.py", "boxes.lua"], cwd=d, capture_output=True,
                                     text=True, check=True, env=ENV).stdout.split()
                builds.append(float(out[0]))
            build = min(builds)
            pov = None
            if povray and n <= args.pov_max:
                pov = min((run([povray, "-Iboxes.pov", "-Oboxes_pov.png", f"+W{SIZE[0]}", f"+H{SIZE[1]}", "-D",
                                "-V", "-GA"], d) for _ in range(args.runs)), key=lambda r: r[0])
            ratio = f"{best[0] / pov[0]:7.2f}" if pov else f"{'-':>7}"
            pov_s, pov_cpu = (f"{pov[0]:7.2f}", f"{pov[2]:7.2f}") if pov else (f"{'-':>7}", f"{'-':>7}")
            print(f"{n:>9,} {best[0]:7.2f} {pov_s} {ratio} {best[2]:7.2f} {pov_cpu} {build:8.2f} "
                  f"{CALLS_PER_BOX * n / build:11,.0f} {best[1] / 2**20:8.0f} {best[1] / n:6.0f}", flush=True)


if __name__ == "__main__":
    main()
