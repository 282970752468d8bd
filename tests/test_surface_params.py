"""Texture coordinates and their derivatives at hits (Scene.surface_info): the inputs of
textures and bump maps. Expected values are closed forms written out here, and dp/du,
dp/dv are checked against finite differences of the closed-form parameterisation."""
from __future__ import annotations

import numpy as np
import pytest
from shading_helpers import quadric_params, shape_params

from raytracer import _core

GREY = _core.Material()   # the core's default: grey diffuse


def scene_of(kind: str, matrix=None) -> _core.Scene:
    s = _core.Scene()
    m = np.eye(4)[:3] if matrix is None else np.asarray(matrix, float)[:3]
    s.add_shapes(np.array([_core.ShapeKind[kind]], np.int32), m[None], np.array([0], np.int32))
    s.set_materials([GREY])
    return s


def sphere_point(u, v):
    """The documented parameterisation: u = 0.5 + atan2(x, z)/2pi, v = acos(-y)/pi."""
    phi, theta = 2 * np.pi * (u - 0.5), np.pi * v
    return np.stack([np.sin(theta) * np.sin(phi), -np.cos(theta), np.sin(theta) * np.cos(phi)], -1)


def test_sphere_uv_and_derivatives_match_the_closed_form():
    rng = np.random.default_rng(1)
    u = rng.uniform(0.05, 0.95, 200)
    v = rng.uniform(0.05, 0.95, 200)
    target = sphere_point(u, v)
    origins = target * 3.0                      # shoot straight at each point from outside
    info = scene_of("sphere").surface_info(origins, target - origins)
    np.testing.assert_allclose(info["p"], target, atol=1e-6)
    np.testing.assert_allclose(info["uv"][:, 0], u, atol=1e-6)
    np.testing.assert_allclose(info["uv"][:, 1], v, atol=1e-6)
    h = 1e-6
    np.testing.assert_allclose(info["dpdu"], (sphere_point(u + h, v) - sphere_point(u - h, v)) / (2 * h), atol=1e-4)
    np.testing.assert_allclose(info["dpdv"], (sphere_point(u, v + h) - sphere_point(u, v - h)) / (2 * h), atol=1e-4)
    assert info["front"].all()


def test_a_ray_from_inside_is_not_front_facing_and_its_normal_faces_it():
    info = scene_of("sphere").surface_info(np.array([[0.3, 0.2, 0.0]]), np.array([[0.0, 0.0, -1.0]]))
    assert not info["front"][0]
    assert info["ng"][0] @ np.array([0, 0, -1.0]) < 0


# (ray origin, direction) at the centre of each face of the unit cube, with the expected
# uv at a point offset by (+0.2 along dpdu, +0.1 along dpdv) from the centre.
FACES = {
    "+z": ((0.7, 0.6, 5), (0, 0, -1), (1, 0, 0), (0, 1, 0)),
    "-z": ((0.3, 0.6, -5), (0, 0, 1), (-1, 0, 0), (0, 1, 0)),
    "+x": ((5, 0.6, 0.3), (-1, 0, 0), (0, 0, -1), (0, 1, 0)),
    "-x": ((-5, 0.6, 0.7), (1, 0, 0), (0, 0, 1), (0, 1, 0)),
    "+y": ((0.7, 5, 0.4), (0, -1, 0), (1, 0, 0), (0, 0, -1)),
    "-y": ((0.7, -5, 0.6), (0, 1, 0), (1, 0, 0), (0, 0, 1)),
}


@pytest.mark.parametrize("face", FACES)
def test_box_faces_carry_one_upright_copy_of_the_texture(face):
    o, d, dpdu, dpdv = FACES[face]
    info = scene_of("box").surface_info(np.array([o], float), np.array([d], float))
    np.testing.assert_allclose(info["uv"][0], [0.7, 0.6], atol=1e-9)
    np.testing.assert_allclose(info["dpdu"][0], dpdu, atol=1e-12)
    np.testing.assert_allclose(info["dpdv"][0], dpdv, atol=1e-12)
    # Seen from outside the face, dpdu x dpdv points out of the box: the image is not mirrored.
    assert np.dot(np.cross(dpdu, dpdv), -np.array(d, float)) > 0


def test_derivatives_follow_the_world_transform():
    m = np.diag([2.0, 3.0, 1.0, 1.0])
    m[:3, 3] = (1, 0, 0)
    info = scene_of("box", m).surface_info(np.array([[2.4, 1.8, 5.0]]), np.array([[0, 0, -1.0]]))
    np.testing.assert_allclose(info["uv"][0], [0.7, 0.6], atol=1e-9)
    np.testing.assert_allclose(info["dpdu"][0], [2, 0, 0], atol=1e-12)
    np.testing.assert_allclose(info["dpdv"][0], [0, 3, 0], atol=1e-12)
    np.testing.assert_allclose(info["p_obj"][0], [0.7, 0.6, 1.0], atol=1e-9)


