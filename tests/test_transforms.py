"""The DAG's transforms, driven through real Lua scripts and `raytracer.api.load`: the
flattened instances (FlatScene) must carry the world matrices the classic semantics give
(gr-api.md section 1), built here independently with numpy."""
from __future__ import annotations

import math

import numpy as np
import pytest
from matrices import R, S, T

from raytracer import _core

SPHERE, BOX = _core.ShapeKind.sphere, _core.ShapeKind.box
RENDER = "gr.render({root}, 'x.png', 4, 4, {{0, 0, 0}}, {{0, 0, -1}}, {{0, 1, 0}}, 50, {{0, 0, 0}}, {{}})"


def m34(m):
    return np.asarray(m, dtype=np.float64)[:3]


@pytest.fixture
def flat(write, load):
    """flat(lua_body, root='root', index=0) -> FlatScene of the index-th render."""
    def _flat(body, root="root", index=0, name="scene.lua"):
        path = write(name, body + "\n" + RENDER.format(root=root) + "\n")
        jobs = load(path)
        return jobs[index].flat
    return _flat


def assert_same_set(actual, expected, atol=1e-12):
    """The two stacks of 3x4 matrices are equal up to order."""
    actual = np.asarray(actual).reshape(-1, 12)
    expected = np.array([m34(e) for e in expected]).reshape(-1, 12)
    assert len(actual) == len(expected), f"{len(actual)} instances, expected {len(expected)}"
    a = actual[np.lexsort(np.round(actual, 9).T[::-1])]
    e = expected[np.lexsort(np.round(expected, 9).T[::-1])]
    np.testing.assert_allclose(a, e, atol=atol)


# -- the order of calls ------------------------------------------------------------------------
def test_translate_then_rotate_is_rotate_after_translate(flat):
    f = flat("""
        root = gr.node('root')
        a = gr.sphere('a')
        root:add_child(a)
        a:translate(0, 0, -10)
        a:rotate('Y', 60)
    """)
    assert list(f.shape_kinds) == [SPHERE]
    expected = R("y", 60) @ T(0, 0, -10)
    np.testing.assert_allclose(f.shape_matrices[0], m34(expected), atol=1e-12)
    # by hand: the centre (0,0,-10) rotated 60 degrees about +y goes to (-10 sin 60, 0, -10 cos 60)
    centre = f.shape_matrices[0] @ np.array([0, 0, 0, 1.0])
    np.testing.assert_allclose(centre, [-10 * math.sin(math.pi / 3), 0, -5], atol=1e-12)
    assert not np.allclose(f.shape_matrices[0], m34(T(0, 0, -10) @ R("y", 60)))


def test_long_chain_pre_multiplies(flat):
    f = flat("""
        root = gr.node('root')
        a = gr.cube('a')
        root:add_child(a)
        a:scale(2, 3, 4)
        a:rotate('x', 30)
        a:translate(1, 2, 3)
        a:rotate('z', -45)
        a:scale(1, 0.5, 1)
    """)
    expected = S(1, 0.5, 1) @ R("z", -45) @ T(1, 2, 3) @ R("x", 30) @ S(2, 3, 4)
    assert list(f.shape_kinds) == [BOX]
    np.testing.assert_allclose(f.shape_matrices[0], m34(expected), atol=1e-12)


@pytest.mark.parametrize("axis,v,image", [
    ("x", (0, 1, 0), (0, 0, 1)),   # right-handed: y -> z about x
    ("y", (0, 0, 1), (1, 0, 0)),   # z -> x about y
    ("z", (1, 0, 0), (0, 1, 0)),   # x -> y about z
])
def test_rotation_is_right_handed(flat, axis, v, image):
    f = flat(f"root = gr.node('root'); s = gr.sphere('s'); root:add_child(s); s:rotate('{axis}', 90)")
    np.testing.assert_allclose(f.shape_matrices[0][:, :3] @ np.array(v, float), image, atol=1e-12)


def test_upper_case_axes(flat):
    lower = flat("root = gr.node('root'); s = gr.sphere('s'); root:add_child(s); "
                 "s:rotate('x', 10); s:rotate('y', 20); s:rotate('z', 30)")
    upper = flat("root = gr.node('root'); s = gr.sphere('s'); root:add_child(s); "
                 "s:rotate('X', 10); s:rotate('Y', 20); s:rotate('Z', 30)", name="upper.lua")
    expected = R("z", 30) @ R("y", 20) @ R("x", 10)
    np.testing.assert_allclose(lower.shape_matrices[0], m34(expected), atol=1e-12)
    np.testing.assert_allclose(upper.shape_matrices[0], m34(expected), atol=1e-12)


def test_parent_world_times_child(flat):
    f = flat("""
        root = gr.node('root')
        root:rotate('x', -20)
        arm = gr.node('arm')
        arm:translate(0, 5, 0)
        arm:rotate('z', 90)
        root:add_child(arm)
        hand = gr.sphere('hand')
        hand:scale(0.5, 2, 0.5)
        hand:translate(3, 0, 0)
        arm:add_child(hand)
    """)
    expected = R("x", -20) @ (R("z", 90) @ T(0, 5, 0)) @ (T(3, 0, 0) @ S(0.5, 2, 0.5))
    np.testing.assert_allclose(f.shape_matrices[0], m34(expected), atol=1e-12)


