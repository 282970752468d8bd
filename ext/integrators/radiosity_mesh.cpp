#include "integrators/radiosity_mesh.h"

#include <algorithm>
#include <cmath>

#include "shapes/registry.h"

namespace rt {

namespace {

Vec3 column(const Affine& m, int k) { return {m.m[0][k], m.m[1][k], m.m[2][k]}; }

uint32_t cells(double length, double patch) {
    double n = std::ceil(length / patch - 1e-9);
    return (uint32_t)std::clamp(n, 1.0, 1024.0);
}

// w after the object-space map [x, y, z] -> [x, sy + ty, z] (a cylinder's or cone's cap:
// the unit disc at y = 0 moved to y = ty, turned over when sy = -1 so that its normal points out).
Affine cap_frame(const Affine& w, double sy, double ty) {
    Affine r = w;
    for (int a = 0; a < 3; ++a) {
        r.m[a][1] = w.m[a][1] * sy;
        r.m[a][3] = w.m[a][3] + w.m[a][1] * ty;
    }
    return r;
}

// A lathe face's object point and outward normal at (s, t).
Vec3 lathe_point(const RadFace& f, double s, double t) {
    const double r = f.r0 + (f.r1 - f.r0) * s, phi = 2.0 * M_PI * t;
    return {r * std::cos(phi), 2.0 * s - 1.0, r * std::sin(phi)};
}
Vec3 lathe_normal(const RadFace& f, double t) {
    const double phi = 2.0 * M_PI * t;
    return {std::cos(phi), -0.5 * (f.r1 - f.r0), std::sin(phi)};  // the gradient of x^2 + z^2 - r(y)^2
}

// A torus face's object point and outward normal at (s, t): tube radius r0 about the unit circle.
Vec3 torus_normal_at(double s, double t) {
    const double th = 2.0 * M_PI * s, phi = 2.0 * M_PI * t;
    return {std::cos(th) * std::cos(phi), std::sin(th), std::cos(th) * std::sin(phi)};
}
Vec3 torus_point(const RadFace& f, double s, double t) {
    const double phi = 2.0 * M_PI * t;
    return Vec3{std::cos(phi), 0.0, std::sin(phi)} + torus_normal_at(s, t) * f.r0;
}

}  // namespace

Vec3 RadiosityMesh::point(const RadFace& f, double s, double t) const {
    switch (f.kind) {
        case RadFaceKind::Flat:
            return f.m.point({2.0 * s - 1.0, 0.0, 2.0 * t - 1.0});
        case RadFaceKind::Disc: {
            double phi = 2.0 * M_PI * t;
            return f.m.point({s * std::cos(phi), 0.0, s * std::sin(phi)});
        }
        case RadFaceKind::Sphere: {
            double th = M_PI * s, phi = 2.0 * M_PI * t;
            return f.m.point({std::sin(th) * std::cos(phi), std::cos(th), std::sin(th) * std::sin(phi)});
        }
        case RadFaceKind::Lathe:
            return f.m.point(lathe_point(f, s, t));
        case RadFaceKind::Torus:
            return f.m.point(torus_point(f, s, t));
        case RadFaceKind::Cluster: {  // s picks the triangle by area, then (r, t) as a Triangle's (s, t), uniform
            double r;
            const RadClusterTri& c = cluster_at(f, s, r);
            const double a = std::sqrt(r);
            const Vec3 q = c.c[0] * (1.0 - a) + c.c[1] * (a * (1.0 - t)) + c.c[2] * (a * t);
            return f.lift > 0 ? q + c.n * (f.back ? -f.lift : f.lift) : q;
        }
        case RadFaceKind::Triangle:
        default:
            return f.c[0] * (1.0 - s) + f.c[1] * (s * (1.0 - t)) + f.c[2] * (s * t);
    }
}

Vec3 RadiosityMesh::normal(const RadFace& f, double s, double t) const {
    if (f.kind == RadFaceKind::Lathe) return normalize(f.inv.transposed_vector(lathe_normal(f, t)));
    if (f.kind == RadFaceKind::Torus) return normalize(f.inv.transposed_vector(torus_normal_at(s, t)));
    if (f.kind == RadFaceKind::Cluster) {
        double r;
        const Vec3& n = cluster_at(f, s, r).n;
        return f.back ? -n : n;
    }
    if (f.kind != RadFaceKind::Sphere) return f.n;
    double th = M_PI * s, phi = 2.0 * M_PI * t;
    Vec3 po{std::sin(th) * std::cos(phi), std::cos(th), std::sin(th) * std::sin(phi)};
    return normalize(f.inv.transposed_vector(po));
}

double RadiosityMesh::jacobian(const RadFace& f, double s, double t) const {
    switch (f.kind) {
        case RadFaceKind::Flat:
            return 4.0 * length(cross(column(f.m, 0), column(f.m, 2)));
        case RadFaceKind::Triangle:
            return s * length(cross(f.c[1] - f.c[0], f.c[2] - f.c[0]));
        case RadFaceKind::Cluster:  // its area spread evenly over (s, t)
            return f.area;
        default: {
            const double h = 1e-6;
            double s0 = std::max(0.0, s - h), s1 = std::min(1.0, s + h);
            Vec3 ds = (point(f, s1, t) - point(f, s0, t)) / (s1 - s0);
            Vec3 dt = (point(f, s, t + h) - point(f, s, t - h)) / (2 * h);
            return length(cross(ds, dt));
        }
    }
}

void RadiosityMesh::add_face(const Scene& scene, RadFace f, double lu, double lv, double patch) {
    const Material& mat = scene.materials[f.material];
    f.kd = mat.kd;
    f.emission = f.back ? Vec3(0, 0, 0) : mat.emission;
    f.moves = scene.moves(f.solid);
    f.nu = cells(lu, patch), f.nv = cells(lv, patch);
    if (f.kind == RadFaceKind::Flat || f.kind == RadFaceKind::Disc) {
        f.n = normalize(f.inv.transposed_vector({0, 1, 0}));
        if (f.back) f.n = -f.n;
    }
    faces.push_back(f);
}

void RadiosityMesh::build(const Scene& scene, double patch, size_t max_roots) {
    faces.clear(), nodes.clear(), vertices.clear(), vertex_of.clear(), skipped.clear(), cluster_tris.clear();
    const auto& prims = scene.analytic().prims;
    const auto& instances = scene.instances();
    const size_t solids = prims.size() + instances.size();
    solid_first.assign(solids, 0), solid_count.assign(solids, 0), solid_mesh.assign(solids, RadSolid::Mapped);
    cluster_of.assign(solids, {}), bezier_of.assign(solids, {}), sampled_of.assign(solids, {});
    auto carried = [&](int32_t m) {
        if (m < 0 || (size_t)m >= scene.materials.size()) return false;
        const Material& mat = scene.materials[m];
        return max_component(mat.kd) > 0 || mat.emissive();
    };
    auto skip = [&](const char* name) {
        for (auto& k : skipped)
            if (k.first == name) return (void)++k.second;
        skipped.push_back({name, 1});
    };
    auto add = [&](const RadFace& f, double lu, double lv) { add_face(scene, f, lu, lv, patch); };
    // The patches so far; a solid whose faces (from solid_first[solid] on, and its cluster
    // triangles from `tris` on) would pass max_roots is taken back.
    size_t roots = 0;
    std::vector<size_t> planes;
    auto keep_within_budget = [&](size_t solid, size_t tris, int32_t material) {
        const size_t before = solid_first[solid];
        size_t more = 0;
        for (size_t k = before; k < faces.size(); ++k) more += (size_t)faces[k].nu * faces[k].nv;
        // An emitter is always meshed: its light reaches the other surfaces only by shooting.
        if (roots + more <= max_roots || scene.materials[material].emissive()) {
            roots += more;
        } else {
            faces.resize(before), cluster_tris.resize(tris), cluster_of[solid].clear(), bezier_of[solid] = {};
            sampled_of[solid] = {};
            skip("surface beyond max_patches");
        }
        solid_count[solid] = (uint32_t)(faces.size() - before);
    };
    for (size_t i = 0; i < prims.size(); ++i) {
        const AnalyticPrim& p = prims[i];
        solid_first[i] = (uint32_t)faces.size();
        // (A CSG solid's leaves have their own materials.)
        if (p.kind != ShapeKind::Csg && !carried(p.material)) continue;
        const char* name = "csg";
        with_shape(
            p.kind, [&](auto sh) { name = decltype(sh)::name; }, [] {});
        // (A moving primitive is meshed where it is at shutter open: radiosity.cpp.)
        const size_t tris = cluster_tris.size();
        RadFace f;
        f.solid = (int32_t)i, f.material = p.material;
        const Affine& w = p.world_from_object;
        switch (p.kind) {
            case ShapeKind::Rectangle:
            case ShapeKind::Disc: {
                f.kind = p.kind == ShapeKind::Rectangle ? RadFaceKind::Flat : RadFaceKind::Disc;
                f.m = w, f.inv = w.inverse();
                double a = length(column(w, 0)), b = length(column(w, 2));
                for (bool back : {false, true}) {
                    f.back = back;
                    if (f.kind == RadFaceKind::Flat)
                        add(f, 2 * a, 2 * b);
                    else
                        add(f, std::max(a, b), 2 * M_PI * std::max(a, b));
                }
                break;
            }
            case ShapeKind::Box:
                f.kind = RadFaceKind::Flat;
                for (int k = 0; k < 6; ++k) {
                    f.m = BoxShape::emitter(w, k), f.inv = f.m.inverse();
                    add(f, 2 * length(column(f.m, 0)), 2 * length(column(f.m, 2)));
                }
                break;
            case ShapeKind::Sphere: {
                f.kind = RadFaceKind::Sphere;
                f.m = w, f.inv = w.inverse();
                double r = std::max({length(column(w, 0)), length(column(w, 1)), length(column(w, 2))});
                add(f, M_PI * r, 2 * M_PI * r);
                break;
            }
            case ShapeKind::Torus: {
                f.kind = RadFaceKind::Torus;
                f.m = w, f.inv = w.inverse();
                f.r0 = scene.analytic().params_of(p)[0];
                const double r = std::max({length(column(w, 0)), length(column(w, 1)), length(column(w, 2))});
                add(f, 2 * M_PI * f.r0 * r, 2 * M_PI * (1 + f.r0) * r);
                break;
            }
            case ShapeKind::Bezier:
                add_bezier(scene, i, patch);
                break;
            case ShapeKind::Plane:  // last: under the rest of the scene
                planes.push_back(i);
                continue;
            case ShapeKind::Cylinder:
            case ShapeKind::Cone: {  // the side, then the caps (a cone has only its base)
                const bool cone = p.kind == ShapeKind::Cone;
                f.kind = RadFaceKind::Lathe;
                f.m = w, f.inv = w.inverse();
                f.r0 = 1, f.r1 = cone ? 0 : 1;
                const double r = std::max(length(column(w, 0)), length(column(w, 2))), h = 2 * length(column(w, 1));
                add(f, cone ? std::sqrt(h * h + r * r) : h, 2 * M_PI * r);
                f.kind = RadFaceKind::Disc;
                for (int top = cone ? 0 : 1; top >= 0; --top) {
                    f.m = cap_frame(w, top ? 1.0 : -1.0, top ? 1.0 : -1.0), f.inv = f.m.inverse();
                    add(f, r, 2 * M_PI * r);
                }
                break;
            }
            default:  // CSG solids, blobs, implicit surfaces, quadrics: found along lines
                if (!add_sampled(scene, i, patch)) skip(name);
                break;
        }
        keep_within_budget(i, tris, p.material);
    }
    // Small meshes first: within the budget, as many solids as it can hold are meshed.
    std::vector<size_t> order(instances.size());
    for (size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
        return instances[a].shape->mesh().triangle_count() < instances[b].shape->mesh().triangle_count();
    });
    for (size_t k : order) {
        const MeshInstance& inst = instances[k];
        const size_t solid = prims.size() + k;
        solid_first[solid] = (uint32_t)faces.size();
        if (!carried(inst.material)) continue;
        const size_t tris = cluster_tris.size();
        if (add_mesh(scene, k, patch)) keep_within_budget(solid, tris, inst.material);
    }
    // A plane (a half-space's face) is meshed where the rest of the scene is: not in the
    // build that finds the scene's size, which it would make endless.
    const Bounds3 around = planes.empty() || !std::isfinite(patch) ? Bounds3() : extent();
    for (size_t i : planes) {
        solid_first[i] = (uint32_t)faces.size();
        if (!std::isfinite(patch) || !add_plane(scene, i, around, patch)) {
            skip("plane");
            continue;
        }
        keep_within_budget(i, cluster_tris.size(), prims[i].material);
    }
    // The patches: each face's grid of root nodes, and their corners.
    for (uint32_t fi = 0; fi < faces.size(); ++fi) {
        RadFace& f = faces[fi];
        f.first = (uint32_t)nodes.size();
        for (uint32_t b = 0; b < f.nv; ++b)
            for (uint32_t a = 0; a < f.nu; ++a) {
                RadNode nd;
                nd.face = fi, nd.i0 = a * kFine, nd.j0 = b * kFine, nd.size = kFine;
                nd.patch = (uint32_t)nodes.size();
                nodes.push_back(nd);
            }
    }
    for (uint32_t n = 0; n < nodes.size(); ++n) {
        RadNode& nd = nodes[n];
        const uint32_t s = nd.size;
        nd.v[0] = vertex(nd.face, nd.i0, nd.j0), nd.v[1] = vertex(nd.face, nd.i0 + s, nd.j0);
        nd.v[2] = vertex(nd.face, nd.i0, nd.j0 + s), nd.v[3] = vertex(nd.face, nd.i0 + s, nd.j0 + s);
        set_area(nodes[n]);
    }
}

