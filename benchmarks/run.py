#!/usr/bin/env python3
"""rt's benchmark suite: prints figures, with their targets and PASS/FAIL. Not a test suite.

    python3 benchmarks/run.py            # everything (about 1-3 minutes on 2 cores)
    python3 benchmarks/run.py --quick    # fewer runs, no POV-Ray mesh, no bundled-scene repeats

Sections (docs/benchmarks.md explains each figure):
  1. every scenes/*.lua at 512x512: rt wall, render time, rays, rays/s
  2. the Whitted anchor, 512x512, 16 spp: rt marginal time vs POV-Ray 3.7 marginal time
  3. a 1,003,520-triangle mesh, 512x512, 1 spp: wall, OBJ load, BVH build, render, peak RSS, POV-Ray
  4. the core's ray rate vs a bare Embree loop over the same primary rays
  5. benchmarks/instanced_1200.lua (1,200 instances of a 3-primitive tree) at 512x384: wall

Whole-process figures run the `rt` found on PATH, as a user would. In-process figures
come from benchmarks/probe.py, run in a fresh interpreter each time.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
SHARED = Path("/work/shared/benchmarks")
PROBE = HERE / "probe.py"
GIB = 1 << 30
POV_MISSING = "POV-Ray not installed and could not be installed"

# The speed goals of issue 12: the Whitted anchor's marginal time against POV-Ray's, and the
# core's ray rate against a bare Embree loop over the same primary rays.
WHITTED_GOAL = 0.2
CORE_GOAL = 0.8

POV_FLAGS = ["-D", "+WT2", "File_Gamma=1.0", "-V"]
POV_AA16 = ["+A0.0", "+AM1", "+R4"]  # 16 jittered samples a pixel, non-adaptive


# ---------------------------------------------------------------------------- measuring

@dataclass
class Run:
    wall: float
    maxrss: int        # bytes, the child's peak resident set (ru_maxrss)
    rc: int
    stderr: str
    stdout: str
    cpu: float = 0.0   # user + system seconds of the child (and any children it waited for)


def run_timed(cmd: list[str], cwd: Path | None = None, timeout: float = 300.0) -> Run:
    """Wall time and peak RSS of one child process (os.wait4 gives that child's rusage)."""
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        t0 = time.perf_counter()
        p = subprocess.Popen(cmd, cwd=cwd, stdout=out, stderr=err, stdin=subprocess.DEVNULL)
        timer = threading.Timer(timeout, p.kill)
        timer.start()
        try:
            _, status, usage = os.wait4(p.pid, 0)
        finally:
            timer.cancel()
        wall = time.perf_counter() - t0
        p.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0)
        err.seek(0)
        return Run(wall, usage.ru_maxrss * 1024, p.returncode, err.read(), out.read(),
                   usage.ru_utime + usage.ru_stime)


def median(xs):
    return statistics.median(xs) if xs else float("nan")


def repeat(cmd, runs, cwd=None, budget=None, timeout=300.0) -> list[Run]:
    """Up to `runs` runs; stops early (after at least one) once `budget` seconds are spent,
    or at the first failure."""
    out, spent = [], 0.0
    for _ in range(runs):
        r = run_timed(cmd, cwd, timeout)
        out.append(r)
        spent += r.wall
        if r.rc != 0 or (budget is not None and spent > budget):
            break
    return out


def probe(*args, timeout=600.0) -> dict:
    r = run_timed([sys.executable, str(PROBE), *map(str, args)], timeout=timeout)
    if r.rc != 0:
        raise RuntimeError(f"probe {' '.join(map(str, args))} failed (exit {r.rc}): {last_line(r.stderr)}")
    return json.loads(r.stdout.strip().splitlines()[-1])


def last_line(text: str) -> str:
    lines = [l for l in text.strip().splitlines() if l.strip()]
    return lines[-1][:200] if lines else ""


# ---------------------------------------------------------------------------- reporting

