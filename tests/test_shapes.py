"""Ray-shape intersection through the core (`_core.Scene.intersect`), checked against
closed-form answers computed here in numpy: unit sphere, unit cube, triangle meshes,
nh-placed primitives, and all of them under rotation and non-uniform scale."""
from __future__ import annotations

import numpy as np
import pytest
from matrices import R, S, T
from shading_helpers import quadric_params, shape_params

from raytracer import _core

SPHERE, BOX = _core.ShapeKind.sphere, _core.ShapeKind.box
RNG_SEED = 488


# -- independent numpy geometry ---------------------------------------------------------------
def unit(v):
    v = np.asarray(v, dtype=np.float64)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def sphere_t(o, d):
    """Nearest t > 0 of o + t d on the unit sphere (d any length), inf on a miss."""
    a = np.einsum("ij,ij->i", d, d)
    b = np.einsum("ij,ij->i", o, d)
    c = np.einsum("ij,ij->i", o, o) - 1.0
    disc = b * b - a * c
    ok = disc >= 0
    sq = np.sqrt(np.where(ok, disc, 0))
    t0, t1 = (-b - sq) / a, (-b + sq) / a
    t = np.where(t0 > 1e-9, t0, np.where(t1 > 1e-9, t1, np.inf))
    return np.where(ok, t, np.inf)


def box_t(o, d):
    """Slab test against [0,1]^3: (t, outward object normal), t = inf on a miss."""
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / d
        t0, t1 = (0.0 - o) * inv, (1.0 - o) * inv
    lo, hi = np.minimum(t0, t1), np.maximum(t0, t1)
    t_in, t_out = lo.max(axis=1), hi.min(axis=1)
    ax_in, ax_out = lo.argmax(axis=1), hi.argmin(axis=1)
    hit = t_in <= t_out
    use_in = t_in > 1e-9
    t = np.where(hit & use_in, t_in, np.where(hit & (t_out > 1e-9), t_out, np.inf))
    ax = np.where(use_in, ax_in, ax_out)
    n = np.zeros_like(o)
    rows = np.arange(len(o))
    # outward: the low face (-1) if the crossing is where the coordinate is 0, else +1
    p = o + d * np.where(np.isfinite(t), t, 0)[:, None]
    n[rows, ax] = np.where(p[rows, ax] < 0.5, -1.0, 1.0)
    return t, n


def facing(n, d):
    """Flip normals to face against the ray direction."""
    s = np.sign(np.einsum("ij,ij->i", n, d))
    return n * np.where(s > 0, -1.0, 1.0)[:, None]


def to_object(M, o, d):
    Minv = np.linalg.inv(M)
    return (o @ Minv[:3, :3].T + Minv[:3, 3]), d @ Minv[:3, :3].T


def world_normal(M, n_obj):
    """The inverse-transpose rule."""
    return unit(n_obj @ np.linalg.inv(M)[:3, :3])


def random_rays_at(centre, radius, n, rng, spread=1.0):
    """Rays from a shell of radius `radius` around `centre`, aimed at points within
    `spread` of the centre; directions unit length."""
    o = centre + unit(rng.normal(size=(n, 3))) * radius
    target = centre + rng.uniform(-spread, spread, size=(n, 3))
    return o, unit(target - o)


def assert_hits(t, nrm, mat, t_exp, n_exp, mat_exp, rtol=1e-5, atol=1e-5, ntol=1e-5):
    """Rays go to Embree in float32, so a few parts in 1e6 is the precision to expect."""
    t_exp = np.asarray(t_exp, dtype=np.float64)
    hit = np.isfinite(t_exp)
    np.testing.assert_array_equal(np.isfinite(t), hit, err_msg="hit/miss disagrees")
    np.testing.assert_allclose(t[hit], t_exp[hit], rtol=rtol, atol=atol)
    np.testing.assert_allclose(nrm[hit], np.asarray(n_exp)[hit], atol=ntol)
    np.testing.assert_array_equal(mat[hit], np.broadcast_to(mat_exp, t.shape)[hit])
    assert (mat[~hit] == -1).all()
    assert (nrm[~hit] == 0).all()