def test_transform_after_add_child_still_counts(flat):
    f = flat("""
        root = gr.node('root')
        s = gr.sphere('s')
        root:add_child(s)
        root:translate(0, 0, -7)
        s:scale(2, 2, 2)
    """)
    np.testing.assert_allclose(f.shape_matrices[0], m34(T(0, 0, -7) @ S(2, 2, 2)), atol=1e-12)


def test_each_render_sees_the_scene_as_it_stood(write, load):
    path = write("two.lua", """
        root = gr.node('root')
        s = gr.sphere('s')
        root:add_child(s)
        gr.render(root, 'a.png', 4, 4, {0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})
        s:translate(1, 0, 0)
        gr.render(root, 'b.png', 4, 4, {0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})
    """)
    a, b = load(path)
    assert (a.output, b.output) == ("a.png", "b.png")
    np.testing.assert_allclose(a.flat.shape_matrices[0], m34(np.eye(4)), atol=1e-12)
    np.testing.assert_allclose(b.flat.shape_matrices[0], m34(T(1, 0, 0)), atol=1e-12)


# -- joints ------------------------------------------------------------------------------------
def test_joint_poses_children_at_initial_angles(flat):
    f = flat("""
        root = gr.node('root')
        root:translate(0, -1, 0)
        j = gr.joint('j', {-10, 30, 40}, {-90, 45, 90})
        j:translate(1, 2, 3)
        root:add_child(j)
        s = gr.sphere('s')
        s:translate(0, 1, 0)
        j:add_child(s)
    """)
    # children see parent_world * Ry(yinit) * Rx(xinit) * M
    expected = T(0, -1, 0) @ R("y", 45) @ R("x", 30) @ T(1, 2, 3) @ T(0, 1, 0)
    np.testing.assert_allclose(f.shape_matrices[0], m34(expected), atol=1e-12)


def test_joint_at_zero_is_a_plain_node(flat):
    f = flat("""
        root = gr.node('root')
        j = gr.joint('j', {-10, 0, 40}, {-90, 0, 90})
        j:rotate('z', 15)
        root:add_child(j)
        j:add_child(gr.cube('c'))
    """)
    np.testing.assert_allclose(f.shape_matrices[0], m34(R("z", 15)), atol=1e-12)


def test_nested_joints(flat):
    f = flat("""
        root = gr.node('root')
        shoulder = gr.joint('shoulder', {0, 90, 90}, {0, 0, 0})
        root:add_child(shoulder)
        elbow = gr.joint('elbow', {0, 0, 0}, {-30, -30, 30})
        elbow:translate(0, 2, 0)
        shoulder:add_child(elbow)
        elbow:add_child(gr.sphere('hand'))
    """)
    expected = R("x", 90) @ (R("y", -30) @ T(0, 2, 0))
    np.testing.assert_allclose(f.shape_matrices[0], m34(expected), atol=1e-12)
    # by hand: the hand's centre is the elbow's translation, rotated 90 about x: (0, 0, 2)
    np.testing.assert_allclose(f.shape_matrices[0][:, 3], [0, 0, 2], atol=1e-12)


# -- instancing --------------------------------------------------------------------------------
def test_one_node_under_three_parents_is_three_instances(flat):
    f = flat("""
        root = gr.node('root')
        s = gr.sphere('shared')
        s:scale(0.5, 0.5, 0.5)
        for i = 1, 3 do
          local p = gr.node('p' .. i)
          p:translate(i, 0, 0)
          p:add_child(s)
          root:add_child(p)
        end
    """)
    assert len(f.shape_kinds) == 3
    assert_same_set(f.shape_matrices, [T(i, 0, 0) @ S(0.5, 0.5, 0.5) for i in (1, 2, 3)])


def test_one_instance_per_path(flat):
    f = flat("""
        root = gr.node('root')
        pair = gr.node('pair')
        a = gr.sphere('a'); a:translate(1, 0, 0); pair:add_child(a)
        b = gr.cube('b'); b:translate(0, 1, 0); pair:add_child(b)
        left = gr.node('left'); left:translate(-10, 0, 0); left:add_child(pair)
        right = gr.node('right'); right:rotate('y', 90); right:add_child(pair)
        root:add_child(left)
        root:add_child(right)
        root:add_child(pair)
        right:add_child(a)
    """)
    # pair is reached by 3 paths (2 shapes each); a is also directly under right
    parents = [T(-10, 0, 0), R("y", 90), np.eye(4)]
    spheres = [P @ T(1, 0, 0) for P in parents] + [R("y", 90) @ T(1, 0, 0)]
    boxes = [P @ T(0, 1, 0) for P in parents]
    kinds = np.asarray(f.shape_kinds)
    assert sorted(kinds.tolist()) == [SPHERE] * 4 + [BOX] * 3
    assert_same_set(f.shape_matrices[kinds == SPHERE], spheres)
    assert_same_set(f.shape_matrices[kinds == BOX], boxes)