Bounds3 RadiosityMesh::extent() const {
    Bounds3 b;
    for (const RadFace& f : faces) {
        if (f.kind == RadFaceKind::Cluster) {
            for (uint32_t k = f.tri0; k < f.tri0 + f.tris; ++k)
                for (const Vec3& c : cluster_tris[k].c) b.extend(c);
            continue;
        }
        for (double s : {0.0, 0.5, 1.0})
            for (double t : {0.0, 0.25, 0.5, 0.75, 1.0}) b.extend(point(f, s, t));
    }
    return b;
}

void RadiosityMesh::place(uint32_t fi, uint32_t i, uint32_t j, Vec3& p, Vec3& n) const {
    const RadFace& f = faces[fi];
    if (f.kind == RadFaceKind::Cluster) {  // its 4 receivers: inside triangles at area shares 1/8, 3/8, 5/8, 7/8
        const double s = (0.5 + (i > 0 ? 1 : 0) + (j > 0 ? 2 : 0)) / 4;
        p = point(f, s, 0.5), n = normal(f, s, 0.5);
        return;
    }
    double s = (double)i / f.width(), t = (double)j / f.height();
    // A vertex on the face's border receives a quarter of a fine step inside it: on the
    // border itself a neighbouring face meeting it (a wall at the floor) would be seen
    // edge on, and the corner would take half the light its neighbourhood gets.
    const double ds = 0.25 / f.width(), dt = 0.25 / f.height();
    if (f.kind == RadFaceKind::Flat || f.kind == RadFaceKind::Triangle || f.kind == RadFaceKind::Disc ||
        f.kind == RadFaceKind::Lathe)
        s = std::clamp(s, ds, 1.0 - ds);
    if (f.kind == RadFaceKind::Flat || f.kind == RadFaceKind::Triangle) t = std::clamp(t, dt, 1.0 - dt);
    p = point(f, s, t);
    n = normal(f, s, t);  // a collapsed point's is its neighbourhood's (a pole's: the axis)
}

