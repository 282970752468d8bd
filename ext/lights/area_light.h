// Emissive primitives as lights (gr.material{emission = ...}, gr-api.md section 3): each
// emissive sphere, disc or rectangle instance is sampled for direct light. Under the
// Whitted integrator a light sample y (normal n_y, seen from the shading point p at
// distance d along the unit direction l) is shaded like a classic point light at y of
// intensity
//     I = L_e * cos(theta_y) * A / d^2        (theta_y the angle between n_y and -l)
// with the Phong terms of phong.h, averaged over the light's samples: an estimate of
//     integral over the emitter's front-facing solid angle of L_e * phong(l) dw.
// Spheres that stay spheres in the world (rotation and uniform scale) are sampled by the
// cone they subtend (each sample then weighs L_e * solid angle); discs, rectangles and
// ellipsoids by area, uniformly in their object frame, which an affine map keeps uniform
// up to the local stretch |det M| |M^-T n_obj| (constant for the flat shapes).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "lights/sphere_light.h"
#include "math.h"
#include "motion/motion.h"
#include "shapes/analytic.h"

namespace rt {

// How a light is sampled: as a Sphere, a Disc, a Rectangle or a Mesh (lights/scene_lights.h
// says which primitives become which).
using AreaShape = ShapeKind;

struct AreaLight {
    AreaShape shape;
    int32_t material;    // gives the emission and light_samples
    int32_t solid = -1;  // SurfaceHit::solid of the primitive, so a ray that hits it finds its light (-1: unknown)
    Affine world_from_object;
    Affine object_from_world;
    double det = 1;      // |det| of world_from_object's linear part
    bool round = false;  // a sphere that is still round in the world: cone sampling
    Vec3 centre;         // round sphere: world centre and radius
    double radius = 0;
    Vec3 flat_normal;  // disc and rectangle: the world normal and area (the same everywhere)
    double flat_area = 0;
    // Mesh: its triangles in the world (3 corners each, wound so that (c1 - c0) x (c2 - c0)
    // points to the side the scene calls front: the side from which the OBJ's vertices run
    // counter-clockwise; tests/test_area_lights.py checks both agree),
    // the running sum of their areas over the total, and the total area.
    std::vector<Vec3> corners;
    std::vector<double> cdf;
    double area = 0;
    // A moving analytic emitter (motion blur), or null: sampled where it is at a ray's time
    // (moved, below). Mesh lights stay where they are at open.
    std::shared_ptr<const struct AreaLightMotion> motion;
};

// A moving emitter's primitive's motion and the light's frame in the primitive's object
// frame (the identity, or a box's face).
struct AreaLightMotion {
    Motion motion;
    Affine prim_from_light;
};

// A sample on the emitter as seen from p.
struct EmitterSample {
    Vec3 dir;       // unit, from p to the sample point
    double dist;    // from p to the sample point
    double weight;  // solid angle the sample stands for: cos(theta_y) A / d^2, or the cone's
};

// The outward world normal (unit) and the world area element per object area element at
// an object-space point with object normal n_obj.
inline void world_normal(const AreaLight& a, const Vec3& n_obj, Vec3& n, double& stretch) {
    Vec3 w = a.object_from_world.transposed_vector(n_obj);
    double len = length(w);
    n = w / len;
    stretch = a.det * len;
}

// `m` takes the unit sphere / unit disc / square [-1,1]^2 at y = 0 into the world.
inline AreaLight make_area_light(AreaShape shape, int32_t material, const Affine& m) {
    AreaLight a{shape, material, -1, m, m.inverse(), std::fabs(m.determinant())};
    if (shape == AreaShape::Sphere) {
        Vec3 cx{m.m[0][0], m.m[1][0], m.m[2][0]}, cy{m.m[0][1], m.m[1][1], m.m[2][1]},
            cz{m.m[0][2], m.m[1][2], m.m[2][2]};
        double r = length(cx), tol = 1e-9 * r;
        a.round = std::fabs(length(cy) - r) <= tol && std::fabs(length(cz) - r) <= tol &&
                  std::fabs(dot(cx, cy)) <= tol * r && std::fabs(dot(cy, cz)) <= tol * r &&
                  std::fabs(dot(cx, cz)) <= tol * r;
        a.centre = m.point({0, 0, 0});
        a.radius = r;
    } else {
        double stretch;
        world_normal(a, {0, 1, 0}, a.flat_normal, stretch);
        a.flat_area = (shape == AreaShape::Disc ? M_PI : 4.0) * stretch;
    }
    return a;
}

// An emissive mesh instance: one light whose samples are spread over its triangles in
// proportion to their areas (uniform over the whole surface), so its cost does not grow with
// the triangle count. `positions` 3 floats a vertex, `triangles` 3 indices each.
inline AreaLight make_mesh_light(const float* positions, const uint32_t* triangles, size_t count, int32_t material,
                                 const Affine& m) {
    AreaLight a{AreaShape::Mesh, material, -1, m, m.inverse(), std::fabs(m.determinant())};
    a.corners.reserve(3 * count);
    a.cdf.reserve(count);
    auto vertex = [&](uint32_t i) { return m.point({positions[3 * i], positions[3 * i + 1], positions[3 * i + 2]}); };
    for (size_t t = 0; t < count; ++t) {
        Vec3 v0 = vertex(triangles[3 * t]), v1 = vertex(triangles[3 * t + 1]), v2 = vertex(triangles[3 * t + 2]);
        // The front is fixed in the object frame; a mirroring matrix turns the world
        // edges' cross product the other way (cross(Ma, Mb) = det(M) M^-T (a x b)).
        bool flip = m.determinant() < 0;
        a.corners.push_back(v0);
        a.corners.push_back(flip ? v2 : v1);
        a.corners.push_back(flip ? v1 : v2);
        a.area += 0.5 * length(cross(v1 - v0, v2 - v0));
        a.cdf.push_back(a.area);
    }
    for (double& c : a.cdf) c /= a.area > 0 ? a.area : 1.0;
    return a;
}

// The sample at point y (unit normal n, on an emitter sampled uniformly over `area`) seen
// from p: direction, distance and the area-to-solid-angle weight cos(theta_y) A / d^2.
// One-sided: a y whose back faces p does not emit.
inline bool toward_point(const Vec3& p, const Vec3& y, const Vec3& n, double area, EmitterSample& out) {
    Vec3 to = y - p;
    double d2 = dot(to, to);
    if (!(d2 > 0)) return false;
    double d = std::sqrt(d2), inv_d = 1.0 / d;  // one division: this runs at every path vertex
    Vec3 l = to * inv_d;
    double cos_y = -dot(n, l);
    if (cos_y <= 0) return false;
    out = {l, d, cos_y * area * (inv_d * inv_d)};
    return true;
}

// A point y on the emitter, uniform over its object-space surface, its unit outward
// normal n and the world area the sample stands for, the inverse of its density per area
// (object area x the local stretch: uniform for the flat shapes and meshes, not for a
// stretched ellipsoid). Round spheres too are sampled so here (photon emission); seen
// from a point they use their cone.
inline bool sample_area_point(const AreaLight& a, double u1, double u2, Vec3& y, Vec3& n, double& area) {
    if (a.shape == AreaShape::Mesh) {
        if (!(a.area > 0)) return false;
        // Pick a triangle by area with u1, then reuse what is left of u1 inside it.
        size_t t = (size_t)(std::upper_bound(a.cdf.begin(), a.cdf.end(), u1) - a.cdf.begin());
        if (t >= a.cdf.size()) t = a.cdf.size() - 1;
        double lo = t ? a.cdf[t - 1] : 0.0, w = a.cdf[t] - lo;
        double v = w > 0 ? std::clamp((u1 - lo) / w, 0.0, 1.0) : 0.5;
        const Vec3 &v0 = a.corners[3 * t], &v1 = a.corners[3 * t + 1], &v2 = a.corners[3 * t + 2];
        double su = std::sqrt(v);  // uniform on the triangle (Shirley's square-root map)
        y = v0 * (1.0 - su) + v1 * (su * (1.0 - u2)) + v2 * (su * u2);
        n = normalize(cross(v1 - v0, v2 - v0));
        area = a.area;
        return true;
    }
    if (a.shape == AreaShape::Rectangle || a.shape == AreaShape::Disc) {
        Vec3 po;
        if (a.shape == AreaShape::Rectangle) {
            po = {2.0 * u1 - 1.0, 0.0, 2.0 * u2 - 1.0};
        } else {
            double r = std::sqrt(u1), phi = 2.0 * M_PI * u2;
            po = {r * std::cos(phi), 0.0, r * std::sin(phi)};
        }
        y = a.world_from_object.point(po);
        n = a.flat_normal;
        area = a.flat_area;
        return true;
    }
    // An ellipsoid: uniform on the unit sphere.
    double z = 1.0 - 2.0 * u1, s = std::sqrt(std::max(0.0, 1.0 - z * z)), phi = 2.0 * M_PI * u2;
    Vec3 po{s * std::cos(phi), s * std::sin(phi), z};
    y = a.world_from_object.point(po);
    double stretch;
    world_normal(a, po, n, stretch);
    area = 4.0 * M_PI * stretch;
    return true;
}

// A sample of the emitter seen from p; false when it contributes nothing (p inside a
// sphere, or the sample is on the emitter's back side, which does not emit).
// normal, if given: the emitter's outward unit normal at the sample point (BDPT's weights).
inline bool sample_area_light(const AreaLight& a, const Vec3& p, double u1, double u2, EmitterSample& out,
                              Vec3* normal = nullptr) {
    if (a.round) {
        Vec3 to = a.centre - p;
        double d = length(to);
        if (!(d > a.radius)) return false;
        ConeSample c = sample_sphere_cone(to, d, a.radius, u1, u2);
        double cos_max = std::sqrt(std::max(0.0, 1.0 - a.radius * a.radius / (d * d)));
        out = {c.dir, c.dist, 2.0 * M_PI * (1.0 - cos_max)};
        if (normal) *normal = normalize(p + c.dir * c.dist - a.centre);
        return true;
    }
    Vec3 y, n;
    double area;
    if (!sample_area_point(a, u1, u2, y, n, area) || !toward_point(p, y, n, area, out)) return false;
    if (normal) *normal = n;
    return true;
}

// Moving light a where it is at shutter fraction `time`: made anew (its frame, normal,
// area and centre then). Callers test a.motion first and keep the static light's path
// free of this (out of line: a copy of it inlined in the light sampler slowed every
// path vertex).
[[gnu::noinline]] inline AreaLight moved(const AreaLight& a, double time) {
    AreaLight m = make_area_light(a.shape, a.material, compose(a.motion->motion.at(time), a.motion->prim_from_light));
    m.solid = a.solid;
    return m;
}

// The lights a render was given, or an empty list for none (settings hold null then).
inline const std::vector<AreaLight>& lights_or_none(const std::shared_ptr<const std::vector<AreaLight>>& lights) {
    static const std::vector<AreaLight> none;
    return lights ? *lights : none;
}

// The emitter's world surface area (an ellipsoid's is approximated by the sphere of the
// same volume): the path tracer picks lights in proportion to emission times area.
inline double area_light_area(const AreaLight& a) {
    switch (a.shape) {
        case AreaShape::Mesh:
            return a.area;
        case AreaShape::Sphere:
            return a.round ? 4.0 * M_PI * a.radius * a.radius : 4.0 * M_PI * std::pow(a.det, 2.0 / 3.0);
        default:
            return a.flat_area;  // disc, rectangle: made with the light
    }
}

// The solid-angle density with which sample_area_light, called from p, picks the point y
// (on the emitter, unit normal n_y there): the inverse of the sample's weight. Used to
// weigh a ray that hit the emitter by chance against light sampling (multiple importance).
// The density per unit area with which sample_area_point picks y on the emitter (1 / area;
// an ellipsoid's varies with the local stretch): what a BDPT light subpath starts with.
inline double area_light_position_pdf(const AreaLight& a, const Vec3& y) {
    if (a.shape == AreaShape::Mesh) return a.area > 0 ? 1.0 / a.area : 0.0;
    if (a.shape != AreaShape::Sphere) return a.flat_area > 0 ? 1.0 / a.flat_area : 0.0;
    Vec3 n;
    double stretch;
    world_normal(a, normalize(a.object_from_world.point(y)), n, stretch);
    return stretch > 0 ? 1.0 / (4.0 * M_PI * stretch) : 0.0;
}

inline double area_light_pdf(const AreaLight& a, const Vec3& p, const Vec3& y, const Vec3& n_y) {
    if (a.round) {
        Vec3 to = a.centre - p;
        double d2 = dot(to, to);
        if (!(d2 > a.radius * a.radius)) return 0;
        double cos_max = std::sqrt(std::max(0.0, 1.0 - a.radius * a.radius / d2));
        return 1.0 / (2.0 * M_PI * (1.0 - cos_max));
    }
    Vec3 to = y - p;
    double d2 = dot(to, to);
    double cos_y = std::fabs(dot(n_y, to)) / std::sqrt(d2);
    if (!(cos_y > 0) || !(d2 > 0)) return 0;
    double pdf_area;
    if (a.shape == AreaShape::Mesh) {
        pdf_area = a.area > 0 ? 1.0 / a.area : 0.0;
    } else if (a.shape == AreaShape::Sphere) {
        // Uniform in the object frame: the world density is 1 / (object area x the local stretch).
        Vec3 n;
        double stretch;
        world_normal(a, normalize(a.object_from_world.point(y)), n, stretch);
        pdf_area = 1.0 / (4.0 * M_PI * stretch);
    } else {
        pdf_area = 1.0 / a.flat_area;  // the same for a flat shape everywhere
    }
    return pdf_area * d2 / cos_y;
}

}  // namespace rt