def test_mesh_instances_share_one_mesh(flat, write):
    write("tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    f = flat("""
        root = gr.node('root')
        m = gr.mesh('m', 'tri.obj')
        other = gr.mesh('again', './tri.obj')   -- the same file, named twice
        other:translate(0, 0, 5)
        root:add_child(other)
        for i = 1, 3 do
          local p = gr.node('p' .. i)
          p:rotate('z', 90 * i)
          p:add_child(m)
          root:add_child(p)
        end
    """)
    assert len(f.shape_kinds) == 0
    meshes = {id(g.mesh) for g in f.mesh_groups}
    assert len(meshes) == 1, "one OBJ file must be loaded once"
    mats = np.concatenate([g.matrices for g in f.mesh_groups])
    assert_same_set(mats, [T(0, 0, 5)] + [R("z", 90 * i) for i in (1, 2, 3)])
    assert f.mesh_groups[0].mesh.triangle_count == 1


# -- nh primitives -----------------------------------------------------------------------------
def test_nh_box_keeps_its_own_transforms(flat):
    f = flat("""
        root = gr.node('root')
        root:translate(0, 0, -20)
        b = gr.nh_box('p1', {1, 2, 3}, 2)
        b:scale(0.8, 4, 0.8)
        root:add_child(b)
    """)
    expected = T(0, 0, -20) @ S(0.8, 4, 0.8) @ T(1, 2, 3) @ S(2, 2, 2)
    np.testing.assert_allclose(f.shape_matrices[0], m34(expected), atol=1e-12)
    # by hand: the corners (1,2,3) and (3,4,5), scaled, then moved back 20
    lo = f.shape_matrices[0] @ np.array([0, 0, 0, 1.0])
    hi = f.shape_matrices[0] @ np.array([1, 1, 1, 1.0])
    np.testing.assert_allclose(lo, [0.8, 8, 3 * 0.8 - 20], atol=1e-12)
    np.testing.assert_allclose(hi, [2.4, 16, 5 * 0.8 - 20], atol=1e-12)


def test_nh_sphere_keeps_its_own_transforms(flat):
    f = flat("""
        root = gr.node('root')
        s = gr.nh_sphere('s', {0, 0, -4}, 3)
        s:rotate('y', 90)
        s:translate(1, 1, 1)
        root:add_child(s)
    """)
    expected = T(1, 1, 1) @ R("y", 90) @ T(0, 0, -4) @ S(3, 3, 3)
    np.testing.assert_allclose(f.shape_matrices[0], m34(expected), atol=1e-12)
    # by hand: centre (0,0,-4) rotated 90 about y is (-4, 0, 0); plus (1,1,1)
    np.testing.assert_allclose(f.shape_matrices[0][:, 3], [-3, 1, 1], atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(f.shape_matrices[0][:, :3], axis=0), [3, 3, 3])


def test_geometry_children_and_materials(flat):
    """A geometry node can be a parent too (classic scenes hang parts off a body)."""
    f = flat("""
        root = gr.node('root')
        red = gr.material({1, 0, 0}, {0, 0, 0}, 10)
        body = gr.sphere('body')
        body:scale(2, 1, 1)
        body:set_material(red)
        root:add_child(body)
        head = gr.cube('head')
        head:translate(1, 0, 0)
        body:add_child(head)
    """)
    kinds = np.asarray(f.shape_kinds)
    assert sorted(kinds.tolist()) == [SPHERE, BOX]
    np.testing.assert_allclose(f.shape_matrices[kinds == SPHERE][0], m34(S(2, 1, 1)))
    np.testing.assert_allclose(f.shape_matrices[kinds == BOX][0], m34(S(2, 1, 1) @ T(1, 0, 0)))
    mats = f.materials
    body_mat = mats[int(np.asarray(f.shape_materials)[kinds == SPHERE][0])]
    assert tuple(body_mat.kd) == (1, 0, 0) and body_mat.shininess == 10


def test_classic_script_idioms(flat):
    """table.unpack, the 5.1 global unpack, trailing commas, '..' names, and a loop making
    hundreds of nodes (names need not be unique)."""
    f = flat("""
        root = gr.node('root')
        local offset = {1, 2, 3,}
        local grey = gr.material({0.5, 0.5, 0.5,}, {0, 0, 0,}, 1)
        for i = 0, 399 do
          local s = gr.nh_sphere('ball' .. (i % 7), {i, 0, 0,}, 0.25)
          s:translate(table.unpack(offset))
          s:scale(unpack({1, 2, 1}))
          s:set_material(grey)
          root:add_child(s)
        end
    """)
    assert len(f.shape_kinds) == 400
    expected = [S(1, 2, 1) @ T(1, 2, 3) @ T(i, 0, 0) @ S(0.25, 0.25, 0.25) for i in range(400)]
    assert_same_set(f.shape_matrices, expected)
    assert len(set(np.asarray(f.shape_materials).tolist())) == 1
