"""Mitsuba's Cornell box built in Blender (pip `bpy`, Blender 5.0) and rendered with Cycles:
the second anchor of benchmarks/cornell.py. Importable without bpy; `render` imports it.

Everything comes from ../shared/reference-scenes/cornell_box.json, Mitsuba's own dump:

- Each shape is Mitsuba's canonical one (the rectangle x, y in [-1, 1] at z = 0 with normal
  +z, the cube [-1, 1]^3) as a Blender mesh with the dump's `to_world` as its object matrix,
  so the world corners are Mitsuba's. Blender's "up" is +z, but nothing here depends on
  which way is up (no sky, no sun): the scene keeps Mitsuba's y-up coordinates as they are.
- Materials: a Diffuse BSDF (roughness 0, Lambertian) of the dump's reflectance, linear RGB.
  Blender's working (scene-linear) space is Linear Rec.709 (`bpy.data.colorspace`, recorded
  in the result), the primaries of Mitsuba scalar_rgb's RGB, so the values go in as they are
  and the EXR is written in the same space.
- The light: the white diffuse BSDF plus an Emission shader of strength 1 and colour the
  dump's radiance (a mesh emitter of strength 1 has radiance equal to its colour), on the
  front side only: Cycles' mesh emission is two-sided, so a Backfacing mix keeps the back
  side plain white (Mitsuba's area emitter is one-sided), and the material's emission
  sampling is 'FRONT' so light samples do not go to the back either.
- The camera: Blender's camera looks along its -z with +y up, so at identity rotation placed
  at (0, 0, 3.9) it is Mitsuba's look-at from (0, 0, 3.9) to the origin, up +y, with world
  -x (the red wall) on the image's left, as in Mitsuba. Field of view 39.3077 degrees on the
  larger side (the image is square, so Mitsuba's `fov_axis = smaller` is the same).
- Path length: Mitsuba's max_depth counts segments (1: the emitter seen, 2: direct light, 8
  the dict's). Cycles counts bounces after the first hit: with max_bounces 0 the first hit
  still gets light samples and its BSDF ray's emission, i.e. direct light, max_depth 2.
  So max_depth D is max_bounces = diffuse_bounces = D - 2 (6 for 8).
- Pixel filter: Cycles' Gaussian of width w has standard deviation w / 4 and is cut at 1.5 w
  (film.cpp: the table spans 3 w, exp(-8 v^2 / w^2)); Mitsuba's has stddev 0.5 cut at 2. So
  width 2: the same stddev, cut at 3 pixels instead of 2 (the weight there is e^-8).
- No adaptive sampling, no denoiser, no clamping (Blender's default clamps indirect light
  at 10), background black, view transform Standard (the EXR is scene-linear anyway),
  CPU, a fixed thread count. Light tree on (Cycles' default) or off.
"""
from __future__ import annotations

import json
import math
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
SCENE_JSON = Path("/work/shared/reference-scenes/cornell_box.json")
if not SCENE_JSON.is_file():
    SCENE_JSON = HERE.parent.parent / "shared" / "reference-scenes" / "cornell_box.json"

INSTALL = ("bpy (Blender as a Python module) is not installed in this Python: `python -m pip "
           "install bpy==5.0.1` (Python 3.11 only), here or in a venv of its own given to "
           "benchmarks/cornell.py as --bpy-python or $RT_BPY_PYTHON (bpy pins numpy < 2, which "
           "rt's tests need); a benchmark anchor, not an rt dependency (docs/cornell.md)")

# The cube's faces as corner indices into the dump's corner list (index 4 x + 2 y + z for
# x, y, z in {0, 1}), each wound counter-clockwise seen from outside (outward normal).
CUBE_FACES = ((0, 1, 3, 2), (4, 6, 7, 5),    # -x, +x
              (0, 4, 5, 1), (2, 3, 7, 6),    # -y, +y
              (0, 2, 6, 4), (1, 5, 7, 3))    # -z, +z


def import_bpy():
    try:
        import bpy
    except ImportError as e:
        raise SystemExit(f"{INSTALL} ({e})") from None
    return bpy


def load_scene(path: Path = SCENE_JSON) -> dict:
    return json.loads(Path(path).read_text())


def _material(bpy, name: str, rgb, emission=None):
    mat = bpy.data.materials.new(name)
    nt = mat.node_tree
    nt.nodes.clear()
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    diffuse = nt.nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.inputs["Color"].default_value = (*rgb, 1.0)
    diffuse.inputs["Roughness"].default_value = 0.0
    if emission is None:
        nt.links.new(diffuse.outputs["BSDF"], out.inputs["Surface"])
        return mat
    emit = nt.nodes.new("ShaderNodeEmission")
    emit.inputs["Color"].default_value = (*emission, 1.0)
    emit.inputs["Strength"].default_value = 1.0
    add = nt.nodes.new("ShaderNodeAddShader")
    nt.links.new(diffuse.outputs["BSDF"], add.inputs[0])
    nt.links.new(emit.outputs["Emission"], add.inputs[1])
    # one-sided: the front (the +normal side, facing down into the room) emits and
    # reflects, the back only reflects
    geom = nt.nodes.new("ShaderNodeNewGeometry")
    mix = nt.nodes.new("ShaderNodeMixShader")
    nt.links.new(geom.outputs["Backfacing"], mix.inputs["Fac"])
    nt.links.new(add.outputs["Shader"], mix.inputs[1])
    nt.links.new(diffuse.outputs["BSDF"], mix.inputs[2])
    nt.links.new(mix.outputs["Shader"], out.inputs["Surface"])
    mat.cycles.emission_sampling = "FRONT"
    return mat


