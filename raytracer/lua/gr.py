"""The Python side of every gr.* function and node method (gr-api.md section 1, plus the
reflectivity extension of section 3). prelude.lua calls these with the chunk and line of
the scene code that made the call; objects cross into Lua only as integer ids."""
from __future__ import annotations

import sys

from raytracer.lua.values import Args, describe, is_table
from raytracer.scene.flatten import flatten
from raytracer.scene.job import RenderJob
from raytracer.scene.materials import Material, PointLight
from raytracer.scene.nodes import BOX, MESH, SPHERE, GeometryNode, JointNode, Node, Where
from raytracer.scene.transforms import rotation, scaling, translation

IMAGE_SUFFIXES = (".png", ".exr")
from raytracer.lua.render_options import parse as parse_render_options  # noqa: E402  (the options table)
from raytracer.lua.render_options import sphere_light_fields  # noqa: E402  (gr.light's 4th argument)
MATERIAL_FIELDS = ("kd", "ks", "shininess", "reflect")


class GrBindings:
    def __init__(self, runtime):
        self.rt = runtime            # raytracer.lua.runtime.ScriptRun: locations, assets, options
        self.objects: list = []      # id -> Node | Material | PointLight
        self.renders: list[RenderJob] = []

    # -- plumbing ------------------------------------------------------------------------
    def _new(self, obj) -> int:
        self.objects.append(obj)
        return len(self.objects) - 1

    def _lookup(self, ref):
        """(object, description) for what prelude.lua's ref() sent: an integer id is one of
        our objects (object set), anything else is already a description (object None)."""
        if isinstance(ref, int) and not isinstance(ref, bool):
            obj = self.objects[ref]
            return obj, _kind_name(obj)
        return None, ref

    def _obj(self, a: Args, ref, cls, what: str, expected: str):
        """The object behind a Lua argument, or a SceneError naming what was given."""
        obj, given = self._lookup(ref)
        if isinstance(obj, cls):
            return obj
        raise a.fail(f"{what}: {expected} expected, got {given}")

    def _self_node(self, a: Args, ref, method: str) -> Node:
        obj, given = self._lookup(ref)
        if not isinstance(obj, Node):
            raise a.fail(f"node expected as self, got {given} (call it as n:{method}(...), with a colon)")
        return obj

    def bridge(self) -> dict:
        """name -> callable(src, line, *args), wrapped by the runtime for error capture."""
        names = ["node", "joint", "sphere", "cube", "nh_sphere", "nh_box", "mesh", "material", "light",
                 "render", "add_child", "set_material", "rotate", "scale", "translate"]
        return {n: getattr(self, "gr_" + n) for n in names}

    # -- constructors --------------------------------------------------------------------
    def gr_node(self, w: Where, name=None, *extra):
        a = Args(w, "gr.node")
        return self._new(Node(a.string(name, "argument 1 (name)"), w))

    def gr_joint(self, w: Where, name=None, xr=None, yr=None, *extra):
        a = Args(w, "gr.joint")
        n = JointNode(a.string(name, "argument 1 (name)"), w)
        n.x_range = a.tuple(xr, 3, "argument 2 (x range {min, init, max})")
        n.y_range = a.tuple(yr, 3, "argument 3 (y range {min, init, max})")
        n.pose = rotation("y", n.y_range[1]) @ rotation("x", n.x_range[1])
        return self._new(n)

    def gr_sphere(self, w: Where, name=None, *extra):
        a = Args(w, "gr.sphere")
        return self._new(GeometryNode(a.string(name, "argument 1 (name)"), w, shape=SPHERE))

    def gr_cube(self, w: Where, name=None, *extra):
        a = Args(w, "gr.cube")
        return self._new(GeometryNode(a.string(name, "argument 1 (name)"), w, shape=BOX))

    def gr_nh_sphere(self, w: Where, name=None, centre=None, radius=None, *extra):
        a = Args(w, "gr.nh_sphere")
        nm = a.string(name, "argument 1 (name)")
        c = a.tuple(centre, 3, "argument 2 (centre)")
        r = a.number(radius, "argument 3 (radius)")
        if r <= 0:
            raise a.fail(f"argument 3 (radius): positive number expected, got {r:g}")
        return self._new(GeometryNode(nm, w, shape=SPHERE, shape_matrix=translation(*c) @ scaling(r, r, r)))

    def gr_nh_box(self, w: Where, name=None, corner=None, size=None, *extra):
        a = Args(w, "gr.nh_box")
        nm = a.string(name, "argument 1 (name)")
        c = a.tuple(corner, 3, "argument 2 (corner)")
        s = a.number(size, "argument 3 (size)")
        if s <= 0:
            raise a.fail(f"argument 3 (size): positive number expected, got {s:g}")
        return self._new(GeometryNode(nm, w, shape=BOX, shape_matrix=translation(*c) @ scaling(s, s, s)))

    def gr_mesh(self, w: Where, name=None, filename=None, *extra):
        a = Args(w, "gr.mesh")
        nm = a.string(name, "argument 1 (name)")
        fn = a.string(filename, "argument 2 (OBJ file name)")
        mesh = self.rt.assets.mesh(fn, [self.rt.dir_of(w), self.rt.scene_dir], w)
        return self._new(GeometryNode(nm, w, shape=MESH, mesh=mesh, mesh_path=fn))

    def gr_material(self, w: Where, kd=None, ks=None, p=None, reflect=None, *extra):
        a = Args(w, "gr.material")
        keys = list(kd.keys()) if is_table(kd) else None
        if keys is not None and ks is None and p is None and (not keys or any(isinstance(k, str) for k in keys)):
            f = a.fields(kd, dict.fromkeys(MATERIAL_FIELDS), "table form")
            m = Material(kd=a.tuple(f["kd"], 3, "kd") if "kd" in f else Material.kd,
                         ks=a.tuple(f["ks"], 3, "ks") if "ks" in f else Material.ks,
                         shininess=a.number(f["shininess"], "shininess") if "shininess" in f else Material.shininess,
                         reflect=a.rgb_or_number(f["reflect"], "reflect") if "reflect" in f else Material.reflect)
        else:
            m = Material(kd=a.tuple(kd, 3, "argument 1 (kd)"), ks=a.tuple(ks, 3, "argument 2 (ks)"),
                         shininess=a.number(p, "argument 3 (shininess)"),
                         reflect=(0.0, 0.0, 0.0) if reflect is None else
                         a.rgb_or_number(reflect, "argument 4 (reflectivity)"))
        if m.shininess < 0:
            raise a.fail(f"shininess: number >= 0 expected, got {m.shininess:g}")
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
            raise a.fail(f"argument 1 (child): node expected, got nil (to add a child to '{p.name}', "
                         "call parent:add_child(child), with a colon)")
        c = self._obj(a, child, Node, "argument 1 (child)", "node")
        p.children.append((c, w))

    def gr_set_material(self, w: Where, node=None, material=None, *extra):
        a = Args(w, "set_material")
        n = self._self_node(a, node, "set_material")
        if material == "nil":
            raise a.fail("argument 1 (material): material expected, got nil (call node:set_material(m), "
                         "with a colon)")
        if not isinstance(n, GeometryNode):
            raise a.fail(f"Geometry node expected, got the plain node '{n.name}'")
        n.material = self._obj(a, material, Material, "argument 1 (material)", "material")

    def gr_rotate(self, w: Where, node=None, axis=None, degrees=None, *extra):
        a = Args(w, "rotate")
        n = self._self_node(a, node, "rotate")
        ax = a.string(axis, "argument 1 (axis)")
        if ax.lower() not in ("x", "y", "z"):
            raise a.fail(f"Axis must be x, y or z, got '{ax}'")
        n.premultiply(rotation(ax.lower(), a.number(degrees, "argument 2 (degrees)")))

    def gr_scale(self, w: Where, node=None, sx=None, sy=None, sz=None, *extra):
        a = Args(w, "scale")
        n = self._self_node(a, node, "scale")
        n.premultiply(scaling(a.number(sx, "argument 1 (sx)"), a.number(sy, "argument 2 (sy)"),
                              a.number(sz, "argument 3 (sz)")))

    def gr_translate(self, w: Where, node=None, tx=None, ty=None, tz=None, *extra):
        a = Args(w, "translate")
        n = self._self_node(a, node, "translate")
        n.premultiply(translation(a.number(tx, "argument 1 (tx)"), a.number(ty, "argument 2 (ty)"),
                                  a.number(tz, "argument 3 (tz)")))

    # -- rendering -----------------------------------------------------------------------
    def gr_render(self, w: Where, root=None, filename=None, width=None, height=None, eye=None, view=None,
                  up=None, fovy=None, ambient=None, lights=None, options=None, *extra):
        a = Args(w, "gr.render")
        r = self._obj(a, root, Node, "argument 1 (root)", "node")
        out = a.string(filename, "argument 2 (output file name)")
        if not out.lower().endswith(IMAGE_SUFFIXES):
            raise a.fail(f"argument 2 (output file name): a name ending in .png or .exr expected, got '{out}'")
        wd = a.integer(width, "argument 3 (width)", 1)
        ht = a.integer(height, "argument 4 (height)", 1)
        e = a.tuple(eye, 3, "argument 5 (eye)")
        v = a.tuple(view, 3, "argument 6 (view direction)")
        u = a.tuple(up, 3, "argument 7 (up)")
        fov = a.number(fovy, "argument 8 (fovy, degrees)")
        amb = a.tuple(ambient, 3, "argument 9 (ambient)")
        single, given = self._lookup(lights)
        if single is not None:
            raise a.fail(f"argument 10 (lights): a list of lights expected, got {given}"
                         " (put a single light in braces: {light})")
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
            raise a.fail("argument 6 (view direction): a non-zero direction expected, got {0, 0, 0}")
        cx = (v[1] * u[2] - v[2] * u[1], v[2] * u[0] - v[0] * u[2], v[0] * u[1] - v[1] * u[0])
        if sum(x * x for x in cx) <= 1e-20 * sum(x * x for x in v) * max(sum(x * x for x in u), 1e-300):
            raise a.fail(f"argument 7 (up): a direction not parallel to the view direction expected, "
                         f"got {{{u[0]:g}, {u[1]:g}, {u[2]:g}}}")
        opts = self._render_options(a, options)
        flat = flatten(r, w, bounds=self.rt.bounds)
        self.renders.append(RenderJob(w, flat, out, wd, ht, e, v, u, fov, amb, light_list, opts))

    def _render_options(self, a: Args, options) -> dict:
        if options is None:
            return {}
        return parse_render_options(a, options)

    # -- the rest of the environment -----------------------------------------------------
    def print(self, text: str) -> None:
        print(text, file=sys.stderr)


def _kind_name(obj) -> str:
    if isinstance(obj, GeometryNode):
        return f"the geometry node '{obj.name}'"
    if isinstance(obj, Node):
        return f"the node '{obj.name}'"
    return "a material" if isinstance(obj, Material) else "a light"
