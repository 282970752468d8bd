"""`rt explain SCENE X Y`: the ray tree of one pixel, as the integrator traced it.

The core's integrators record their own work for a one-pixel, one-thread batch
(`_core.Recorder`, ext/integrators/recorder.h): every ray with its hit, every shadow ray
with the first surface along it, every term they added to a sample. Nothing here traces
or shades: this module renders that batch with the render's own scene, camera, sampler and
integrator (the samples are those of the real render: each is a pure function of its pixel,
index and seed), names the primitives and materials after the scene's gr calls, and prints
the tree (or gives it as JSON). The terms of a sample add up to the sample's value, and the
samples' values make the pixel's (docs/cli.md, "rt explain").
"""
from __future__ import annotations

import numpy as np

from raytracer import _core
from raytracer.driver import RenderSettings, build_core_scene, core_options, core_shutter, filter_margin, resolve
from raytracer.errors import RtError
from raytracer.sampling.film import Film
from raytracer.sampling.samplers import CameraSampler
from raytracer.scene.job import RenderJob

# What each kind of term is called in the tree (the keys of a sample's "terms" in JSON).
TERMS = {_core.TermKind.ambient: "ambient", _core.TermKind.emission: "emission",
         _core.TermKind.diffuse: "diffuse", _core.TermKind.specular: "specular",
         _core.TermKind.background: "background", _core.TermKind.light_sample: "light sample",
         _core.TermKind.caustic: "caustic", _core.TermKind.volume: "volume",
         _core.TermKind.scattered: "in-scattered"}
RAYS = {_core.RayKind.camera: "camera ray", _core.RayKind.reflected: "reflected ray",
        _core.RayKind.refracted: "refracted ray", _core.RayKind.bounce: "bounce ray"}
# A reflected or refracted ray's whole subtree is what its parent's "reflected" or
# "refracted" term adds; a path's bounce is its "indirect".
CHILD_TERM = {_core.RayKind.reflected: "reflected", _core.RayKind.refracted: "refracted",
              _core.RayKind.bounce: "indirect"}


class Provenance:
    """Names and gr-call lines of a job's primitives and materials; its lights by their
    place in gr.render's list and their position.

    Reads `job.flat.instance_source(kind, index) -> (name, path, line)` (kind 'shape',
    'csg' or 'mesh', the index as the core numbers that kind's primitives) and
    `job.flat.material_source(index) -> (path, line)`; where the scene package does not
    provide them (yet), an unknown name at the gr.render call's file, line 0."""

    def __init__(self, job: RenderJob, scene: _core.Scene):
        self.job, self.flat = job, job.flat
        self.shapes = len(job.flat.shape_kinds)
        self.analytic = scene.analytic_count
        self.area_solids = [int(s) for s in scene.area_lights.solids]

    def kind_of(self, solid: int) -> tuple[str, int]:
        """(kind, index) of the core's solid number (SurfaceHit::solid): the analytic shapes,
        then the CSG solids' instances, then the mesh instances."""
        if solid < self.shapes:
            return "shape", solid
        if solid < self.analytic:
            return "csg", solid - self.shapes
        return "mesh", solid - self.analytic

    def instance(self, solid: int) -> dict:
        kind, index = self.kind_of(solid)
        source = getattr(self.flat, "instance_source", None)
        name, path, line = source(kind, index) if source else ("?", str(self.job.where.path), 0)
        return {"name": name, "kind": kind, "index": index, "path": str(path), "line": int(line)}

    def material(self, index: int) -> dict:
        source = getattr(self.flat, "material_source", None)
        path, line = source(index) if source else (str(self.job.where.path), 0)
        return {"index": index, "path": str(path), "line": int(line)}

    def light(self, kind: int, index: int) -> dict:
        if kind == _core.LightKind.background:
            return {"kind": "background", "name": "background"}
        if kind == _core.LightKind.area:
            solid = self.area_solids[index]
            return {"kind": "area", "index": index, "emitter": self.instance(solid)}
        position = tuple(float(c) for c in self.job.lights[index].position)
        return {"kind": "point", "index": index, "position": position}


