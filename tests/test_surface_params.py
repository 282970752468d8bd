"""Texture coordinates and their derivatives at hits (Scene.surface_info): the inputs of
textures and bump maps. Expected values are closed forms written out here, and dp/du,
dp/dv are checked against finite differences of the closed-form parameterisation."""
from __future__ import annotations

import numpy as np
import pytest

from raytracer import _core

GREY = [0.5] * 3 + [0] * 3 + [1] + [0] * 3


def scene_of(kind: int, matrix=None) -> "_core.Scene":
    s = _core.Scene()
    m = np.eye(4)[:3] if matrix is None else np.asarray(matrix, float)[:3]
    s.add_shapes(np.array([kind], np.int32), m[None], np.array([0], np.int32))
    s.set_materials(np.array([GREY]))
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
    info = scene_of(0).surface_info(origins, target - origins)
    np.testing.assert_allclose(info["p"], target, atol=1e-6)
    np.testing.assert_allclose(info["uv"][:, 0], u, atol=1e-6)
    np.testing.assert_allclose(info["uv"][:, 1], v, atol=1e-6)
    h = 1e-6
    np.testing.assert_allclose(info["dpdu"], (sphere_point(u + h, v) - sphere_point(u - h, v)) / (2 * h), atol=1e-4)
    np.testing.assert_allclose(info["dpdv"], (sphere_point(u, v + h) - sphere_point(u, v - h)) / (2 * h), atol=1e-4)
    assert info["front"].all()


def test_a_ray_from_inside_is_not_front_facing_and_its_normal_faces_it():
    info = scene_of(0).surface_info(np.array([[0.3, 0.2, 0.0]]), np.array([[0.0, 0.0, -1.0]]))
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
    info = scene_of(1).surface_info(np.array([o], float), np.array([d], float))
    np.testing.assert_allclose(info["uv"][0], [0.7, 0.6], atol=1e-9)
    np.testing.assert_allclose(info["dpdu"][0], dpdu, atol=1e-12)
    np.testing.assert_allclose(info["dpdv"][0], dpdv, atol=1e-12)
    # Seen from outside the face, dpdu x dpdv points out of the box: the image is not mirrored.
    assert np.dot(np.cross(dpdu, dpdv), -np.array(d, float)) > 0


def test_derivatives_follow_the_world_transform():
    m = np.diag([2.0, 3.0, 1.0, 1.0])
    m[:3, 3] = (1, 0, 0)
    info = scene_of(1, m).surface_info(np.array([[2.4, 1.8, 5.0]]), np.array([[0, 0, -1.0]]))
    np.testing.assert_allclose(info["uv"][0], [0.7, 0.6], atol=1e-9)
    np.testing.assert_allclose(info["dpdu"][0], [2, 0, 0], atol=1e-12)
    np.testing.assert_allclose(info["dpdv"][0], [0, 3, 0], atol=1e-12)
    np.testing.assert_allclose(info["p_obj"][0], [0.7, 0.6, 1.0], atol=1e-9)


def test_mesh_uv_interpolates_vt_and_derivatives_solve_the_triangle():
    mesh = _core.Mesh.parse("v 0 0 0\nv 2 0 0\nv 0 4 0\nvt 0.1 0.2\nvt 0.9 0.2\nvt 0.1 1.0\nf 1/1 2/2 3/3\n")
    s = _core.Scene()
    s.add_mesh_instances(mesh, np.eye(4)[None, :3], np.array([0], np.int32))
    s.set_materials(np.array([GREY]))
    info = s.surface_info(np.array([[0.5, 1.0, 3.0]]), np.array([[0, 0, -1.0]]))
    # Barycentrics of (0.5, 1): b1 = 0.25, b2 = 0.25.
    np.testing.assert_allclose(info["uv"][0], [0.1 + 0.8 * 0.25, 0.2 + 0.8 * 0.25], atol=1e-6)
    np.testing.assert_allclose(info["dpdu"][0], [2 / 0.8, 0, 0], atol=1e-5)
    np.testing.assert_allclose(info["dpdv"][0], [0, 4 / 0.8, 0], atol=1e-5)


def test_misses_report_no_surface():
    info = scene_of(0).surface_info(np.array([[0, 5, 5.0]]), np.array([[0, 0, -1.0]]))
    assert info["t"][0] == np.inf and info["material"][0] == -1 and not info["front"][0]