# -- the unit sphere ----------------------------------------------------------------------------
class TestSphere:
    def test_axis_rays_by_hand(self, make_scene):
        sc = make_scene([(SPHERE, np.eye(4))])
        o = np.array([[0, 0, 5], [0, 0, -5], [3, 0, 0], [0, -2, 0], [0.6, 0, 5]], float)
        d = np.array([[0, 0, -1], [0, 0, 1], [-1, 0, 0], [0, 1, 0], [0, 0, -1]], float)
        t, n, m = sc.intersect(o, d)
        # the last one: x = 0.6 meets the sphere at z = 0.8, so t = 5 - 0.8
        np.testing.assert_allclose(t, [4, 4, 2, 1, 4.2], rtol=1e-6)
        np.testing.assert_allclose(n, [[0, 0, 1], [0, 0, -1], [1, 0, 0], [0, -1, 0], [0.6, 0, 0.8]], atol=1e-6)
        assert (m == 0).all()

    def test_random_rays_from_outside(self, make_scene):
        rng = np.random.default_rng(RNG_SEED)
        o, d = random_rays_at(np.zeros(3), 4.0, 2000, rng, spread=1.3)
        b = np.einsum("ij,ij->i", o, d)
        miss_dist2 = np.einsum("ij,ij->i", o, o) - b * b   # squared distance of the line from 0
        keep = np.abs(miss_dist2 - 1.0) > 1e-4              # no near-tangent rays here
        o, d = o[keep], d[keep]
        t_exp = sphere_t(o, d)
        assert 0.3 < np.isfinite(t_exp).mean() < 0.9      # both hits and misses are exercised
        p = o + d * np.where(np.isfinite(t_exp), t_exp, 0)[:, None]
        sc = make_scene([(SPHERE, np.eye(4))])
        t, n, m = sc.intersect(o, d)
        assert_hits(t, n, m, t_exp, p, 0)            # outside: the outward normal faces the ray

    def test_from_inside(self, make_scene):
        rng = np.random.default_rng(1)
        d = unit(rng.normal(size=(500, 3)))
        sc = make_scene([(SPHERE, np.eye(4))])
        t, n, m = sc.intersect(np.zeros((500, 3)), d)
        # from the centre every ray leaves at t = 1; the normal facing the ray points inward
        assert_hits(t, n, m, np.ones(500), -d, 0)
        # from off-centre points inside
        o = rng.uniform(-0.5, 0.5, size=(500, 3))
        t_exp = sphere_t(o, d)
        p = o + d * t_exp[:, None]
        t, n, m = sc.intersect(o, d)
        assert_hits(t, n, m, t_exp, -p, 0)

    def test_misses(self, make_scene):
        sc = make_scene([(SPHERE, np.eye(4))])
        o = np.array([[0, 1.001, 5], [0, 0, 5], [2, 2, 2], [0, 0, 1.5]], float)
        d = np.array([[0, 0, -1], [0, 0, 1], [1, 0, 0], [0, 1, 0]], float)   # past, away, away, beside
        t, n, m = sc.intersect(o, d)
        assert np.isinf(t).all() and (m == -1).all() and (n == 0).all()

    def test_grazing(self, make_scene):
        sc = make_scene([(SPHERE, np.eye(4))])
        eps = np.array([1e-3, 1e-4, 1e-5])
        o_in = np.stack([1 - eps, np.zeros(3), np.full(3, 5.0)], axis=1)
        o_out = np.stack([1 + eps, np.zeros(3), np.full(3, 5.0)], axis=1)
        d = np.tile([0.0, 0.0, -1.0], (3, 1))
        t, n, _ = sc.intersect(o_in, d)
        z = np.sqrt(1 - (1 - eps) ** 2)
        np.testing.assert_allclose(t, 5 - z, rtol=1e-6)
        np.testing.assert_allclose(n, np.stack([1 - eps, np.zeros(3), z], axis=1), atol=1e-5)
        t, _, _ = sc.intersect(o_out, d)
        assert np.isinf(t).all()

    def test_non_uniform_scale_and_rotation(self, make_scene):
        M = T(1, -2, 3) @ R("y", 30) @ R("x", 40) @ S(2.0, 0.5, 1.5)
        rng = np.random.default_rng(7)
        o, d = random_rays_at(np.array([1.0, -2, 3]), 8.0, 2000, rng, spread=2.0)
        oo, do = to_object(M, o, d)
        t_exp = sphere_t(oo, do)          # d is unit in the world, so object t is world t
        disc_ok = np.ones(len(o), bool)
        # leave out near-tangent rays, whose hit/miss is a coin toss in any precision
        a = np.einsum("ij,ij->i", do, do)
        b = np.einsum("ij,ij->i", oo, do)
        c = np.einsum("ij,ij->i", oo, oo) - 1
        disc_ok = np.abs(b * b - a * c) > 1e-4 * a
        o, d, oo, do, t_exp = o[disc_ok], d[disc_ok], oo[disc_ok], do[disc_ok], t_exp[disc_ok]
        hit = np.isfinite(t_exp)
        assert 0.3 < hit.mean() < 0.95
        p_obj = oo + do * np.where(hit, t_exp, 0)[:, None]
        n_exp = facing(world_normal(M, p_obj), d)
        sc = make_scene([(SPHERE, M)])
        t, n, m = sc.intersect(o, d)
        assert_hits(t, n, m, t_exp, n_exp, 0)
        # the hit point is on the ellipsoid, and the normal is perpendicular to its tangents
        p = o[hit] + d[hit] * t[hit, None]
        q = p @ np.linalg.inv(M)[:3, :3].T + np.linalg.inv(M)[:3, 3]
        np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-6)
        tan1 = np.cross(p_obj[hit], [0.3, 0.5, 0.7]) @ M[:3, :3].T
        np.testing.assert_allclose(np.einsum("ij,ij->i", tan1, n[hit]), 0.0, atol=1e-5)

    def test_nh_sphere_placed(self, write, load):
        from raytracer.driver import build_core_scene

        scene = write("s.lua", """
            local r = gr.node('root')
            local s = gr.nh_sphere('s', {1, 2, -3}, 0.5)
            r:add_child(s)
            gr.render(r, 'x.png', 4, 4, {0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})
        """)
        core_scene = build_core_scene(load(scene)[0])
        core_scene.commit()
        c = np.array([1.0, 2, -3])
        rng = np.random.default_rng(3)
        o, d = random_rays_at(c, 3.0, 1000, rng, spread=0.6)
        oc = o - c
        b = np.einsum("ij,ij->i", oc, d)
        dist2 = np.einsum("ij,ij->i", oc, oc) - b * b
        keep = np.abs(dist2 - 0.25) > 1e-4
        o, d, oc, b, dist2 = o[keep], d[keep], oc[keep], b[keep], dist2[keep]
        t_exp = np.where(dist2 <= 0.25, -b - np.sqrt(np.maximum(0.25 - dist2, 0)), np.inf)
        p = o + d * np.where(np.isfinite(t_exp), t_exp, 0)[:, None]
        t, n, m = core_scene.intersect(o, d)
        assert_hits(t, n, m, t_exp, (p - c) / 0.5, 0)

    def test_radius_10000_ground_sphere(self, make_scene):
        """A huge sphere as a floor (top at y = 0), seen from just above: needs the
        quadratic in double precision (in float, |o - c|^2 - R^2 loses every digit)."""
        R_ = 10000.0
        c = np.array([0.0, -R_, 0.0])
        M = T(*c) @ S(R_, R_, R_)
        rng = np.random.default_rng(11)
        n_rays = 1000
        o = np.column_stack([rng.uniform(-3, 3, n_rays), rng.uniform(0.5, 3, n_rays), rng.uniform(-3, 3, n_rays)])
        target = np.column_stack([rng.uniform(-20, 20, n_rays), np.zeros(n_rays), rng.uniform(-60, -1, n_rays)])
        d = unit(target - o)
        # float64 reference with the cancellation-free form: |oc|^2 - R^2 = (|oc| - R)(|oc| + R)
        oc = o - c
        L = np.linalg.norm(oc, axis=1)
        b = np.einsum("ij,ij->i", oc, d)
        cc = (L - R_) * (L + R_)
        disc = b * b - cc
        # the shallowest rays pass over the curved horizon; leave out the near-tangent ones
        keep = np.abs(disc) > 1.0
        o, d, b, cc, disc = o[keep], d[keep], b[keep], cc[keep], disc[keep]
        t_exp = np.where(disc > 0, cc / (-b + np.sqrt(np.abs(disc))), np.inf)  # near root, stable form
        assert np.isfinite(t_exp).mean() > 0.9
        hit = np.isfinite(t_exp)
        n_exp = (o + d * np.where(hit, t_exp, 0)[:, None] - c) / R_
        sc = make_scene([(SPHERE, M)])
        t, n, m = sc.intersect(o, d)
        assert_hits(t, n, m, t_exp, n_exp, 0, rtol=1e-5, atol=1e-5, ntol=1e-6)
        p = o[hit] + d[hit] * t[hit, None]
        np.testing.assert_allclose(np.linalg.norm(p - c, axis=1) - R_, 0.0, atol=2e-4)