uint32_t RadiosityMesh::vertex(uint32_t fi, uint32_t i, uint32_t j, bool* made) {
    const RadFace& f = faces[fi];
    // Points the parameterisation collapses (a disc's centre, a sphere's poles, a
    // triangle's first corner, a cone's apex) and the seam where t wraps are one vertex.
    if (f.wraps() && j >= f.height()) j = 0;
    if (f.wraps_s() && i >= f.width()) i = 0;
    if (i == 0 && f.collapses_at_0()) j = 0;
    if (i == f.width() && f.collapses_at_1()) j = 0;
    const uint64_t key = ((uint64_t)fi << 40) | ((uint64_t)i << 20) | (uint64_t)j;
    auto it = vertex_of.find(key);
    if (made) *made = it == vertex_of.end();
    if (it != vertex_of.end()) return it->second;
    RadVertex v;
    place(fi, i, j, v.p, v.n);
    v.face = fi, v.i = i, v.j = j;
    const uint32_t id = (uint32_t)vertices.size();
    vertices.push_back(v);
    vertex_of.emplace(key, id);
    return id;
}

void RadiosityMesh::set_area(RadNode& nd) const {
    const RadFace& f = faces[nd.face];
    const double ds = (double)nd.size / f.width(), dt = (double)nd.size / f.height();
    const double s = (nd.i0 + 0.5 * nd.size) / f.width(), t = (nd.j0 + 0.5 * nd.size) / f.height();
    nd.area = jacobian(f, s, t) * ds * dt;
}