def check_pixel(x: int, y: int, width: int, height: int) -> None:
    if not (0 <= x < width and 0 <= y < height):
        raise RtError(f"explain: pixel ({x}, {y}) is outside the {width}x{height} image "
                      f"(x 0..{width - 1}, y 0..{height - 1}, 0,0 the top-left corner)")


def record(job: RenderJob, x: int, y: int, settings: RenderSettings | None = None):
    """The recorder of pixel (x, y)'s samples (0 .. spp - 1) traced by the render's own
    integrator, the provenance of the job's core scene, and the resolved settings."""
    s = settings or RenderSettings()
    r = resolve(job, s)
    check_pixel(x, y, r.width, r.height)
    if r.integrator in ("bdpt", "mlt"):   # its kernel does not report to the recorder (yet)
        raise RtError(f"explain: integrator '{r.integrator}' does not record its ray tree; use --integrator path")
    # As driver.render_job makes them: the same scene, camera, sampler and integrator.
    scene = build_core_scene(job, r.tonemap, r.medium)
    camera = job.camera(r.width, r.height, r.lens)
    sampler = CameraSampler(r.width, r.spp, r.seed, r.sampler, core_shutter(r.shutter),
                            lens=r.lens.get("type") == "thin" and r.lens.get("aperture", 0) > 0)
    integrator = _core.Integrator(scene, camera, core_options(job, r, s.threads, sampler, scene),
                                  _core.IntegratorKind[r.integrator])
    margin = filter_margin(r.filter)
    film = Film(r.width, max(0, y - margin), min(r.height, y + margin + 1), r.filter, stats=False)
    recorder = _core.Recorder()
    integrator.render(film.core, sampler.core, np.array([y * r.width + x], np.uint32), 0, r.spp, recorder=recorder)
    film.snapshot(1, r.spp)
    # The film's value of the pixel from these samples alone: the render's own, with a
    # filter that reaches no neighbouring pixel's samples (the default box).
    colour = film.image(y, y + 1)[0, x]
    return recorder, Provenance(job, scene), r, colour


def _v(t) -> list[float]:
    return [float(c) for c in t]