# -- the unit cube ------------------------------------------------------------------------------
FACES = [  # (origin outside the face, direction in, expected t, outward normal)
    ((-2.0, 0.3, 0.6), (1, 0, 0), 2.0, (-1, 0, 0)),
    ((3.0, 0.3, 0.6), (-1, 0, 0), 2.0, (1, 0, 0)),
    ((0.4, -1.5, 0.7), (0, 1, 0), 1.5, (0, -1, 0)),
    ((0.4, 2.5, 0.7), (0, -1, 0), 1.5, (0, 1, 0)),
    ((0.2, 0.9, -4.0), (0, 0, 1), 4.0, (0, 0, -1)),
    ((0.2, 0.9, 5.0), (0, 0, -1), 4.0, (0, 0, 1)),
]


class TestBox:
    @pytest.mark.parametrize("o,d,t_exp,n_exp", FACES, ids=["-x", "+x", "-y", "+y", "-z", "+z"])
    def test_each_face(self, make_scene, o, d, t_exp, n_exp):
        sc = make_scene([(BOX, np.eye(4))])
        t, n, m = sc.intersect(np.array([o], float), np.array([d], float))
        assert t[0] == pytest.approx(t_exp, rel=1e-7)
        np.testing.assert_allclose(n[0], n_exp, atol=1e-7)
        assert m[0] == 0

    def test_oblique_random_rays(self, make_scene):
        rng = np.random.default_rng(5)
        o, d = random_rays_at(np.full(3, 0.5), 4.0, 2000, rng, spread=0.9)
        t_exp, n_obj = box_t(o, d)
        hit = np.isfinite(t_exp)
        # leave out rays passing within 1e-6 of an edge
        p = o + d * np.where(hit, t_exp, 0)[:, None]
        near_edge = (np.sort(np.minimum(np.abs(p), np.abs(p - 1)), axis=1)[:, 1] < 1e-6) & hit
        assert 0.3 < hit.mean() < 0.95
        keep = ~near_edge
        sc = make_scene([(BOX, np.eye(4))])
        t, n, m = sc.intersect(o[keep], d[keep])
        assert_hits(t, n, m, t_exp[keep], n_obj[keep], 0)

    def test_from_inside(self, make_scene):
        sc = make_scene([(BOX, np.eye(4))])
        o = np.array([[0.5, 0.5, 0.5], [0.25, 0.5, 0.5], [0.5, 0.1, 0.5], [0.5, 0.5, 0.9]])
        d = np.array([[1, 0, 0], [-1, 0, 0], [0, -1, 0], [0, 0, 1]], float)
        t, n, m = sc.intersect(o, d)
        np.testing.assert_allclose(t, [0.5, 0.25, 0.1, 0.1], rtol=1e-6)
        # the face's outward normal, flipped to face the ray, points back inside
        np.testing.assert_allclose(n, -d, atol=1e-7)

    def test_misses_and_grazing(self, make_scene):
        sc = make_scene([(BOX, np.eye(4))])
        o = np.array([[-1, 1.0001, 0.5], [-1, 0.5, 0.5], [2, 2, 2], [-1, 0.9999, 0.5]])
        d = np.array([[1, 0, 0], [-1, 0, 0], [0, 0, 1], [1, 0, 0]], float)
        t, n, m = sc.intersect(o, d)
        assert np.isinf(t[:3]).all() and (m[:3] == -1).all()
        # just under the top edge: enters through the x = 0 face
        assert t[3] == pytest.approx(1.0, rel=1e-7)
        np.testing.assert_allclose(n[3], [-1, 0, 0], atol=1e-7)

    def test_rotated_non_uniform_box(self, make_scene):
        M = T(-1, 0.5, 2) @ R("z", 25) @ R("y", -50) @ S(3.0, 0.4, 1.2)
        rng = np.random.default_rng(9)
        centre = (M @ np.array([0.5, 0.5, 0.5, 1]))[:3]
        o, d = random_rays_at(centre, 10.0, 2000, rng, spread=1.5)
        oo, do = to_object(M, o, d)
        t_exp, n_obj = box_t(oo, do)
        hit = np.isfinite(t_exp)
        assert 0.2 < hit.mean() < 0.95
        p = oo + do * np.where(hit, t_exp, 0)[:, None]
        near_edge = (np.sort(np.minimum(np.abs(p), np.abs(p - 1)), axis=1)[:, 1] < 1e-6) & hit
        keep = ~near_edge
        n_exp = facing(world_normal(M, n_obj), d)
        sc = make_scene([(BOX, M)])
        t, n, m = sc.intersect(o[keep], d[keep])
        assert_hits(t, n, m, t_exp[keep], n_exp[keep], 0)
        # the inverse-transpose normal is perpendicular to the (transformed) face edges
        h = np.isfinite(t)
        for ax in range(3):
            on_face = h & (np.abs(n_obj[keep][:, ax]) == 1)
            edges = np.delete(np.eye(3), ax, axis=0) @ M[:3, :3].T
            for e in edges:
                np.testing.assert_allclose(n[on_face] @ e, 0.0, atol=1e-6)

    def test_nh_box_placed(self, write, load):
        from raytracer.driver import build_core_scene

        scene = write("b.lua", """
            local r = gr.node('root')
            r:add_child(gr.nh_box('b', {-1, 2, 3}, 2))
            gr.render(r, 'x.png', 4, 4, {0, 0, 0}, {0, 0, -1}, {0, 1, 0}, 50, {0, 0, 0}, {})
        """)
        sc = build_core_scene(load(scene)[0])
        sc.commit()
        # corners (-1, 2, 3) and (1, 4, 5)
        o = np.array([[0, 3, 10], [0, 3, 0], [-5, 3.5, 4], [5, 3.5, 4], [0, 10, 4], [0, 3.5, 4]], float)
        d = np.array([[0, 0, -1], [0, 0, 1], [1, 0, 0], [-1, 0, 0], [0, -1, 0], [0, 1, 0]], float)
        t, n, m = sc.intersect(o, d)
        np.testing.assert_allclose(t, [5, 3, 4, 4, 6, 0.5], rtol=1e-7)
        np.testing.assert_allclose(n, [[0, 0, 1], [0, 0, -1], [-1, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0]],
                                   atol=1e-7)