class Table:
    def __init__(self):
        self.rows: list[tuple[str, str, str, str, str]] = []

    def add(self, section, figure, value, target="", verdict=""):
        self.rows.append((section, figure, value, target, verdict))
        print(f"  {figure}: {value}" + (f"   (target {target}: {verdict})" if target else ""), flush=True)

    def check(self, section, figure, value, shown, ok, target):
        self.add(section, figure, shown, target, "n/a" if value is None else ("PASS" if ok else "FAIL"))

    def markdown(self) -> str:
        head = ("section", "figure", "value", "target", "result")
        rows = [head, ("---",) * 5, *self.rows]
        widths = [max(len(r[i]) for r in rows if r[1] != "---") for i in range(5)]
        widths = [max(w, 3) for w in widths]
        lines = []
        for r in rows:
            if r[0] == "---":
                lines.append("|" + "|".join("-" * (w + 2) for w in widths) + "|")
            else:
                lines.append("| " + " | ".join(c.ljust(w) for c, w in zip(r, widths)) + " |")
        return "\n".join(lines)


def s(x: float) -> str:
    return f"{x:.3f} s"


def rate(x: float) -> str:
    return f"{x / 1e6:.1f} M rays/s"


# ---------------------------------------------------------------------------- machine

def machine() -> list[str]:
    def cmd(*c):
        try:
            return subprocess.run(c, capture_output=True, text=True, timeout=20).stdout.strip()
        except (OSError, subprocess.SubprocessError):
            return ""
    cpu = "unknown"
    flags = ""
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name") and cpu == "unknown":
                cpu = line.split(":", 1)[1].strip()
            if line.startswith("flags") and not flags:
                fl = line.split(":", 1)[1].split()
                flags = ", ".join(f for f in ("avx2", "avx512f") if f in fl)
    except OSError:
        pass
    embree = cmd("dpkg-query", "-W", "-f", "${Version}", "libembree3-3") or "unknown"
    mem = ""
    try:
        for line in open("/proc/meminfo"):
            if line.startswith("MemTotal:"):
                mem = f"{int(line.split()[1]) / 2**20:.1f} GiB RAM"
    except OSError:
        pass
    commit = cmd("git", "-C", str(REPO), "rev-parse", "--short", "HEAD")
    dirty = cmd("git", "-C", str(REPO), "status", "--porcelain", "--", "raytracer", "ext")
    pov = cmd("sh", "-c", "povray --version 2>&1 | grep -m1 '^POV-Ray'") if shutil.which("povray") else "not installed"
    built = ""
    try:
        import importlib.util
        spec = importlib.util.find_spec("raytracer._core")
        so = Path(spec.origin)
        newest = max((f for f in (REPO / "ext").rglob("*") if f.is_file()), key=lambda f: f.stat().st_mtime)
        fmt = "%Y-%m-%d %H:%M:%S"
        built = f"; _core built {time.strftime(fmt, time.localtime(so.stat().st_mtime))}"
        if newest.stat().st_mtime > so.stat().st_mtime:
            built += (f" -- OLDER than {newest.relative_to(REPO)} "
                      f"({time.strftime(fmt, time.localtime(newest.stat().st_mtime))}): figures are for the build")
    except Exception:  # noqa: BLE001 -- informational only
        pass
    return [f"nproc {os.cpu_count()} ({len(os.sched_getaffinity(0))} usable), CPU {cpu} ({flags}), {mem}",
            f"Embree {embree} (Debian libembree3-3), {pov}, Python {platform.python_version()}",
            f"rt at commit {commit}" + (" (raytracer/ or ext/ modified)" if dirty else "")
            + f", rt = {shutil.which('rt')}{built}",
            f"load average at start: {os.getloadavg()[0]:.2f}"]


