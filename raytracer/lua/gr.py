"""The Python side of every gr.* function and node method (gr-api.md section 1, plus the
reflectivity extension of section 3). prelude.lua calls these with the chunk and line of
the scene code that made the call; objects cross into Lua only as integer ids."""
from __future__ import annotations

import sys
from dataclasses import replace

from raytracer import _core
from raytracer.errors import printable
from raytracer.imageio.read import find_environment
from raytracer.lua.animate import ANIMATION_CALLS, AnimationCalls
from raytracer.lua.hints import Hints
from raytracer.lua.implicit import IMPLICIT_CALLS, ImplicitCalls
from raytracer.lua.media import MEDIA_CALLS, MediaCalls
from raytracer.lua.modelling import MODELLING_CALLS, ModellingCalls
from raytracer.lua.older import OLDER_CALLS, OlderCalls
from raytracer.lua.patches import PATCH_CALLS, PatchCalls
from raytracer.lua.render_options import parse as parse_render_options
from raytracer.lua.render_options import sphere_light_fields
from raytracer.lua.subdivision import file_mesh_options
from raytracer.lua.values import Args, describe, did_you_mean, is_table
from raytracer.lua.volumes import VOLUME_CALLS, VolumeCalls
from raytracer.scene.assets import not_found
from raytracer.scene.flatten import flatten
from raytracer.scene.job import RenderJob
from raytracer.scene.materials import SURFACE_FIELDS, Material, Medium, PointLight
from raytracer.scene.nodes import MESH, NodeRef, ShapeData, Where
from raytracer.textures import Texture
from raytracer.textures.image import IMAGE_SUFFIXES as TEXTURE_SUFFIXES
from raytracer.textures.image import ImageError, load_levels

IMAGE_SUFFIXES = (".png", ".exr")
# gr.material{}'s fields: the core's (_core.Material, in its order) but what the node adds.
MATERIAL_FIELDS = tuple(f for f in _core.Material.fields if f not in SURFACE_FIELDS)
MATERIAL_LATER: dict[str, str] = {}   # every table field is implemented (emission, roughness: docs/gr-api.md)
MAX_GLOSSY_SAMPLES = _core.MAX_GLOSSY_SAMPLES


def across(v) -> str:
    """An up vector for view direction v: the first of +y, -z, +x well away from it."""
    n = sum(x * x for x in v) ** 0.5
    for c in ((0, 1, 0), (0, 0, -1), (1, 0, 0)):
        if abs(sum(a * b for a, b in zip(c, v))) < 0.9 * n:
            return "{{{}, {}, {}}}".format(*c)
    return "{0, 1, 0}"


MAX_COORDINATE = 1e30   # the camera's: Embree traces in float (to 3.4e38), and a ray spans the scene
COLORSPACES = ("auto", "srgb", "linear")   # gr.texture's colorspace option (gr-api.md section 3)
# Procedural texture defaults (docs/gr-api.md, Textures).
PROCEDURAL_DEFAULTS = {
    "checker": {"a": (1.0, 1.0, 1.0), "b": (0.0, 0.0, 0.0)},
    "noise": {"a": (0.0, 0.0, 0.0), "b": (1.0, 1.0, 1.0), "octaves": 4},
    "marble": {"a": (0.9, 0.9, 0.85), "b": (0.25, 0.25, 0.3), "octaves": 4, "frequency": 1.0, "turbulence": 4.0},
    "wood": {"a": (0.75, 0.55, 0.3), "b": (0.4, 0.22, 0.08), "octaves": 3, "frequency": 4.0, "turbulence": 0.5},
}


def _rgb_text(c) -> str:
    return "{" + ", ".join(f"{x:g}" for x in c) + "}"