# -- triangles ----------------------------------------------------------------------------------
TRI = np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 1.0, 0.5]])
TRI_OBJ = "v 0 0 0\nv 2 0 0\nv 0 1 0.5\nf 1 2 3\n"


def triangle_t(o, d, v):
    """Moller-Trumbore in float64: (t, inside)."""
    e1, e2 = v[1] - v[0], v[2] - v[0]
    pv = np.cross(d, e2)
    det = pv @ e1
    tv = o - v[0]
    u = np.einsum("ij,ij->i", tv, pv) / det
    qv = np.cross(tv, e1)
    w = (qv @ e2) / det
    vv = np.einsum("ij,ij->i", d, qv) / det
    inside = (u >= 0) & (vv >= 0) & (u + vv <= 1) & (w > 0)
    return np.where(inside, w, np.inf), u, vv


class TestTriangle:
    def test_hits_and_misses(self, core, make_scene):
        mesh = core.Mesh.parse(TRI_OBJ, "tri.obj")
        sc = make_scene(meshes=[(mesh, [np.eye(4)])])
        rng = np.random.default_rng(13)
        n_rays = 2000
        target = np.column_stack([rng.uniform(-0.5, 2.5, n_rays), rng.uniform(-0.5, 1.5, n_rays),
                                  rng.uniform(-0.2, 0.7, n_rays)])
        o, d = random_rays_at(np.array([0.7, 0.3, 0.2]), 5.0, n_rays, rng)
        d = unit(target - o)
        t_exp, u, v = triangle_t(o, d, TRI)
        # drop rays within 1e-5 (barycentric) of an edge
        margin = np.minimum(np.minimum(np.abs(u), np.abs(v)), np.abs(1 - u - v))
        gn = unit(np.cross(TRI[1] - TRI[0], TRI[2] - TRI[0]))
        keep = (margin > 1e-5) & (np.abs(d @ gn) > 0.05)    # no edge-on or grazing rays
        hit = np.isfinite(t_exp)
        assert 0.1 < hit[keep].mean() < 0.8
        n_exp = facing(np.tile(gn, (keep.sum(), 1)), d[keep])   # both sides, facing the ray
        t, n, m = sc.intersect(o[keep], d[keep])
        assert_hits(t, n, m, t_exp[keep], n_exp, 0, rtol=1e-5, atol=1e-5)

    def test_by_hand(self, core, make_scene):
        mesh = core.Mesh.parse("v -1 -1 0\nv 1 -1 0\nv 0 1 0\nf 1 2 3\n")
        sc = make_scene(meshes=[(mesh, [np.eye(4)])])
        o = np.array([[0, 0, 3], [0, 0, -2], [0.9, 0.9, 3], [0, -0.999, 1]], float)
        d = np.array([[0, 0, -1], [0, 0, 1], [0, 0, -1], [0, 0, -1]], float)
        t, n, m = sc.intersect(o, d)
        np.testing.assert_allclose(t[[0, 1, 3]], [3, 2, 1], rtol=1e-6)
        np.testing.assert_allclose(n[[0, 1, 3]], [[0, 0, 1], [0, 0, -1], [0, 0, 1]], atol=1e-6)
        assert np.isinf(t[2]) and m[2] == -1

    def test_instance_under_rotation_and_non_uniform_scale(self, core, make_scene):
        mesh = core.Mesh.parse(TRI_OBJ)
        M = T(0.5, 1, -2) @ R("x", -35) @ R("z", 70) @ S(1.5, 3.0, 0.25)
        W = (TRI @ M[:3, :3].T) + M[:3, 3]          # world vertices, transformed directly
        sc = make_scene(meshes=[(mesh, [M])])
        rng = np.random.default_rng(17)
        n_rays = 2000
        bary = rng.uniform(-0.3, 1.0, size=(n_rays, 2))
        target = W[0] + bary[:, :1] * (W[1] - W[0]) + bary[:, 1:] * (W[2] - W[0])
        o, _ = random_rays_at(W.mean(axis=0), 6.0, n_rays, rng)
        d = unit(target - o)
        t_exp, u, v = triangle_t(o, d, W)
        margin = np.minimum(np.minimum(np.abs(u), np.abs(v)), np.abs(1 - u - v))
        n_w = unit(np.cross(W[1] - W[0], W[2] - W[0]))
        keep = (margin > 1e-4) & (np.abs(d @ n_w) > 0.05)   # no edge-on or grazing rays
        # two independent normals: the inverse transpose of the object normal, and the
        # cross product of the world-space edges
        n_it = world_normal(M, np.cross(TRI[1] - TRI[0], TRI[2] - TRI[0])[None])[0]
        np.testing.assert_allclose(n_it, n_w, atol=1e-12)
        t, n, m = sc.intersect(o[keep], d[keep])
        assert_hits(t, n, m, t_exp[keep], facing(np.tile(n_w, (keep.sum(), 1)), d[keep]), 0,
                    rtol=1e-5, atol=1e-5)

    def test_nearest_of_several_shapes(self, core, make_scene):
        """A sphere, a box and a triangle on one line: the nearest wins, and the material
        index says which one it was."""
        mesh = core.Mesh.parse("v -1 -1 0\nv 1 -1 0\nv 0 1 0\nf 1 2 3\n")
        sc = make_scene([(SPHERE, T(0, 0, -4)), (BOX, T(-0.5, -0.5, -8.5))],
                        meshes=[(mesh, [T(0, 0, -12), T(0, 0, -2)])])
        o = np.array([[0, 0, 0], [0, 0, -6], [0, 0, -10], [0, 0, -20]], float)
        d = np.array([[0, 0, -1], [0, 0, -1], [0, 0, -1], [0, 0, 1]], float)
        t, n, m = sc.intersect(o, d)
        # (0,0,0)->triangle at z=-2 (material 3); (0,0,-6)->box front z=-7.5 (material 1);
        # (0,0,-10)->triangle at -12 (material 2); (0,0,-20) looking +z->triangle at -12
        np.testing.assert_allclose(t, [2, 1.5, 2, 8], rtol=1e-6)
        np.testing.assert_array_equal(m, [3, 1, 2, 2])
        np.testing.assert_allclose(n, [[0, 0, 1], [0, 0, 1], [0, 0, 1], [0, 0, -1]], atol=1e-6)