def ensure_povray() -> str | None:
    """Path of povray, installing Debian's package if it is missing; None if impossible."""
    if shutil.which("povray"):
        return shutil.which("povray")
    if os.geteuid() == 0 and shutil.which("apt-get"):
        print("povray missing: apt-get install -y povray", flush=True)
        subprocess.run(["apt-get", "install", "-y", "povray"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        if not shutil.which("povray"):
            subprocess.run(["apt-get", "update"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            subprocess.run(["apt-get", "install", "-y", "povray"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return shutil.which("povray")


def pov_times(stderr: str) -> dict:
    """Parse and trace seconds from POV-Ray's statistics ('Parse Time: ... (4.835 seconds)')."""
    out = {}
    for line in stderr.splitlines():
        for key in ("Parse Time", "Trace Time"):
            if key in line and "(" in line and "seconds" in line:
                try:
                    out[key] = float(line.rsplit("(", 1)[1].split()[0])
                except ValueError:
                    pass
    return out


# ---------------------------------------------------------------------------- sections

def section(title: str):
    print(f"\n{title}   [load average {os.getloadavg()[0]:.2f}]", flush=True)


def bench_scenes(t: Table, tmp: Path, runs: int, budget: float):
    section("1. bundled scenes, 512x512")
    scenes = sorted((REPO / "scenes").glob("*.lua"))
    if not scenes:
        t.add("1 scenes", "scenes/*.lua", "none found")
        return
    for sc in scenes:
        name = f"scenes/{sc.name}"
        rs = repeat(["rt", str(sc), "--size", "512x512", "-o", str(tmp / "scene.png"), "--quiet"],
                    runs, cwd=tmp, budget=budget)
        if rs[-1].rc != 0:
            t.add("1 scenes", f"{name} wall", f"rt exit {rs[-1].rc}: {last_line(rs[-1].stderr)}", "", "ERROR")
            continue
        try:
            p = probe("scene", sc, 512, 512, len(rs))
        except Exception as e:  # noqa: BLE001 -- report, keep going
            t.add("1 scenes", f"{name} render", str(e)[:160], "", "ERROR")
            continue
        spp = "/".join(str(x) for x in sorted(set(p["spp"])))
        jobs = f", {p['jobs']} renders" if p["jobs"] > 1 else ""
        t.add("1 scenes", f"{name}: wall / render / rays / rays/s",
              f"{s(median([r.wall for r in rs]))} / {s(p['render_s'])} / {p['rays'] / 1e6:.2f} M / "
              f"{rate(p['rays_per_s'])} ({spp} spp{jobs}, {p['instances']} instances, "
              f"load {s(p['load_s'])}, peak RSS {max(r.maxrss for r in rs) / 2**20:.0f} MiB, median of {len(rs)})")


def bench_whitted(t: Table, tmp: Path, runs: int, pov: str | None):
    section("2. Whitted anchor, 512x512, 16 spp: marginal time (wall at 512x512 minus wall at 1x1)")
    lua, povf = SHARED / "whitted.lua", SHARED / "whitted.pov"
    rt_cmd = {n: ["rt", str(lua), "--size", f"{n}x{n}", "--spp", "16", "-o", str(tmp / f"whitted{n}.png"), "--quiet"]
              for n in (512, 1)}
    pov_cmd = {n: [pov, str(povf), f"+W{n}", f"+H{n}", *POV_FLAGS, *POV_AA16, f"+O{tmp / f'whitted_pov{n}.png'}"]
               for n in (512, 1)} if pov else {}
    walls = {("rt", 512): [], ("rt", 1): [], ("pov", 512): [], ("pov", 1): []}
    for _ in range(runs):  # interleaved: every configuration sees the same machine load
        for n in (512, 1):
            r = run_timed(rt_cmd[n], tmp)
            if r.rc != 0:
                t.add("2 whitted", "rt", f"exit {r.rc}: {last_line(r.stderr)}", "", "ERROR")
                return
            walls["rt", n].append(r.wall)
            if pov:
                r = run_timed(pov_cmd[n], tmp)
                if r.rc == 0:
                    walls["pov", n].append(r.wall)
    rt_m = median(walls["rt", 512]) - median(walls["rt", 1])
    t.add("2 whitted", "rt wall 512x512 / 1x1",
          f"{s(median(walls['rt', 512]))} / {s(median(walls['rt', 1]))} (median of {runs})")
    if not walls["pov", 512]:
        why = POV_MISSING if not pov else "POV-Ray failed"
        t.add("2 whitted", "rt marginal", s(rt_m), "<= POV-Ray marginal", "n/a")
        t.add("2 whitted", "POV-Ray", f"skipped: {why}")
        return
    pov_m = median(walls["pov", 512]) - median(walls["pov", 1])
    t.add("2 whitted", "POV-Ray wall 512x512 / 1x1",
          f"{s(median(walls['pov', 512]))} / {s(median(walls['pov', 1]))} (median of {len(walls['pov', 512])})")
    t.check("2 whitted", "rt marginal vs POV-Ray marginal", rt_m,
            f"{s(rt_m)} vs {s(pov_m)} (rt/POV-Ray = {rt_m / pov_m:.2f}x)", rt_m <= WHITTED_GOAL * pov_m,
            f"rt <= {WHITTED_GOAL:g}x POV-Ray (issue 12)")
    agreement(t, "2 whitted", tmp / "whitted512.png", tmp / "whitted_pov512.png")


def agreement(t: Table, sec: str, rt_png: Path, pov_png: Path):
    """Same content, same work? Mean 8-bit difference over the pixels POV-Ray draws (its
    background is black, rt's a gradient, so background pixels are left out)."""
    try:
        import numpy as np
        from PIL import Image
        a = np.asarray(Image.open(rt_png).convert("RGB"), dtype=np.float64)
        b = np.asarray(Image.open(pov_png).convert("RGB"), dtype=np.float64)
        mask = b.max(axis=2) > 8
        diff = np.abs(a - b)[mask]
        t.add(sec, "image agreement rt vs POV-Ray",
              f"mean |diff| {diff.mean():.2f}/255 over the {mask.mean():.0%} of pixels POV-Ray covers")
    except Exception as e:  # noqa: BLE001
        t.add(sec, "image agreement rt vs POV-Ray", f"not computed: {e}")


def mesh_files(cache: Path, k: int) -> Path:
    """OBJ + POV-Ray include of the generated mesh, cached by generator hash and K."""
    gen = SHARED / "gen_mesh.py"
    key = hashlib.sha256(gen.read_bytes()).hexdigest()[:12]
    d = cache / f"mesh-{k}-{key}"
    if not (d / "ico.obj").is_file() or not (d / "ico.inc").is_file():
        d.mkdir(parents=True, exist_ok=True)
        print(f"  generating the mesh (gen_mesh.py {k}) into {d} ...", flush=True)
        subprocess.run([sys.executable, str(gen), str(k), str(d / "ico.tmp")], check=True, stdout=subprocess.DEVNULL)
        (d / "ico.tmp.obj").rename(d / "ico.obj")
        (d / "ico.tmp.inc").rename(d / "ico.inc")
    shutil.copy(SHARED / "mesh.lua", d / "mesh.lua")
    return d


def bench_mesh(t: Table, tmp: Path, runs: int, pov: str | None, cache: Path, quick: bool):
    section("3. 1,003,520-triangle mesh, 512x512, 1 spp")
    d = mesh_files(cache, 224)
    rs = repeat(["rt", str(d / "mesh.lua"), "--size", "512x512", "--spp", "1", "-o", str(tmp / "mesh.png"), "--quiet"],
                runs, cwd=tmp)
    if rs[-1].rc != 0:
        t.add("3 mesh", "rt", f"exit {rs[-1].rc}: {last_line(rs[-1].stderr)}", "", "ERROR")
        return d
    wall = median([r.wall for r in rs])
    rss = max(r.maxrss for r in rs)
    cpu = median([r.cpu for r in rs])
    t.check("3 mesh", "rt whole process wall", wall, f"{s(wall)} (median of {len(rs)}; CPU {s(cpu)})", wall < 2.4,
            "< 2.4 s")
    t.check("3 mesh", "rt peak RSS", rss, f"{rss / 2**20:.0f} MiB", rss < GIB, "< 1 GiB")
    try:
        p = probe("mesh", d / "ico.obj", d / "mesh.lua", 512, 512, max(1, runs))
    except Exception as e:  # noqa: BLE001
        t.add("3 mesh", "in-process figures", str(e)[:160], "", "ERROR")
        return d
    t.add("3 mesh", "OBJ load (Mesh.load) / BVH build (mesh.build())",
          f"{s(p['obj_load_s'])} / {s(p['bvh_build_s'])} ({p['triangles']:,} triangles)")
    t.add("3 mesh", "render: first (incl. BVH build) / BVH built",
          f"{s(p['render_cold_s'])} / {s(p['render_warm_s'])} ({p['rays'] / 1e6:.2f} M rays)")
    if quick:
        t.add("3 mesh", "POV-Ray", "skipped (--quick)")
        return d
    if not pov:
        t.add("3 mesh", "POV-Ray", f"skipped: {POV_MISSING}")
        return d
    pruns = repeat([pov, str(SHARED / "mesh_scene.pov"), f"+HI{d / 'ico.inc'}", "+W512", "+H512", *POV_FLAGS,
                    f"+O{tmp / 'mesh_pov.png'}"], 2, cwd=tmp)
    if pruns[-1].rc != 0:
        t.add("3 mesh", "POV-Ray", f"exit {pruns[-1].rc}: {last_line(pruns[-1].stderr)}", "", "ERROR")
        return d
    pw = median([r.wall for r in pruns])
    pt = [pov_times(r.stderr) for r in pruns]
    parse = median([x["Parse Time"] for x in pt if "Parse Time" in x])
    trace = median([x["Trace Time"] for x in pt if "Trace Time" in x])
    t.add("3 mesh", "POV-Ray wall / parse / trace",
          f"{s(pw)} / {s(parse)} / {s(trace)} (peak RSS {max(r.maxrss for r in pruns) / 2**20:.0f} MiB, "
          f"median of {len(pruns)})")
    t.add("3 mesh", "rt wall / POV-Ray wall", f"{wall / pw:.2f}x")
    agreement(t, "3 mesh", tmp / "mesh.png", tmp / "mesh_pov.png")
    return d


def bench_bare(t: Table, mesh_dir: Path | None, runs: int):
    section("4. core ray rate (render_whitted, all rays) vs bare Embree (trace_primary_bare, primary rays)")
    cases = [("Whitted 512x512 16 spp", SHARED / "whitted.lua", 16)]
    if mesh_dir:
        cases.append(("1M mesh 512x512 1 spp", mesh_dir / "mesh.lua", 1))
    for label, lua, spp in cases:
        try:
            p = probe("bare", lua, 512, 512, spp, runs)
        except Exception as e:  # noqa: BLE001
            t.add("4 core vs bare", label, str(e)[:160], "", "ERROR")
            continue
        # The verdict uses the median of run-by-run ratios: each core run is paired with the
        # bare run just before it, so both halves of a ratio saw the same machine load (this
        # machine is shared; a ratio of two medians mixes quiet and busy moments).
        pairs = [(p["core_rays"] / c) / (p["primary"] / b) for b, c in zip(p["bare_all"], p["core_all"])]
        ratio = median(pairs)
        q = statistics.quantiles(pairs, n=4) if len(pairs) >= 2 else [ratio, ratio, ratio]
        t.add("4 core vs bare", f"{label}: bare",
              f"{rate(p['bare_rays_per_s'])} ({p['primary'] / 1e6:.2f} M primary in {s(p['bare_s'])}, "
              f"median of {p['runs']}, {p['threads']} threads)")
        kinds = ", ".join(f"{v / 1e6:.2f} M {k}" for k, v in p["ray_kinds"].items())
        t.add("4 core vs bare", f"{label}: core",
              f"{rate(p['core_rays_per_s'])} ({kinds} in {s(p['core_s'])}; {s(p['core_unlit_s'])} with the "
              f"lights removed); render_job end to end {rate(p['render_job_rays_per_s'])}")
        t.check("4 core vs bare", f"{label}: core / bare", ratio,
                f"{ratio:.2f}x (median of run-by-run ratios, quartiles {q[0]:.2f}-{q[2]:.2f}x; "
                f"ratio of the medians {p['core_rays_per_s'] / p['bare_rays_per_s']:.2f}x)", ratio >= CORE_GOAL,
                f">= {CORE_GOAL:g}x (issue 12)")


def bench_instanced(t: Table, tmp: Path, runs: int):
    section("5. 1,200 instanced trees (benchmarks/instanced_1200.lua), 512x384")
    lua = HERE / "instanced_1200.lua"
    rs = repeat(["rt", str(lua), "--size", "512x384", "-o", str(tmp / "instanced.png"), "--quiet"], runs, cwd=tmp)
    if rs[-1].rc != 0:
        t.add("5 instanced", "rt", f"exit {rs[-1].rc}: {last_line(rs[-1].stderr)}", "", "ERROR")
        return
    wall = median([r.wall for r in rs])
    cpu = median([r.cpu for r in rs])
    t.check("5 instanced", "rt whole process wall", wall, f"{s(wall)} (median of {len(rs)}; CPU {s(cpu)})",
            wall < 1.0, "< 1 s")
    try:
        p = probe("scene", lua, 512, 384, runs)
    except Exception as e:  # noqa: BLE001
        t.add("5 instanced", "in-process figures", str(e)[:160], "", "ERROR")
        return
    t.add("5 instanced", "load (Lua + flatten) / render / rays",
          f"{s(p['load_s'])} / {s(p['render_s'])} / {p['rays'] / 1e6:.2f} M ({p['instances']:,} primitive "
          f"instances, {rate(p['rays_per_s'])})")


def bench_startup(t: Table, tmp: Path, runs: int):
    """The floor under every whole-process figure: `rt --version` for each distinct `rt`
    on PATH (under pyenv, python3 puts the interpreter's own bin/ first, a shell finds the
    shim in ~/.pyenv/shims: both are timed)."""
    section("0. process start-up")
    seen, found = set(), []
    for d in os.environ.get("PATH", "").split(os.pathsep):
        c = Path(d or ".") / "rt"
        if c.is_file() and os.access(c, os.X_OK) and str(c) not in seen:
            seen.add(str(c))
            found.append(c)
    for c in found[:3]:
        w = median([r.wall for r in repeat([str(c), "--version"], runs, cwd=tmp)])
        t.add("0 start-up", f"{c} --version wall", f"{s(w)} (median of {runs})"
              + ("  <- used below" if str(c) == shutil.which("rt") else ""))


# ---------------------------------------------------------------------------- main

def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer runs; skips the POV-Ray mesh and scene repeats")
    ap.add_argument("--runs", type=int, help="runs a timing (default 5, 2 with --quick)")
    ap.add_argument("--only", default="012345", help="sections to run, e.g. 23 (default all)")
    ap.add_argument("--no-povray", action="store_true", help="skip POV-Ray")
    ap.add_argument("--cache", type=Path, default=Path(tempfile.gettempdir()) / "rt-bench-cache",
                    help="where the generated mesh is kept between runs (default %(default)s)")
    args = ap.parse_args()
    runs = args.runs or (2 if args.quick else 5)
    if shutil.which("rt") is None:
        print("run.py: `rt` is not on PATH (install rt first)", file=sys.stderr)
        return 2

    started = time.perf_counter()
    cmdline = "python3 " + " ".join([os.path.relpath(sys.argv[0], Path.cwd()) if os.path.exists(sys.argv[0])
                                     else sys.argv[0], *sys.argv[1:]])
    print(f"$ {cmdline}   (in {Path.cwd()})")
    global POV_MISSING
    if args.no_povray:
        pov, POV_MISSING = None, "--no-povray"
    else:
        pov = ensure_povray()
    for line in machine():
        print(line)
    t = Table()
    mesh_dir = None
    with tempfile.TemporaryDirectory(prefix="rt-bench-") as tmpname:
        tmp = Path(tmpname)
        if "0" in args.only:
            bench_startup(t, tmp, runs)
        if "1" in args.only:
            bench_scenes(t, tmp, 1 if args.quick else 3, budget=8.0)
        if "2" in args.only:
            bench_whitted(t, tmp, max(3, runs), pov)
        if "3" in args.only:
            mesh_dir = bench_mesh(t, tmp, runs if not args.quick else 1, pov, args.cache, args.quick)
        elif "4" in args.only:
            mesh_dir = mesh_files(args.cache, 224)
        if "4" in args.only:
            bench_bare(t, mesh_dir, max(3, runs + 2))
        if "5" in args.only:
            bench_instanced(t, tmp, runs)

    verdicts = [r[4] for r in t.rows]
    total = time.perf_counter() - started
    print(f"\n$ {cmdline}")
    print(f"{sum(v == 'PASS' for v in verdicts)} PASS, {sum(v == 'FAIL' for v in verdicts)} FAIL, "
          f"{sum(v == 'ERROR' for v in verdicts)} ERROR; {total:.0f} s; "
          f"load average at end: {os.getloadavg()[0]:.2f}\n")
    print(t.markdown())
    return 0


if __name__ == "__main__":
    sys.exit(main())