void RadiosityMesh::split(uint32_t n) {
    const uint32_t first = (uint32_t)nodes.size();
    const RadNode parent = nodes[n];
    const uint32_t h = parent.size / 2;
    for (uint32_t k = 0; k < 4; ++k) {
        RadNode c;
        c.face = parent.face, c.patch = parent.patch, c.size = h;
        c.i0 = parent.i0 + (k & 1) * h, c.j0 = parent.j0 + (k >> 1) * h;
        c.v[0] = vertex(c.face, c.i0, c.j0), c.v[1] = vertex(c.face, c.i0 + h, c.j0);
        c.v[2] = vertex(c.face, c.i0, c.j0 + h), c.v[3] = vertex(c.face, c.i0 + h, c.j0 + h);
        set_area(c);
        nodes.push_back(c);
    }
    nodes[n].child = (int32_t)first;
}

void RadiosityMesh::split_point(const RadNode& nd, int k, uint32_t& i, uint32_t& j) const {
    const uint32_t h = nd.size / 2;
    i = nd.i0 + kSplitPoints[k][0] * h, j = nd.j0 + kSplitPoints[k][1] * h;
}

void RadiosityMesh::split_with(uint32_t n, const Vec3* got, const Vec3* direct, const Vec3* points) {
    const size_t before = vertices.size();
    split(n);
    // A new corner is one of the split points (the same key: the same vertex).
    for (int k = 0; k < 5; ++k) {
        uint32_t i, j;
        split_point(nodes[n], k, i, j);
        const uint32_t v = vertex(nodes[n].face, i, j);
        if (v >= before)
            vertices[v].E = got[k], vertices[v].Ed = direct ? direct[k] : got[k], vertices[v].Ep = points[k];
    }
}