# -- mirror transforms ----------------------------------------------------------------------------
@pytest.mark.parametrize("M", [S(-1, 1, 1), S(1.5, -0.5, 2) @ R("y", 20), T(0.2, 0, 0) @ S(-2, -1, -1)],
                         ids=["mirror x", "mirror y scaled", "mirror xyz"])
def test_negative_scale(core, make_scene, M):
    """Classic scenes mirror parts with a negative scale (det < 0): hits and normals stay right."""
    rng = np.random.default_rng(21)
    tri = np.array([[-1.0, -1, 0.2], [1, -1, -0.1], [0.5, 1, 0]])
    mesh = core.Mesh.parse("".join(f"v {a} {b} {c}\n" for a, b, c in tri) + "f 1 2 3\n")
    centre = M[:3, 3]
    o, d = random_rays_at(centre, 6.0, 1500, rng, spread=1.2)
    oo, do = to_object(M, o, d)
    for kind in (SPHERE, BOX, "mesh"):
        if kind == "mesh":
            sc = make_scene(meshes=[(mesh, [M])])
            W_ = tri @ M[:3, :3].T + M[:3, 3]
            t_exp, u, v = triangle_t(o, d, W_)
            n_w = unit(np.cross(W_[1] - W_[0], W_[2] - W_[0]))
            keep = (np.minimum(np.minimum(np.abs(u), np.abs(v)), np.abs(1 - u - v)) > 1e-4) & (np.abs(d @ n_w) > 0.05)
            n_exp = facing(np.tile(n_w, (len(o), 1)), d)
            rtol = 1e-5
        else:
            sc = make_scene([(kind, M)])
            if kind == SPHERE:
                t_exp = sphere_t(oo, do)
                a = np.einsum("ij,ij->i", do, do)
                b = np.einsum("ij,ij->i", oo, do)
                c = np.einsum("ij,ij->i", oo, oo) - 1
                keep = np.abs(b * b - a * c) > 1e-4 * a
                n_obj = oo + do * np.where(np.isfinite(t_exp), t_exp, 0)[:, None]
            else:
                t_exp, n_obj = box_t(oo, do)
                p = oo + do * np.where(np.isfinite(t_exp), t_exp, 0)[:, None]
                keep = ~((np.sort(np.minimum(np.abs(p), np.abs(p - 1)), axis=1)[:, 1] < 1e-6) & np.isfinite(t_exp))
            n_exp = facing(world_normal(M, n_obj), d)
            rtol = 1e-5
        assert np.isfinite(t_exp[keep]).mean() > 0.1
        t, n, m = sc.intersect(o[keep], d[keep])
        assert_hits(t, n, m, t_exp[keep], n_exp[keep], 0, rtol=rtol, atol=rtol)