class GrBindings(AnimationCalls, ModellingCalls, ImplicitCalls, PatchCalls, MediaCalls, VolumeCalls, OlderCalls):
    """The Python twins of the gr calls. Those lua/dag.lua does itself (node and primitive
    constructors, add_child, set_material, rotate, scale, translate) come here only when
    its quick checks fail: the twin then raises the error, or returns the checked values."""

    def __init__(self, runtime):
        self.rt = runtime            # raytracer.lua.runtime.ScriptRun: locations, assets, options
        self.objects: list = []      # id -> ShapeData | Material | PointLight | Texture
        self.surfaces: dict[int, tuple] = {}   # node id -> (texture, bump, bump strength)
        self.media_of: dict[int, Medium] = {}  # node id -> the medium inside it (set_medium)
        self.keyframed: dict[int, tuple] = {}  # node id -> (Keyframes, pre, at the frame, where): lua/animate.py
        self.camera_paths: list[tuple] = []  # gr.camera_path's (CameraPath, what it returned): lua/animate.py
        self.material_wheres: dict[int, Where] = {}   # id(Material) -> its gr.material call
        self.renders: list[RenderJob] = []
        self.hints = Hints(runtime)      # what a nil argument's error says about its source
        self.dag = None                  # lua/dagview.LuaDag, once the Lua state exists

    # -- plumbing ------------------------------------------------------------------------
    def _new(self, obj) -> int:
        self.objects.append(obj)
        return len(self.objects) - 1

    def _lookup(self, ref):
        """(object, description) for what prelude.lua's ref() sent: an integer id >= 0 is one
        of our objects, a negative one a node of the DAG (object set), anything else is
        already a description (object None)."""
        if isinstance(ref, int) and not isinstance(ref, bool):
            obj = self.dag.node(-ref) if ref < 0 else self.objects[ref]
            return obj, _kind_name(obj)
        return None, ref

    def _obj(self, a: Args, ref, cls, what: str, expected: str):
        """The object behind a Lua argument, or a SceneError naming what was given."""
        obj, given = self._lookup(ref)
        if isinstance(obj, cls):
            return obj
        if given == "nil":
            raise a.nil(what, expected, tuple(k for k in ("node", "material", "light", "texture") if k in expected)
                        + (("string",) if "file name" in expected else ()))
        raise a.fail(f"{what}: {expected} expected, got {given}")

    def _self_node(self, a: Args, ref, method: str) -> NodeRef:
        obj, given = self._lookup(ref)
        if not isinstance(obj, NodeRef):
            raise a.fail(f"node expected as self, got {given} (call it as n:{method}(...), with a colon)")
        return obj

    def bridge(self) -> dict:
        """name -> callable(src, line, *args), wrapped by the runtime for error capture."""
        names = [*ANIMATION_CALLS, *MODELLING_CALLS, *IMPLICIT_CALLS, *PATCH_CALLS, *MEDIA_CALLS, *VOLUME_CALLS,
                 *OLDER_CALLS, "node", "joint", "sphere", "cube", "nh_sphere", "nh_box", "mesh", "material", "light",
                 "render", "add_child", "set_material", "rotate", "scale", "translate", "motion"]
        names += ["texture", "normal_map", "checker", "noise", "marble", "wood", "set_texture", "set_bump"]
        return {n: self.hints.wrap(getattr(self, "gr_" + n)) for n in names}

    # -- constructors --------------------------------------------------------------------
    def gr_node(self, w: Where, name=None, *extra):
        return Args(w, "gr.node").string(name, "argument 1 (name)")

    def gr_joint(self, w: Where, name=None, xr=None, yr=None, *extra):
        """The name and the initial x and y angles (dag.lua makes the pose Ry(y) Rx(x))."""
        a = Args(w, "gr.joint")
        nm = a.string(name, "argument 1 (name)")
        x_range = a.tuple(xr, 3, "argument 2 (x range {min, init, max})")
        y_range = a.tuple(yr, 3, "argument 3 (y range {min, init, max})")
        return nm, x_range[1], y_range[1]

    def _unit_shape(self, w: Where, fn: str, name) -> str:
        """A canonical shape placed only by node transforms: gr.sphere, gr.cube, gr.cylinder, ..."""
        return Args(w, fn).string(name, "argument 1 (name)")

    def gr_sphere(self, w: Where, name=None, *extra):
        return self._unit_shape(w, "gr.sphere", name)

    def gr_cube(self, w: Where, name=None, *extra):
        return self._unit_shape(w, "gr.cube", name)

    def _placed(self, w: Where, fn: str, name, centre, size, what: str, size_what: str) -> tuple:
        """gr.nh_sphere and gr.nh_box: name, x, y, z, size."""
        a = Args(w, fn)
        nm = a.string(name, "argument 1 (name)")
        c = a.tuple(centre, 3, f"argument 2 ({what})")
        s = a.number(size, f"argument 3 ({size_what})")
        if s <= 0:
            raise a.fail(f"argument 3 ({size_what}): positive number expected, got {s:g}")
        return (nm, *c, s)

    def gr_nh_sphere(self, w: Where, name=None, centre=None, radius=None, *extra):
        return self._placed(w, "gr.nh_sphere", name, centre, radius, "centre", "radius")

    def gr_nh_box(self, w: Where, name=None, corner=None, size=None, *extra):
        return self._placed(w, "gr.nh_box", name, corner, size, "corner", "size")

    def gr_mesh(self, w: Where, name=None, filename=None, options=None, *extra):
        a = Args(w, "gr.mesh")
        nm = a.string(name, "argument 1 (name)")
        fn = a.string(filename, "argument 2 (OBJ file name)")
        smooth, scheme, level = file_mesh_options(a, options, "argument 3 (options)")
        dirs = [self.rt.dir_of(w), self.rt.scene_dir]
        mesh = (self.rt.assets.subdivided(fn, dirs, w, scheme, level, reads=self.rt.reads) if scheme else
                self.rt.assets.mesh(fn, dirs, w, smooth=smooth, reads=self.rt.reads))
        return nm, self._new(ShapeData(MESH, mesh=mesh, mesh_path=fn))

    def gr_material(self, w: Where, kd=None, ks=None, p=None, reflect=None, *extra):
        a = Args(w, "gr.material")
        keys = list(kd.keys()) if is_table(kd) else None
        if keys is not None and ks is None and p is None and (not keys or any(isinstance(k, str) for k in keys)):
            f = a.fields(kd, dict.fromkeys(MATERIAL_FIELDS), "table form")
            m = Material(kd=a.tuple(f["kd"], 3, "kd") if "kd" in f else Material.kd,
                         ks=a.tuple(f["ks"], 3, "ks") if "ks" in f else Material.ks,
                         shininess=a.number(f["shininess"], "shininess") if "shininess" in f else Material.shininess,
                         reflect=a.rgb_or_number(f["reflect"], "reflect") if "reflect" in f else Material.reflect,
                         transmit=a.rgb_or_number(f["transmit"], "transmit") if "transmit" in f else Material.transmit,
                         ior=a.number(f["ior"], "ior") if "ior" in f else Material.ior,
                         absorption=a.rgb_or_number(f["absorption"], "absorption") if "absorption" in f
                         else Material.absorption)
            if m.ior <= 0:
                raise a.fail(f"ior: number > 0 expected, got {m.ior:g}")
            for name in ("transmit", "absorption"):
                if min(getattr(m, name)) < 0:
                    raise a.fail(f"{name}: numbers >= 0 expected, got {_rgb_text(getattr(m, name))}")
            extra = {}
            if "roughness" in f:
                extra["roughness"] = a.number(f["roughness"], "roughness")
                if not 0 <= extra["roughness"] <= 1:
                    raise a.fail(f"roughness: a number in [0, 1] expected, got {extra['roughness']:g}")
            if "emission" in f:
                extra["emission"] = a.rgb_or_number(f["emission"], "emission")
                if min(extra["emission"]) < 0:
                    raise a.fail(f"emission: numbers >= 0 expected (radiance), got {_rgb_text(extra['emission'])}")
            if "light_samples" in f:
                extra["light_samples"] = a.integer(f["light_samples"], "light_samples", 1)
            if "glossy_samples" in f:
                extra["glossy_samples"] = a.integer(f["glossy_samples"], "glossy_samples", 1)
                if extra["glossy_samples"] > MAX_GLOSSY_SAMPLES:
                    raise a.fail(f"glossy_samples: a whole number in 1..{MAX_GLOSSY_SAMPLES} expected, "
                                 f"got {extra['glossy_samples']}")
            if extra:
                m = replace(m, **extra)
        else:
            m = Material(kd=a.tuple(kd, 3, "argument 1 (kd)"), ks=a.tuple(ks, 3, "argument 2 (ks)"),
                         shininess=a.number(p, "argument 3 (shininess)"),
                         reflect=(0.0, 0.0, 0.0) if reflect is None else
                         a.rgb_or_number(reflect, "argument 4 (reflectivity)"))
        if m.shininess < 0:
            raise a.fail(f"shininess: number >= 0 expected, got {m.shininess:g}")
        self.material_wheres[id(m)] = w
        return self._new(m)

    def gr_light(self, w: Where, pos=None, colour=None, falloff=None, shape=None, *extra):
        a = Args(w, "gr.light")
        p = a.tuple(pos, 3, "argument 1 (position)")
        c = a.tuple(colour, 3, "argument 2 (colour)")
        f = a.tuple(falloff, 3, "argument 3 (falloff {c0, c1, c2})")
        if min(f) < 0 or max(f) <= 0:
            raise a.fail(f"argument 3 (falloff): c0, c1, c2 >= 0 and not all 0 expected, got {{{f[0]:g}, {f[1]:g}, {f[2]:g}}}")
        radius, samples = sphere_light_fields(a, shape)   # the 4th argument (extension)
        return self._new(PointLight(p, c, f, radius, samples))

    # -- node methods --------------------------------------------------------------------
    def gr_add_child(self, w: Where, parent=None, child=None, *extra):
        a = Args(w, "add_child")
        p = self._self_node(a, parent, "add_child")
        if child == "nil":
            raise a.nil("argument 1 (child)", "node", ("node",), dot_hint=f"to add a child to '{p.name}', "
                        "call parent:add_child(child), with a colon")
        self._obj(a, child, NodeRef, "argument 1 (child)", "node")
        if p.shape == "csg":
            raise a.fail(f"the CSG node '{p.name}' takes no children (its solid is made of its operands; "
                         "put it under a gr.node to group it with others)")
        raise AssertionError("add_child: dag.lua's checks let this call through")

    def gr_set_material(self, w: Where, node=None, material=None, *extra):
        a = Args(w, "set_material")
        n = self._self_node(a, node, "set_material")
        if material == "nil":
            raise a.nil("argument 1 (material)", "material", ("material",),
                        dot_hint="call node:set_material(m), with a colon")
        if not n.is_geometry:
            raise a.fail(f"Geometry node expected, got the plain node '{n.name}'")
        self._obj(a, material, Material, "argument 1 (material)", "material")
        return material   # its id: dag.lua sets it

    # The transforms: dag.lua pre-multiplies; these check what its quick checks did not take.
    def gr_rotate(self, w: Where, node=None, axis=None, degrees=None, *extra):
        a = Args(w, "rotate")
        self._self_node(a, node, "rotate")
        ax = a.string(axis, "argument 1 (axis)")
        if ax.lower() not in ("x", "y", "z"):
            raise a.fail(f"Axis must be x, y or z, got '{ax}'")
        return ax.lower(), a.number(degrees, "argument 2 (degrees)")

    def gr_scale(self, w: Where, node=None, sx=None, sy=None, sz=None, *extra):
        a = Args(w, "scale")
        self._self_node(a, node, "scale")
        return a.number(sx, "argument 1 (sx)"), a.number(sy, "argument 2 (sy)"), a.number(sz, "argument 3 (sz)")

    def gr_translate(self, w: Where, node=None, tx=None, ty=None, tz=None, *extra):
        a = Args(w, "translate")
        self._self_node(a, node, "translate")
        return a.number(tx, "argument 1 (tx)"), a.number(ty, "argument 2 (ty)"), a.number(tz, "argument 3 (tz)")

    # n:motion (gr-api.md, "Motion blur"): what the node does over the shutter.
    MOTION_FIELDS = {"translate": 0, "rotate": 0, "scale": 0}
    MAX_MOTION_DEGREES = 180   # the core slerps the short way: a half turn or more would go back

    def _motion_rotations(self, a: Args, v) -> list[tuple[str, float]]:
        """rotate = {axis, degrees} or {{axis, degrees}, ...}, applied in that order."""
        what = "argument 1 (motion).rotate"
        if not is_table(v) or len(list(v.keys())) == 0:
            raise a.fail(f"{what}: {{axis, degrees}} or a list of them expected, got {describe(v)}")
        pairs = [v] if not is_table(v[1]) else [v[i] for i in range(1, len(list(v.keys())) + 1)]
        out = []
        for k, pair in enumerate(pairs):
            at = what if pairs[0] is v else f"{what}[{k + 1}]"
            if not is_table(pair) or set(pair.keys()) != {1, 2}:
                raise a.fail(f"{at}: {{axis, degrees}} expected, got {describe(pair)}")
            axis = a.string(pair[1], f"{at}[1] (axis)")
            if axis.lower() not in ("x", "y", "z"):
                raise a.fail(f"{at}[1] (axis): x, y or z expected, got '{axis}'")
            out.append((axis.lower(), a.number(pair[2], f"{at}[2] (degrees)")))
        total = sum(abs(d) for _, d in out)
        if total >= self.MAX_MOTION_DEGREES:
            raise a.fail(f"{what}: less than {self.MAX_MOTION_DEGREES} degrees in all expected (a motion turns the "
                         f"short way over the shutter), got {total:g}")
        return out

    def gr_motion(self, w: Where, node=None, spec=None, *extra):
        """What happens over the shutter, as steps dag.lua composes in order: scale ('s', x,
        y, z), the rotations ('r', axis, degrees), then translate ('t', x, y, z)."""
        a = Args(w, "motion")
        if self._self_node(a, node, "motion").id in self.keyframed:
            raise a.fail("the node has keyframes (n:keyframes); a node moves by keyframes or by n:motion, not both")
        f = a.fields(spec, self.MOTION_FIELDS, "argument 1 (motion)")
        if not f:
            raise a.fail("argument 1 (motion): at least one of translate, rotate, scale expected, got an empty table")
        steps: list = []
        if "scale" in f:
            sc = a.tuple(f["scale"], 3, "argument 1 (motion).scale")
            if min(sc) <= 0:
                raise a.fail(f"argument 1 (motion).scale: factors > 0 expected, got "
                             f"{{{sc[0]:g}, {sc[1]:g}, {sc[2]:g}}}")
            steps += ["s", *sc]
        for axis, degrees in self._motion_rotations(a, f["rotate"]) if "rotate" in f else ():
            steps += ["r", axis, degrees]
        if "translate" in f:
            steps += ["t", *a.tuple(f["translate"], 3, "argument 1 (motion).translate")]
        return tuple(steps)

    # -- textures (gr-api.md section 3): gr.texture, gr.normal_map, procedural textures,
    #    set_texture, set_bump -----------------------------------------------------------
    def _image(self, a: Args, w: Where, path: str, decode_srgb: bool) -> tuple[list, object]:
        """The image's mip pyramid (decoded from sRGB or not) and the file found."""
        if not path.lower().endswith(TEXTURE_SUFFIXES):
            raise a.fail(f"an image file ({', '.join(TEXTURE_SUFFIXES)}) expected, got '{path}'")
        found, looked = self.rt.assets.find(path, [self.rt.dir_of(w), self.rt.scene_dir], self.rt.reads, a.fn, w)
        if found is None:
            raise a.fail(not_found("image file", path, looked))
        try:
            return load_levels(found, decode_srgb), found
        except ImageError as e:
            raise a.fail(f"cannot read image file '{path}': {e}") from None

    def _placement(self, a: Args, f: dict, n: int, what: str) -> dict:
        """scale and offset fields: a number or an n-tuple (images 2, solid textures 3)."""
        out = {}
        for key, default in (("scale", 1.0), ("offset", 0.0)):
            if key not in f:
                continue
            v = f[key]
            vals = a.tuple(v, n, f"{what}.{key}") if is_table(v) else (a.number(v, f"{what}.{key}"),) * n
            if key == "scale" and min(abs(x) for x in vals) == 0:
                raise a.fail(f"{what}.scale: non-zero numbers expected, got 0")
            out[key] = tuple(vals) + (default,) * (3 - n)
        return out

    def _image_texture(self, w: Where, fn: str, path, options, normal_map: bool) -> int:
        a = Args(w, fn)
        p = a.string(path, "argument 1 (image file name)")
        names = {"scale": 0, "offset": 0} if normal_map else {"scale": 0, "offset": 0, "colorspace": 0}
        f = {} if options is None else a.fields(options, names, "argument 2 (options)")
        place = self._placement(a, f, 2, "options")
        colorspace = "linear" if normal_map else "auto"   # a normal map is data, never colour
        if "colorspace" in f:
            colorspace = a.string(f["colorspace"], "options.colorspace")
            if colorspace not in COLORSPACES:
                raise a.fail(f"options.colorspace: 'auto', 'srgb' or 'linear' expected, got '{colorspace}'"
                             f"{did_you_mean(colorspace.lower(), COLORSPACES)}")
        levels, found = self._image(a, w, p, decode_srgb=colorspace != "linear")
        return self._new(Texture("image", levels=levels, normal_map=normal_map, path=p, colorspace=colorspace,
                                 source=found, **place))

    def gr_texture(self, w: Where, path=None, options=None, *extra):
        return self._image_texture(w, "gr.texture", path, options, normal_map=False)

    def gr_normal_map(self, w: Where, path=None, options=None, *extra):
        return self._image_texture(w, "gr.normal_map", path, options, normal_map=True)

    def _procedural(self, w: Where, kind: str, params, fields: dict) -> int:
        a = Args(w, f"gr.{kind}")
        f = {} if params is None else a.fields(params, fields, "argument 1")
        t = Texture(kind, **self._placement(a, f, 3, kind), **PROCEDURAL_DEFAULTS[kind])
        for key in ("a", "b"):
            if key in f:
                setattr(t, key, a.rgb_or_number(f[key], f"{kind}.{key}"))
        if "octaves" in f:
            t.octaves = a.integer(f["octaves"], f"{kind}.octaves", 1)
            if t.octaves > 16:
                raise a.fail(f"{kind}.octaves: a whole number from 1 to 16 expected, got {t.octaves}")
        for key, attr in (("frequency", "frequency"), ("rings", "frequency"), ("turbulence", "turbulence")):
            if key in f:
                setattr(t, attr, a.number(f[key], f"{kind}.{key}"))
        if "space" in f:
            space = a.string(f["space"], f"{kind}.space")
            if space not in ("object", "world"):
                raise a.fail(f"{kind}.space: 'object' or 'world' expected, got '{space}'"
                             f"{did_you_mean(space, ('object', 'world'))}")
            t.world_space = space == "world"
        return self._new(t)

    def gr_checker(self, w: Where, params=None, *extra):
        return self._procedural(w, "checker", params, {"space": 0, "a": 0, "b": 0, "scale": 0, "offset": 0})

    def gr_noise(self, w: Where, params=None, *extra):
        return self._procedural(w, "noise", params, {"space": 0, "a": 0, "b": 0, "scale": 0, "offset": 0, "octaves": 0})

    def gr_marble(self, w: Where, params=None, *extra):
        return self._procedural(w, "marble", params, {"space": 0, "a": 0, "b": 0, "scale": 0, "offset": 0, "octaves": 0,
                                                      "frequency": 0, "turbulence": 0})

    def gr_wood(self, w: Where, params=None, *extra):
        return self._procedural(w, "wood", params, {"space": 0, "a": 0, "b": 0, "scale": 0, "offset": 0, "octaves": 0,
                                                    "rings": 0, "turbulence": 0})

    def _texture_arg(self, a: Args, w: Where, ref, path, what: str, decode_srgb: bool) -> Texture:
        """A texture object, or an image file name (read as gr.texture would)."""
        if isinstance(path, str):
            if not path.lower().endswith(TEXTURE_SUFFIXES):
                raise a.fail(f"{what}: a texture or an image file name ({', '.join(TEXTURE_SUFFIXES)}) expected, "
                             f"got '{path}'")
            levels, found = self._image(a, w, path, decode_srgb)
            # A colour image named by file is 'auto', as gr.texture's default; a height map is data.
            return Texture("image", levels=levels, path=path, colorspace="auto" if decode_srgb else "linear",
                           source=found)
        return self._obj(a, ref, Texture, what, "texture or image file name")

    def gr_set_texture(self, w: Where, node=None, tex=None, path=None, *extra):
        a = Args(w, "set_texture")
        n = self._self_node(a, node, "set_texture")
        if not n.is_geometry:
            raise a.fail(f"Geometry node expected, got the plain node '{n.name}'")
        texture = self._texture_arg(a, w, tex, path, "argument 1 (texture)", decode_srgb=True)
        _, bump, strength = self.surfaces.get(n.id, (None, None, 1.0))
        self.surfaces[n.id] = (texture, bump, strength)

    def gr_set_bump(self, w: Where, node=None, tex=None, path=None, strength=None, *extra):
        a = Args(w, "set_bump")
        n = self._self_node(a, node, "set_bump")
        if not n.is_geometry:
            raise a.fail(f"Geometry node expected, got the plain node '{n.name}'")
        # A height map named by file is data, not colour: read without sRGB decoding.
        bump = self._texture_arg(a, w, tex, path, "argument 1 (bump map)", decode_srgb=False)
        strength = 1.0 if strength is None else a.number(strength, "argument 2 (strength)")
        self.surfaces[n.id] = (self.surfaces.get(n.id, (None,))[0], bump, strength)

    # -- rendering -----------------------------------------------------------------------
    def gr_render(self, w: Where, lights_given="value", camera_path=None, root=None, filename=None, width=None, height=None,
                  eye=None, view=None, up=None, fovy=None, ambient=None, lights=None, options=None, *extra):
        a = Args(w, "gr.render")
        r = self._obj(a, root, NodeRef, "argument 1 (root)", "node")
        out = a.string(filename, "argument 2 (output file name)")
        if not out.lower().endswith(IMAGE_SUFFIXES):
            raise a.fail(f"argument 2 (output file name): a name ending in .png or .exr expected, got '{out}'")
        wd = a.integer(width, "argument 3 (width)", 1)
        ht = a.integer(height, "argument 4 (height)", 1)
        e = a.tuple(eye, 3, "argument 5 (eye)")
        v = a.tuple(view, 3, "argument 6 (view direction)")
        u = a.tuple(up, 3, "argument 7 (up)")
        for what, t in (("argument 5 (eye)", e), ("argument 6 (view direction)", v), ("argument 7 (up)", u)):
            if max(abs(x) for x in t) > MAX_COORDINATE:   # rays are traced in single precision
                raise a.fail(f"{what}: coordinates within +-{MAX_COORDINATE:g} expected, "
                             f"got {{{t[0]:g}, {t[1]:g}, {t[2]:g}}}")
        fov = a.number(fovy, "argument 8 (fovy, degrees)")
        amb = a.tuple(ambient, 3, "argument 9 (ambient)")
        single, given = self._lookup(lights) if lights_given == "one" else (None, None)
        if single is not None:
            raise a.fail(f"argument 10 (lights): a list of lights expected, got {given}"
                         " (put a single light in braces: {light})")
        if lights is None:
            raise a.nil("argument 10 (lights)", "a list of lights", ("table",))
        if not is_table(lights):
            raise a.fail(f"argument 10 (lights): a list of lights expected, got {describe(lights)}")
        light_list = []
        for k in sorted(lights.keys(), key=lambda k: (not isinstance(k, int), k if isinstance(k, int) else 0)):
            if not isinstance(k, int) or isinstance(k, bool):
                raise a.fail(f"argument 10 (lights): a list of lights expected, got a table with key '{k}'")
            light_list.append(self._obj(a, lights[k], PointLight, f"argument 10 (lights)[{k}]", "light"))
        if not (0 < fov < 180):
            raise a.fail(f"argument 8 (fovy): degrees between 0 and 180 expected, got {fov:g}")
        if sum(x * x for x in v) == 0:
            raise a.fail("argument 6 (view direction): a non-zero direction expected, got {0, 0, 0} "
                         "(the direction the camera looks along, not the point it looks at)")
        cx = (v[1] * u[2] - v[2] * u[1], v[2] * u[0] - v[0] * u[2], v[0] * u[1] - v[1] * u[0])
        if sum(x * x for x in cx) <= 1e-20 * sum(x * x for x in v) * max(sum(x * x for x in u), 1e-300):
            raise a.fail(f"argument 7 (up): a direction not parallel to the view direction expected, "
                         f"got {{{u[0]:g}, {u[1]:g}, {u[2]:g}}} along the view {{{v[0]:g}, {v[1]:g}, {v[2]:g}}} "
                         f"(the view is the direction the camera looks along, not a point; give an up across "
                         f"it, such as {across(v)})")
        opts = self._render_options(a, options)
        if isinstance(opts.get("background"), str):   # read when it renders; refused now if outside
            find_environment(opts["background"], w, self.rt.reads)
        flat = flatten(self.dag, r, w, bounds=self.rt.bounds, keyframes=self.keyframe_blur(opts))
        self.renders.append(RenderJob(w, flat, out, wd, ht, e, v, u, fov, amb, light_list, opts,
                                      self.camera_blur(camera_path, e, v, u, opts)))

    def _render_options(self, a: Args, options) -> dict:
        if options is None:
            return {}
        return parse_render_options(a, options, self.option_medium)

    # -- the rest of the environment -----------------------------------------------------
    def print(self, text: str) -> None:
        # The script's own output: its lines and tabs stay, but a carriage return or an ANSI
        # escape could rewrite what rt printed before, so those show as escapes.
        print(printable(text, keep="\n\t"), file=sys.stderr)


def _kind_name(obj) -> str:
    if isinstance(obj, NodeRef):
        return f"the geometry node '{obj.name}'" if obj.is_geometry else f"the node '{obj.name}'"
    if isinstance(obj, Texture):
        return "a texture"
    if isinstance(obj, Medium):
        return "a medium"
    return "a material" if isinstance(obj, Material) else "a light"