def test_mesh_uv_interpolates_vt_and_derivatives_solve_the_triangle():
    mesh = _core.Mesh.parse("v 0 0 0\nv 2 0 0\nv 0 4 0\nvt 0.1 0.2\nvt 0.9 0.2\nvt 0.1 1.0\nf 1/1 2/2 3/3\n")
    s = _core.Scene()
    s.add_mesh_instances(mesh, np.eye(4)[None, :3], np.array([0], np.int32))
    s.set_materials([GREY])
    info = s.surface_info(np.array([[0.5, 1.0, 3.0]]), np.array([[0, 0, -1.0]]))
    # Barycentrics of (0.5, 1): b1 = 0.25, b2 = 0.25.
    np.testing.assert_allclose(info["uv"][0], [0.1 + 0.8 * 0.25, 0.2 + 0.8 * 0.25], atol=1e-6)
    np.testing.assert_allclose(info["dpdu"][0], [2 / 0.8, 0, 0], atol=1e-5)
    np.testing.assert_allclose(info["dpdv"][0], [0, 4 / 0.8, 0], atol=1e-5)


def test_misses_report_no_surface():
    info = scene_of("sphere").surface_info(np.array([[0, 5, 5.0]]), np.array([[0, 0, -1.0]]))
    assert info["t"][0] == np.inf and info["material"][0] == -1 and not info["front"][0]


# -- the modelling primitives --------------------------------------------------------------
def shape_scene(kind: str, params=None, matrix=None):
    """One `kind` primitive; params: its row (shape_params, quadric_params), or none."""
    s = _core.Scene()
    m = np.eye(4)[:3] if matrix is None else np.asarray(matrix, float)[:3]
    p = np.array([params or shape_params(kind)], float).reshape(1, -1)
    s.add_shapes(np.array([_core.ShapeKind[kind]], np.int32), m[None], np.array([0], np.int32), p)
    s.set_materials([GREY])
    return s


def check_parameterisation(scene, point_of, normal_of, u, v, h=1e-6, atol=1e-4):
    """Shoot at point_of(u, v) along -normal; expect (u, v) back and dp/du, dp/dv equal to
    central differences of point_of; dp/du x dp/dv points outward."""
    target = point_of(u, v)
    n = normal_of(u, v)
    info = scene.surface_info(target + n * 2.0, -n)
    np.testing.assert_allclose(info["p"], target, atol=1e-6)
    np.testing.assert_allclose(info["uv"][:, 0], u, atol=1e-6)
    np.testing.assert_allclose(info["uv"][:, 1], v, atol=1e-6)
    np.testing.assert_allclose(info["dpdu"], (point_of(u + h, v) - point_of(u - h, v)) / (2 * h), atol=atol)
    np.testing.assert_allclose(info["dpdv"], (point_of(u, v + h) - point_of(u, v - h)) / (2 * h), atol=atol)
    assert (np.einsum("ij,ij->i", np.cross(info["dpdu"], info["dpdv"]), n) > 0).all()


RNG = np.random.default_rng(9)
U, V = RNG.uniform(0.05, 0.95, 100), RNG.uniform(0.05, 0.95, 100)


def around(u):
    return 2 * np.pi * (u - 0.5)


def test_cylinder_side_and_caps():
    sc = shape_scene("cylinder")
    side = lambda u, v: np.stack([np.sin(around(u)), 2 * v - 1, np.cos(around(u))], -1)  # noqa: E731
    side_n = lambda u, v: np.stack([np.sin(around(u)), 0 * u, np.cos(around(u))], -1)  # noqa: E731
    check_parameterisation(sc, side, side_n, U, V)
    uc, vc = U * 0.5 + 0.25, V * 0.5 + 0.25    # inside the unit disc
    top = lambda u, v: np.stack([2 * u - 1, 1 + 0 * u, 1 - 2 * v], -1)  # noqa: E731
    bottom = lambda u, v: np.stack([2 * u - 1, -1 + 0 * u, 2 * v - 1], -1)  # noqa: E731
    check_parameterisation(sc, top, lambda u, v: np.tile([0, 1.0, 0], (len(u), 1)), uc, vc)
    check_parameterisation(sc, bottom, lambda u, v: np.tile([0, -1.0, 0], (len(u), 1)), uc, vc)


def test_cone_side_and_base():
    sc = shape_scene("cone")
    side = lambda u, v: np.stack([(1 - v) * np.sin(around(u)), 2 * v - 1, (1 - v) * np.cos(around(u))], -1)  # noqa: E731
    side_n = lambda u, v: (lambda n: n / np.linalg.norm(n, axis=-1, keepdims=True))(  # noqa: E731
        np.stack([2 * np.sin(around(u)), 0.5 + 0 * u, 2 * np.cos(around(u))], -1))
    check_parameterisation(sc, side, side_n, U, V * 0.9)
    uc, vc = U * 0.5 + 0.25, V * 0.5 + 0.25
    bottom = lambda u, v: np.stack([2 * u - 1, -1 + 0 * u, 2 * v - 1], -1)  # noqa: E731
    check_parameterisation(sc, bottom, lambda u, v: np.tile([0, -1.0, 0], (len(u), 1)), uc, vc)