# -- the modelling primitives (gr-api.md "Modelling") -----------------------------------------
# Kinds as the core numbers them, and the independent numpy descriptions each is checked
# against: an inside test for the solids, closed-form crossings for the flat shapes.
CYLINDER, CONE, TORUS, DISC, RECTANGLE, PLANE, QUADRIC = (_core.ShapeKind[k] for k in (
    "cylinder", "cone", "torus", "disc", "rectangle", "plane", "quadric"))


def modelling_scene(kind, matrix=None, params=()):
    """One primitive of `kind`; params: its row (shading_helpers.shape_params), or none."""
    s = _core.Scene()
    m = (np.eye(4) if matrix is None else np.asarray(matrix, float))[:3]
    p = np.array([list(params) or [0.0]], float)
    s.add_shapes(np.array([kind], np.int32), m[None], np.array([0], np.int32), p)
    s.set_materials([_core.Material()])   # grey
    s.commit()
    return s


def inside_cylinder(p):
    return (p[..., 0] ** 2 + p[..., 2] ** 2 <= 1) & (np.abs(p[..., 1]) <= 1)


def inside_cone(p):
    return (p[..., 0] ** 2 + p[..., 2] ** 2 <= ((1 - p[..., 1]) / 2) ** 2) & (np.abs(p[..., 1]) <= 1)


def inside_torus(r):
    def f(p):
        rho = np.sqrt(p[..., 0] ** 2 + p[..., 2] ** 2)
        return (rho - 1) ** 2 + p[..., 1] ** 2 <= r * r
    return f


def outward_normal(kind, p, r=0.25):
    """The documented outward normals, from the shapes' definitions."""
    x, y, z = p[:, 0], p[:, 1], p[:, 2]
    rho = np.sqrt(x * x + z * z)
    if kind == CYLINDER:
        cap = np.abs(np.abs(y) - 1) < np.abs(rho - 1)      # nearer a cap than the side
        return np.where(cap[:, None], np.stack([0 * x, np.sign(y), 0 * z], -1), np.stack([x, 0 * y, z], -1))
    if kind == CONE:
        base = np.abs(y + 1) < np.abs(rho - (1 - y) / 2)
        return np.where(base[:, None], np.stack([0 * x, -1 + 0 * y, 0 * z], -1),
                        np.stack([2 * x, (1 - y) / 2, 2 * z], -1))
    return np.stack([x - x / rho, y, z - z / rho], -1)


def first_entry_by_marching(inside, o, d, t_max, steps=4000):
    """Smallest sampled t > 0 whose point is inside, inf if none (resolution t_max/steps)."""
    ts = np.linspace(0, t_max, steps + 1)[1:]
    pts = o[:, None, :] + d[:, None, :] * ts[None, :, None]
    ins = inside(pts)
    first = np.where(ins.any(1), ts[ins.argmax(1)], np.inf)
    return first


SOLIDS = {"cylinder": (CYLINDER, inside_cylinder, ()), "cone": (CONE, inside_cone, ()),
          "torus": (TORUS, inside_torus(0.25), shape_params("torus", tube_radius=0.25))}


@pytest.mark.parametrize("name", SOLIDS)
@pytest.mark.parametrize("placed", [False, True])
def test_solid_primitives_agree_with_their_inside_test(name, placed):
    """Hit or miss and the distance agree with marching along the ray through the shape's
    own inside test; the hit lies on the surface with the documented outward normal;
    under a rotation and non-uniform scale too."""
    kind, inside, params = SOLIDS[name]
    M = T(0.5, -1, 2) @ R("x", 35) @ R("y", 20) @ S(1.5, 0.7, 1.2) if placed else np.eye(4)
    rng = np.random.default_rng(7)
    o, d = random_rays_at(M[:3, 3], 6.0, 600, rng, spread=1.6)
    sc = modelling_scene(kind, M, params)
    t, n, _ = sc.intersect(o, d)
    oo, dd = to_object(M, o, d)
    step = 12.0 / 4000
    t_march = first_entry_by_marching(inside, oo, dd, 12.0)
    hit = np.isfinite(t)
    assert 0.2 < hit.mean() < 0.9
    # The march can only miss slivers thinner than its step: compare where it is sure.
    sure = np.isfinite(t_march) == hit
    assert sure.mean() > 0.98
    with np.errstate(invalid="ignore"):
        np.testing.assert_array_less(np.abs(t - t_march)[hit & sure], step + 1e-9)
    p_obj = oo[hit] + dd[hit] * t[hit, None]
    n_exp = facing(world_normal(M, outward_normal(kind, p_obj)), d[hit])
    np.testing.assert_allclose(n[hit], n_exp, atol=2e-4)


