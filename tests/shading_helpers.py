"""Building small core scenes for the shading tests (shared by test_refraction.py,
test_textures.py, test_bumps.py and the shape tests): materials, lights and textures as the
core's own records, shape parameters by name. Only plumbing: no expected values are made here."""
from __future__ import annotations

import matrices
import numpy as np

from raytracer import _core

scale, translate = matrices.S, matrices.T   # re-exported for the shading tests


def material(kd=(0, 0, 0), **fields) -> _core.Material:
    """A core material (_core.Material: every other field the core's default), black unless
    kd is given."""
    return _core.Material(kd=kd, **fields)


def point_light(position, colour=(1, 1, 1), falloff=(1, 0, 0)) -> _core.PointLight:
    return _core.PointLight(position=position, colour=colour, falloff=falloff)


def box_scene(matrices, materials, textures=(), lights=()) -> _core.Scene:
    """Unit boxes ([0,1]^3) placed by 4x4 matrices; box i gets materials[i] (_core.Material)."""
    s = _core.Scene()
    m = np.array([np.asarray(x, float)[:3] for x in matrices])
    s.add_shapes(np.full(len(m), _core.ShapeKind.box, np.int32), m, np.arange(len(m), dtype=np.int32))
    s.set_materials(list(materials))
    s.set_textures(list(textures))
    s.set_lights(list(lights))
    s.commit()
    return s


def render_one(scene, eye, view, up=(0, 1, 0), background=(1, 1, 1), max_depth=30, ambient=(0, 0, 0),
               width=1, height=1, film=None, fovy=30.0):
    """Radiance of one sample per film position (default: the centre of a 1x1 image, the
    ray straight along `view`)."""
    cam = {"eye": list(eye), "view": list(view), "up": list(up), "fovy": fovy, "width": width, "height": height}
    opts = _core.IntegratorOptions(ambient=list(ambient), background_top=list(background), background_bottom=list(background),
                                   max_depth=max_depth, threads=1)
    xy = np.array([[0.5, 0.5]] if film is None else film, np.float32)
    radiance, _ = _core.testing.render_whitted(scene, cam, xy, opts)
    return radiance


def shape_params(kind: str, **values) -> list[float]:
    """A row of add_shapes' params for `kind`: its parameters by name, in the order the core
    reads them (_core.shapes[kind].params), 0 for those not given."""
    names = _core.shapes[kind].params
    unknown = set(values) - set(names)
    if unknown:
        raise ValueError(f"{kind} has no parameters {sorted(unknown)} (it has {names})")
    return [float(values.get(n, 0.0)) for n in names]


def quadric_params(coefficients, lo=(-1, -1, -1), hi=(1, 1, 1)) -> list[float]:
    """The quadric's row: coefficients a..j of a x^2 + b y^2 + c z^2 + d xy + e xz + f yz +
    g x + h y + i z + j, clipped to the box lo..hi."""
    named = dict(zip("abcdefghij", coefficients))
    named.update({f"{end}_{axis}": v for end, corner in (("min", lo), ("max", hi)) for axis, v in zip("xyz", corner)})
    return shape_params("quadric", **named)


def rotate_y(degrees):
    a = np.radians(degrees)
    m = np.eye(4)
    m[0, 0], m[0, 2], m[2, 0], m[2, 2] = np.cos(a), np.sin(a), -np.sin(a), np.cos(a)
    return m


def core_texture(kind="image", levels=(), a=(0, 0, 0), **fields) -> _core.Texture:
    """A core texture (_core.Texture: every other field the core's default) of kind `kind`
    (a name), an image's mip levels as float32 arrays."""
    return _core.Texture(kind=_core.TextureKind[kind], levels=[np.asarray(l, np.float32) for l in levels], a=a,
                         **fields)