def test_torus():
    r = 0.3
    sc = shape_scene("torus", shape_params("torus", tube_radius=r))

    def point(u, v):
        phi, theta = around(u), around(v)
        w = 1 + r * np.cos(theta)
        return np.stack([w * np.sin(phi), r * np.sin(theta), w * np.cos(phi)], -1)

    def normal(u, v):
        phi, theta = around(u), around(v)
        return np.stack([np.cos(theta) * np.sin(phi), np.sin(theta), np.cos(theta) * np.cos(phi)], -1)

    # outer half of the tube (v in [0.25, 0.75]), where a ray from outside reaches it first
    check_parameterisation(sc, point, normal, U, 0.3 + 0.4 * V)


@pytest.mark.parametrize("kind,size", [("disc", 0.5), ("rectangle", 1.0), ("plane", 4.0)])
def test_flat_shapes_planar_uv(kind, size):
    uc, vc = U * size / 2 + (0.5 - size / 4), V * size / 2 + (0.5 - size / 4)
    if kind == "plane":      # the plane: u = x, v = -z, unscaled
        point = lambda u, v: np.stack([u, 0 * u, -v], -1)  # noqa: E731
    else:
        point = lambda u, v: np.stack([2 * u - 1, 0 * u, 1 - 2 * v], -1)  # noqa: E731
    check_parameterisation(shape_scene(kind), point, lambda u, v: np.tile([0, 1.0, 0], (len(u), 1)), uc, vc)


def test_quadric_derivatives_are_tangent_and_follow_the_projection():
    """A sphere as a quadric (x^2 + y^2 + z^2 = 1 in [-1, 1]^3), seen from +z: the z-facing
    projection u = (x + 1) / 2, v = (y + 1) / 2; dp/du, dp/dv lie in the tangent plane."""
    sc = shape_scene("quadric", quadric_params((1, 1, 1, 0, 0, 0, 0, 0, 0, -1)))
    x, y = RNG.uniform(-0.5, 0.5, 100), RNG.uniform(-0.5, 0.5, 100)
    z = np.sqrt(1 - x * x - y * y)
    target = np.stack([x, y, z], -1)
    info = sc.surface_info(target + np.array([0, 0, 3.0]), np.tile([0, 0, -1.0], (100, 1)))
    np.testing.assert_allclose(info["uv"], np.stack([(x + 1) / 2, (y + 1) / 2], -1), atol=1e-6)
    np.testing.assert_allclose(np.einsum("ij,ij->i", info["dpdu"], target), 0, atol=1e-6)
    np.testing.assert_allclose(np.einsum("ij,ij->i", info["dpdv"], target), 0, atol=1e-6)
    np.testing.assert_allclose(info["dpdu"][:, 0], 2, atol=1e-9)   # x = 2u - 1
    np.testing.assert_allclose(info["dpdv"][:, 1], 2, atol=1e-9)


def test_a_csg_hit_carries_its_leafs_parameterisation_and_material():
    """Box [-1, 1] x [-1, 1] x [-2, 1] minus the unit sphere scaled 1.2: looking down -z
    through the front face's hole we see the sphere's far inside; uv is the sphere's
    latitude/longitude at the leaf-frame point, the material the sphere's (1), and front is
    True: the result's outward normal there points into the hole, towards the camera.
    dp/du follows the scale."""
    s = _core.Scene()
    box = np.diag([2.0, 2.0, 3.0, 1.0]); box[:3, 3] = (-1, -1, -2)
    sph = np.diag([1.2, 1.2, 1.2, 1.0])
    op, kind = _core.CsgOp, _core.ShapeKind
    s.add_csg(np.array([[op.leaf, 0, 0], [op.leaf, 1, 0], [op.difference, 0, 1]], np.int32), 2,
              np.array([kind.box, kind.sphere], np.int32),
              np.stack([box[:3], sph[:3]]), np.array([0, 1], np.int32), np.zeros((2, 1)), [None, None],
              np.eye(4)[None, :3])
    s.set_materials([GREY, GREY])
    info = s.surface_info(np.array([[0.1, 0.2, 5.0]]), np.array([[0, 0, -1.0]]))
    z = -np.sqrt(1.44 - 0.05)
    np.testing.assert_allclose(info["p"][0], [0.1, 0.2, z], atol=1e-6)
    assert info["material"][0] == 1 and info["front"][0]
    leaf = np.array([0.1, 0.2, z]) / 1.2
    np.testing.assert_allclose(info["uv"][0], [0.5 + np.arctan2(leaf[0], leaf[2]) / (2 * np.pi),
                                               np.arccos(-leaf[1]) / np.pi], atol=1e-6)
    np.testing.assert_allclose(info["p_obj"][0], leaf, atol=1e-6)
    np.testing.assert_allclose(info["dpdu"][0], 1.2 * 2 * np.pi * np.array([leaf[2], 0, -leaf[0]]), atol=1e-5)