@pytest.mark.parametrize("name", SOLIDS)
def test_rays_from_inside_leave_through_the_surface(name):
    kind, inside, params = SOLIDS[name]
    start = np.array([[0.0, -0.3, 0.0]]) if kind != TORUS else np.array([[1.0, 0.0, 0.0]])
    d = unit(np.random.default_rng(3).normal(size=(300, 3)))
    o = np.repeat(start, 300, 0)
    info = modelling_scene(kind, None, params).surface_info(o, d)
    assert np.isfinite(info["t"]).all() and not info["front"].any()
    # just past the hit we are outside, just before it inside
    assert not inside(o + d * (info["t"][:, None] + 1e-6)).any()
    assert inside(o + d * (info["t"][:, None] - 1e-6)).all()


def test_cylinder_and_cone_by_hand():
    cyl, cone = modelling_scene(CYLINDER), modelling_scene(CONE)
    o = np.array([[0.5, 5, 0], [5, 0, 0], [5, 2, 0], [0, 0, 5], [0.0, -5, 0.3]])
    d = np.array([[0, -1, 0], [-1, 0, 0], [-1, 0, 0], [0, 0, -1], [0, 1, 0]], float)
    t, n, _ = cyl.intersect(o, d)
    np.testing.assert_allclose(t, [4, 4, np.inf, 4, 4], rtol=1e-6)
    t, n, _ = cone.intersect(o, d)
    # cone: radius (1 - y) / 2, so x = 0.5 is reached at y = 0; along x at y = 0 at x = 0.5
    side = np.array([2 * 0.5, 0.5, 0]) / np.linalg.norm([1, 0.5, 0])
    np.testing.assert_allclose(t, [5, 4.5, np.inf, 4.5, 4], rtol=1e-6)
    np.testing.assert_allclose(n[0], side, atol=1e-6)
    np.testing.assert_allclose(n[4], [0, -1, 0], atol=1e-6)


@pytest.mark.parametrize("r", [0.25, 0.6])
def test_torus_grazing_rays_and_the_hole(r):
    """Horizontal rays along x at height h through z = 0 cross the tube where
    (|x| - 1)^2 + h^2 = r^2: for h creeping up to r the two crossings near |x| = 1 close in,
    and the reported hit must follow the closed form until they vanish (no speckles)."""
    sc = modelling_scene(TORUS, None, shape_params("torus", tube_radius=r))
    h = r * (1 - np.geomspace(1e-1, 1e-9, 60))
    o = np.stack([np.full_like(h, -5), h, np.zeros_like(h)], -1)
    d = np.tile([1.0, 0, 0], (len(h), 1))
    t, _, _ = sc.intersect(o, d)
    h32 = h.astype(np.float32).astype(np.float64)      # the ray as Embree holds it
    below = h32 < r                                     # (an exact tangent may go either way)
    expected = 5 - 1 - np.sqrt(r * r - h32[below] ** 2)
    assert below.sum() > 40
    np.testing.assert_allclose(t[below], expected, atol=2e-5)
    above = np.stack([np.full(20, -5), r * (1 + np.geomspace(1e-2, 1e-7, 20)), np.zeros(20)], -1)
    assert np.isinf(sc.intersect(above, d[:20])[0]).all()
    # Down the axis, through the hole: nothing; through the tube's centre: t = 5 - r.
    hole = sc.intersect(np.array([[0, 5, 0], [0, 5, 1.0]]), np.array([[0, -1, 0], [0, -1, 0.0]]))[0]
    np.testing.assert_allclose(hole, [np.inf, 5 - r], rtol=1e-6)


@pytest.mark.slow
def test_torus_seen_edge_on_has_no_speckles():
    """A grid of parallel rays over a torus tilted 80 degrees (mostly grazing): each ray's
    hit or miss agrees with numpy's own quartic roots wherever those are unambiguous."""
    r = 0.3
    M = R("x", 80)
    sc = modelling_scene(TORUS, M, shape_params("torus", tube_radius=r))
    xs, ys = np.meshgrid(np.linspace(-1.4, 1.4, 90), np.linspace(-1.4, 1.4, 90))
    o = np.stack([xs.ravel(), ys.ravel(), np.full(xs.size, 4.0)], -1)
    d = np.tile([0, 0, -1.0], (len(o), 1))
    t, _, _ = sc.intersect(o, d)
    oo, dd = to_object(M, o, d)
    mismatched = 0
    for i in range(len(o)):
        ox, oy, oz = oo[i]
        dx, dy, dz = dd[i]
        k = ox * ox + oy * oy + oz * oz + 1 - r * r
        nn = ox * dx + oy * dy + oz * dz
        coeffs = [1, 4 * nn, 4 * nn * nn + 2 * k - 4 * (dx * dx + dz * dz),
                  4 * nn * k - 8 * (ox * dx + oz * dz), k * k - 4 * (ox * ox + oz * oz)]
        roots = np.roots(coeffs)
        real = roots[np.abs(roots.imag) < 1e-7].real
        real = real[real > 0]
        if np.any(np.abs(roots.imag) < 1e-3) and not len(real):
            continue                      # numpy itself is unsure here (a tangent)
        exp = real.min() if len(real) else np.inf
        if not (np.isinf(exp) and np.isinf(t[i]) or abs(exp - t[i]) < 1e-4):
            mismatched += 1
    assert mismatched == 0