// A patch's corners, centre, normal and area, its corners ordered so that their
// right-hand normal is the face's side (radiosity_formfactor.h).
RadPatch RadiosityMesh::patch(const RadFace& f, double s0, double s1, double t0, double t1, double area) const {
    RadPatch q;
    if (f.kind == RadFaceKind::Cluster) {  // no contour: the solver weighs its samples one by one (aim)
        q.corners = 0, q.area = area;
        return q;
    }
    q.v[0] = point(f, s0, t0), q.v[1] = point(f, s1, t0), q.v[2] = point(f, s1, t1);
    q.v[3] = point(f, s0, t1);
    q.centre = point(f, 0.5 * (s0 + s1), 0.5 * (t0 + t1));
    q.normal = normal(f, 0.5 * (s0 + s1), 0.5 * (t0 + t1));
    q.area = area;
    // Newell's normal of the contour (robust to a collapsed corner).
    Vec3 N(0, 0, 0);
    for (int i = 0; i < 4; ++i) N += cross(q.v[i], q.v[(i + 1) % 4]);
    if (dot(N, q.normal) < 0) std::swap(q.v[1], q.v[3]);
    return q;
}

std::vector<uint32_t> RadiosityMesh::leaves() const {
    std::vector<uint32_t> out;
    for (uint32_t n = 0; n < nodes.size(); ++n)
        if (nodes[n].child < 0) out.push_back(n);
    return out;
}

std::vector<uint32_t> RadiosityMesh::leaves_of(uint32_t n) const {
    std::vector<uint32_t> out, stack{n};
    while (!stack.empty()) {
        uint32_t k = stack.back();
        stack.pop_back();
        if (nodes[k].child < 0)
            out.push_back(k);
        else
            for (int c = 3; c >= 0; --c) stack.push_back((uint32_t)nodes[k].child + c);
    }
    return out;
}

}  // namespace rt