def build(scene_json: dict, width: int, height: int, spp: int, seed: int, max_depth: int,
          light_tree: bool = True, threads: int = 2):
    """The Cornell box as the current (emptied) Blender scene, set up for Cycles."""
    bpy = import_bpy()
    from mathutils import Matrix
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    canon = scene_json["canonical_shapes"]
    mats = {}
    for name, b in scene_json["bsdfs"].items():
        assert b["type"].startswith("diffuse"), b
        mats[name] = _material(bpy, name, b["reflectance_rgb"])
    for name, s in scene_json["shapes"].items():
        verts = [tuple(c) for c in canon[s["type"]]["corners"]]
        faces = [(0, 1, 2, 3)] if s["type"] == "rectangle" else list(CUBE_FACES)
        mesh = bpy.data.meshes.new(name)
        mesh.from_pydata(verts, [], faces)
        mesh.validate()
        if "emitter" in s:
            mesh.materials.append(_material(bpy, name + "-emitter", scene_json["bsdfs"][s["bsdf"]]["reflectance_rgb"],
                                            s["emitter"]["radiance_rgb"]))
        else:
            mesh.materials.append(mats[s["bsdf"]])
        obj = bpy.data.objects.new(name, mesh)
        obj.matrix_world = Matrix(s["to_world"])
        scene.collection.objects.link(obj)

    cam = scene_json["camera"]
    assert cam["fov_axis"] == "smaller" and width == height, "a square image: fov on either axis"
    cd = bpy.data.cameras.new("camera")
    cd.lens_unit = "FOV"
    cd.sensor_fit = "AUTO"
    cd.angle = math.radians(cam["fov_deg"])
    cd.clip_start, cd.clip_end = cam["near_clip"], cam["far_clip"]
    co = bpy.data.objects.new("camera", cd)
    # Mitsuba's camera looks along its +z with +x to the image's left; Blender's looks along
    # its -z with +x to the right: the same view when Blender's axes are Mitsuba's x and z
    # negated, i.e. Mitsuba's to_world times diag(-1, 1, -1, 1)
    co.matrix_world = Matrix(cam["to_world"]) @ Matrix.Diagonal((-1.0, 1.0, -1.0, 1.0))
    scene.collection.objects.link(co)
    scene.camera = co

    world = bpy.data.worlds.new("black")
    bg = world.node_tree.nodes.get("Background") or world.node_tree.nodes.new("ShaderNodeBackground")
    bg.inputs["Color"].default_value = (0.0, 0.0, 0.0, 1.0)
    bg.inputs["Strength"].default_value = 0.0
    scene.world = world

    r = scene.render
    r.engine = "CYCLES"
    r.resolution_x, r.resolution_y, r.resolution_percentage = width, height, 100
    r.pixel_aspect_x = r.pixel_aspect_y = 1.0
    r.film_transparent = False
    r.threads_mode, r.threads = "FIXED", threads
    r.use_persistent_data = False
    r.image_settings.file_format = "OPEN_EXR"
    r.image_settings.color_mode = "RGB"
    r.image_settings.color_depth = "32"
    r.image_settings.exr_codec = "ZIP"
    r.image_settings.linear_colorspace_settings.name = "Linear Rec.709"   # as rendered, no conversion
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    scene.view_settings.exposure = 0.0
    scene.view_settings.gamma = 1.0

    c = scene.cycles
    c.device = "CPU"
    c.samples = spp
    c.use_adaptive_sampling = False
    c.use_denoising = False
    c.seed = seed
    c.use_animated_seed = False
    bounces = max(max_depth - 2, 0)
    c.max_bounces = c.diffuse_bounces = c.glossy_bounces = bounces
    c.transmission_bounces = c.volume_bounces = 0
    c.sample_clamp_direct = c.sample_clamp_indirect = 0.0
    c.use_light_tree = light_tree
    c.pixel_filter_type = "GAUSSIAN"
    c.filter_width = 2.0
    c.film_exposure = 1.0
    c.use_guiding = False
    return scene


def render(out: str | Path, spp: int, seed: int, max_depth: int, light_tree: bool = True,
           width: int = 512, height: int = 512, threads: int = 2) -> dict:
    """Build, render (timed alone: bpy's import and the scene build are not counted, Cycles'
    scene sync and BVH build are, as rt's render_job counts its own), write a linear EXR."""
    bpy = import_bpy()
    scene = build(load_scene(), width, height, spp, seed, max_depth, light_tree, threads)
    # Cycles' status line says when path tracing starts ("Sample 0/N", after the scene sync
    # and BVH build); persistent, or loading a file would drop it
    started = []

    @bpy.app.handlers.persistent
    def on_stats(text):
        if not started and "Sample 0/" in text:
            started.append(time.perf_counter())

    bpy.app.handlers.render_stats.append(on_stats)
    t0, c0 = time.perf_counter(), time.process_time()
    bpy.ops.render.render(write_still=False)
    t1, c1 = time.perf_counter(), time.process_time()
    bpy.app.handlers.render_stats.remove(on_stats)
    bpy.data.images["Render Result"].save_render(str(out), scene=scene)
    return {"spp": spp, "render_s": t1 - t0, "render_cpu_s": c1 - c0,
            "setup_s": (started[0] - t0) if started else None, "light_tree": light_tree,
            "max_bounces": scene.cycles.max_bounces, "blender": bpy.app.version_string,
            "working_space": bpy.data.colorspace.working_space,
            "sampling_pattern": scene.cycles.sampling_pattern}