def test_flat_shapes_by_closed_form():
    """Disc, rectangle and plane: t = -o_y / d_y, inside radius 1, |x|, |z| <= 1, or always."""
    rng = np.random.default_rng(11)
    M = T(0.3, 1, -2) @ R("z", 25) @ R("x", -15) @ S(2, 1, 1.5)
    o, d = random_rays_at(M[:3, 3], 5.0, 800, rng, spread=2.5)
    oo, dd = to_object(M, o, d)
    with np.errstate(divide="ignore", invalid="ignore"):
        tt = -oo[:, 1] / dd[:, 1]
    p = oo + dd * tt[:, None]
    n_exp = facing(np.tile(world_normal(M, np.array([[0, 1.0, 0]])), (len(o), 1)), d)
    for kind, keep in [(DISC, p[:, 0] ** 2 + p[:, 2] ** 2 <= 1),
                       (RECTANGLE, (np.abs(p[:, 0]) <= 1) & (np.abs(p[:, 2]) <= 1)),
                       (PLANE, np.ones(len(o), bool))]:
        t_exp = np.where(keep & (tt > 0), tt, np.inf)
        t, n, m = modelling_scene(kind, M).intersect(o, d)
        assert_hits(t, n, m, t_exp, n_exp, 0, rtol=1e-5, atol=1e-5)


def test_the_plane_reaches_the_horizon():
    sc = modelling_scene(PLANE, T(0, -1, 0))
    # from height 1, a ray dropping 1 in 1e5 meets the plane 1e5 away
    t, n, _ = sc.intersect(np.array([[0, 0, 0.0]]), np.array([[0, -1e-5, -1.0]]))
    np.testing.assert_allclose(t, [np.sqrt(1 + 1e-10) * 1e5], rtol=1e-5)
    np.testing.assert_allclose(n, [[0, 1, 0]], atol=1e-6)


def test_quadric_matches_its_equation_and_clip_box():
    """The hyperboloid x^2 - y^2 + z^2 = 0.2 clipped to [-1, 1]^3 and a paraboloid
    y = x^2 + z^2 in [-1, 1] x [0, 0.5] x [-1, 1], placed, against numpy's quadratic roots."""
    cases = [([1, -1, 1, 0, 0, 0, 0, 0, 0, -0.2], [-1, -1, -1, 1, 1, 1]),
             ([1, 0, 1, 0, 0, 0, 0, -1, 0, 0], [-1, 0, -1, 1, 0.5, 1])]
    rng = np.random.default_rng(5)
    M = T(1, 0, 0) @ R("y", 30) @ S(1, 2, 1)
    for q, box in cases:
        sc = modelling_scene(QUADRIC, M, quadric_params(q, box[:3], box[3:]))
        o, d = random_rays_at(M[:3, 3], 6.0, 500, rng, spread=1.2)
        t, n, _ = sc.intersect(o, d)
        oo, dd = to_object(M, o, d)
        a, b, c, dxy, exz, fyz, g, h, i, j = q

        def f(p):
            x, y, z = p[..., 0], p[..., 1], p[..., 2]
            return a * x * x + b * y * y + c * z * z + dxy * x * y + exz * x * z + fyz * y * z + g * x + h * y + i * z + j

        exp = np.full(len(o), np.inf)
        for k in range(len(o)):
            # f(o + t d) is quadratic in t: fit it from three points (independent of rt's algebra)
            ts = np.array([0.0, 1.0, 2.0])
            coef = np.polyfit(ts, f(oo[k] + dd[k] * ts[:, None]), 2)
            for root in sorted(np.roots(coef)):
                if abs(root.imag) > 1e-12 or root.real <= 0:
                    continue
                p = oo[k] + dd[k] * root.real
                if np.all(p >= np.array(box[:3]) - 1e-9) and np.all(p <= np.array(box[3:]) + 1e-9):
                    exp[k] = root.real
                    break
        hit = np.isfinite(exp)
        assert 0.1 < hit.mean() < 0.95
        np.testing.assert_array_equal(np.isfinite(t), hit)
        np.testing.assert_allclose(t[hit], exp[hit], rtol=1e-5, atol=1e-5)
        p = oo[hit] + dd[hit] * t[hit, None]
        grad = np.stack([2 * a * p[:, 0] + dxy * p[:, 1] + exz * p[:, 2] + g,
                         2 * b * p[:, 1] + dxy * p[:, 0] + fyz * p[:, 2] + h,
                         2 * c * p[:, 2] + exz * p[:, 0] + fyz * p[:, 1] + i], -1)
        np.testing.assert_allclose(n[hit], facing(world_normal(M, grad), d[hit]), atol=1e-4)


PRIMITIVE_ERRORS = [
    ("gr.torus('t', -0.5)", ["gr.torus", "tube radius", "positive number expected, got -0.5"]),
    ("gr.torus('t', 'thick')", ["gr.torus", "number expected, got the string 'thick'"]),
    ("gr.cylinder(5)", ["gr.cylinder", "string expected, got the number 5"]),
    ("gr.quadric('q', {a=1, bb=1})", ["gr.quadric", "unknown field 'bb'", "did you mean 'b'"]),
    ("gr.quadric('q', {j=1})", ["at least one of a..i non-zero"]),
    ("gr.quadric('q', {a=1}, {min={0,0,0}, max={1,-1,1}})", ["min < max on every axis"]),
    ("gr.quadric('q', {a=1}, {min={0,0}})", ["box.min", "3-tuple expected"]),
]


@pytest.mark.parametrize("line,fragments", PRIMITIVE_ERRORS)
def test_primitive_argument_errors(tmp_path, line, fragments):
    from raytracer.api import load
    from raytracer.errors import RtError
    p = tmp_path / "bad.lua"
    p.write_text("-- line 1\n" + line + "\n")
    with pytest.raises(RtError) as e:
        load(str(p))
    assert ":2: " in str(e.value), str(e.value)
    for f in fragments:
        assert f in str(e.value), str(e.value)