def tree(job: RenderJob, x: int, y: int, settings: RenderSettings | None = None) -> dict:
    """The ray tree of pixel (x, y) as plain data (what --json prints)."""
    rec, prov, r, colour = record(job, x, y, settings)
    rays, shadows, terms = rec.rays, rec.shadows, rec.terms
    children: dict[int, list[int]] = {}
    for i, ray in enumerate(rays):
        children.setdefault(ray["parent"], []).append(i)
    queued: dict[int, list[int]] = {}
    for k, sh in enumerate(shadows):
        queued.setdefault(sh["ray"], []).append(k)
    own: dict[int, list[dict]] = {}
    for t in terms:
        own.setdefault(t["ray"], []).append(t)

    def term_of(t: dict) -> dict:
        out = {"term": TERMS[t["kind"]], "value": _v(t["value"])}
        if t["weight"] != 1:
            out["mis_weight"] = t["weight"]
        return out

    def node(i: int) -> dict:
        ray = rays[i]
        n = {"ray": RAYS[ray["kind"]], "depth": ray["depth"], "origin": _v(ray["origin"]),
             "direction": _v(ray["direction"]), "throughput": _v(ray["throughput"])}
        if ray["kind"] == _core.RayKind.bounce:
            n["bsdf_sample"] = {"phase": rays[ray["parent"]]["scattered"],"weight": _v(ray["bsdf_weight"]), "pdf": ray["pdf"], "delta": ray["delta"],
                                "transmitted": ray["transmitted"], "roulette": ray["roulette"]}
        if ray["hit"]:
            n["hit"] = {"t": ray["t"], "point": _v(ray["point"]), "normal": _v(ray["normal"]),
                        "geometric_normal": _v(ray["geometric_normal"]), "front": ray["front"],
                        "kd": _v(ray["kd"]), "node": prov.instance(ray["solid"]),
                        "material": prov.material(ray["material"])}
        else:
            n["hit"] = None
        if ray["scattered"]:
            n["scattered"] = {"t": ray["t"], "point": _v(ray["point"])}
        n["terms"] = [term_of(t) for t in own.get(i, []) if t["shadow"] < 0]
        n["shadow_rays"] = []
        # Whitted's single scattering: the shadow rays from the points along the ray in its
        # medium, summed into one term (there are dozens of them).
        marched = [k for k in queued.get(i, []) if shadows[k]["medium_t"] >= 0]
        if marched:
            value = sum((np.array(t["value"]) for t in own.get(i, []) if t["shadow"] in marched), np.zeros(3))
            n["in_scattering"] = {"points": len({shadows[k]["medium_t"] for k in marched}),
                                  "shadow_rays": len(marched),
                                  "reached": sum(not shadows[k]["blocked"] for k in marched)}
            n["terms"].append({"term": TERMS[_core.TermKind.scattered], "value": _v(value)})
        for k in queued.get(i, []):
            sh = shadows[k]
            if sh["medium_t"] >= 0:
                continue
            if sh["behind"]:
                n["shadow_rays"].append({"light": prov.light(sh["light_kind"], sh["light"]), "behind": True,
                                         "direction": _v(sh["direction"]), "terms": []})
                continue
            s = {"light": prov.light(sh["light_kind"], sh["light"]), "behind": False, "origin": _v(sh["origin"]),
                 "direction": _v(sh["direction"]), "length": sh["tmax"], "blocked": sh["blocked"],
                 "terms": [term_of(t) for t in own.get(i, []) if t["shadow"] == k]}
            if sh["blocker"] >= 0:
                s["first_surface"] = {"t": sh["blocker_t"], "node": prov.instance(sh["blocker"]),
                                      "material": prov.material(sh["blocker_material"])}
            if sh["light_kind"] == _core.LightKind.background or r.integrator != "whitted":
                s.update(light_pdf=sh["light_pdf"], bsdf_pdf=sh["bsdf_pdf"], mis_weight=sh["weight"],
                         contribution=_v(sh["contribution"]))
            if any(c != 1 for c in sh["transmittance"]):
                s["transmittance"] = _v(sh["transmittance"])
            n["shadow_rays"].append(s)
        n["children"] = []
        for c in children.get(i, []):
            n["children"].append(node(c))
            n["terms"].append({"term": CHILD_TERM[rays[c]["kind"]], "value": n["children"][-1]["total"]})
        total = np.zeros(3)
        for t in n["terms"]:
            total += t["value"]
        for s in n["shadow_rays"]:
            for t in s["terms"]:
                total += t["value"]
        n["total"] = _v(total)
        return n

    samples = []
    for j in range(len(rec.radiance)):
        roots = [i for i in children.get(-1, []) if rays[i]["sample"] == j]
        samples.append({"sample": j, "film": _v(rec.film[j]), "rays": [node(i) for i in roots],
                        "radiance": _v(rec.radiance[j]),
                        "terms_sum": _v(sum((np.array(t["value"]) for t in terms if t["sample"] == j), np.zeros(3)))})
    return {"scene": str(job.where.path), "pixel": [x, y], "size": [r.width, r.height],
            "integrator": r.integrator, "spp": r.spp, "seed": r.seed, "filter": str(r.filter),
            "samples": samples, "colour": _v(colour)}


def _c(v) -> str:
    """A colour or vector, four significant digits a component."""
    return "(" + ", ".join(f"{c:.4g}" for c in v) + ")"


def _at(d: dict) -> str:
    return f"{d['path']}:{d['line']}"


def _node_name(d: dict) -> str:
    return f"'{d['name']}' ({_at(d)}; {d['kind']} {d['index']})"


def _light_name(d: dict) -> str:
    if d["kind"] == "background":
        return "the background"
    if d["kind"] == "area":
        return f"area light {d['index'] + 1}, emitter {_node_name(d['emitter'])}"
    return f"light {d['index'] + 1} at {_c(d['position'])}"


def _ray_lines(n: dict, indent: str, out: list[str]) -> None:
    more = indent + "  "
    head = f"{indent}{n['ray']} from {_c(n['origin'])} along {_c(n['direction'])}"
    if n["depth"]:
        head += f", throughput {_c(n['throughput'])}"
    out.append(head)
    if "bsdf_sample" in n:
        b = n["bsdf_sample"]
        what = "delta lobe" if b["delta"] else f"pdf {b['pdf']:.4g}"
        lobe = "phase function sample" if b["phase"] else "BSDF sample"
        out.append(f"{more}{lobe}: {what}, weight {'f' if b['phase'] else 'f|cos|'}/pdf {_c(b['weight'])}"
                   + (", through the surface" if b["transmitted"] else "")
                   + (f", survived roulette with probability {b['roulette']:.4g}" if b["roulette"] < 1 else ""))
    h = n["hit"]
    if "scattered" in n:
        out.append(f"{more}scatters in the medium at t {n['scattered']['t']:.4g}, point {_c(n['scattered']['point'])}")
    elif h is None:
        out.append(f"{more}misses everything")
    else:
        m = h["material"]
        out.append(f"{more}hits {_node_name(h['node'])} at t {h['t']:.4g}, point {_c(h['point'])}"
                   + ("" if h["front"] else " (from inside)"))
        out.append(f"{more}normal {_c(h['normal'])}, material {_at(m)} (material {m['index']}), kd {_c(h['kd'])}")
    if "in_scattering" in n:
        m = n["in_scattering"]
        out.append(f"{more}in its medium: {m['points']} points along the ray, {m['shadow_rays']} shadow rays, "
                   f"{m['reached']} reach their light")
    child = 0
    for t in n["terms"]:
        if t["term"] in CHILD_TERM.values():
            continue
        w = f"  (MIS weight {t['mis_weight']:.4g})" if "mis_weight" in t else ""
        out.append(f"{more}+ {t['term']:<12} {_c(t['value'])}{w}")
    for s in n["shadow_rays"]:
        light = _light_name(s["light"])
        if s["behind"]:
            out.append(f"{more}{light}: behind the surface, no shadow ray")
            continue
        line = f"{more}shadow ray to {light}, along {_c(s['direction'])}, {s['length']:.4g} long: "
        f = s.get("first_surface")
        if s["blocked"]:
            line += f"blocked by {_node_name(f['node'])} at t {f['t']:.4g}" if f else "blocked"
        else:
            line += "reaches the light" + (f" through {_node_name(f['node'])}" if f else "")
        if "transmittance" in s:
            line += f", transmittance {_c(s['transmittance'])}"
        out.append(line)
        if "light_pdf" in s:
            pdf = "0 (a point light)" if s["light_pdf"] == 0 else f"{s['light_pdf']:.4g}"
            out.append(f"{more}  light sample: pdf {pdf}, BSDF pdf "
                       f"{s['bsdf_pdf']:.4g}, MIS weight {s['mis_weight']:.4g}, adds {_c(s['contribution'])} "
                       "if it gets through")
        for t in s["terms"]:
            out.append(f"{more}  + {t['term']:<10} {_c(t['value'])}")
    for t in n["terms"]:
        if t["term"] in CHILD_TERM.values():
            out.append(f"{more}+ {t['term']:<12} {_c(t['value'])}, from:")
            _ray_lines(n["children"][child], more + "  ", out)
            child += 1
    out.append(f"{more}= {_c(n['total'])}")


def text(t: dict) -> str:
    """The tree as indented lines, for a terminal."""
    x, y = t["pixel"]
    out = [f"pixel ({x}, {y}) of {t['scene']} ({t['size'][0]}x{t['size'][1]}, 0,0 the top-left): "
           f"{t['integrator']}, {t['spp']} sample(s), seed {t['seed']}, filter {t['filter']}"]
    for s in t["samples"]:
        out.append(f"sample {s['sample']} at film ({s['film'][0]:.3f}, {s['film'][1]:.3f}): {_c(s['radiance'])}")
        for n in s["rays"]:
            _ray_lines(n, "  ", out)
        if not s["rays"]:
            out.append("  no camera ray (outside the lens's image)")
    note = "" if t["filter"] == "box:0.5" else (
        f" (from these samples alone: the {t['filter']} filter also mixes in neighbouring pixels' samples)")
    out.append(f"pixel colour {_c(t['colour'])}{note}")
    return "\n".join(out)
