// Form factors of the radiosity solver (radiosity_solve.h): from a receiving point to a
// patch, a polygon of up to four corners (a flat patch exactly; a curved one by the contour
// of its corners, which by Stokes' theorem is what any surface spanning them projects).
//
// Unoccluded, the irradiance that a Lambertian patch of radiance L sends to a point p with
// unit normal n is L times the patch's projected solid angle (pi times the point-to-patch
// form factor), Lambert's contour formula after clipping the polygon to p's horizon:
//     Omega_p = -1/2 sum_i gamma_i n . unit(R_i x R_{i+1}),   R_i = v_i - p,
// gamma_i the angle between R_i and R_{i+1}, the corners ordered so that their right-hand
// normal is the patch's emitting side. Far from the patch (r^2 > kNear A) the point form
// A cos cos / r^2 is within 1% of it and cheaper. Occlusion is the share of rays to
// stratified points on the patch that reach them (ray casting with visibility).
#pragma once
#include <cmath>

#include "math.h"

namespace rt {

constexpr double kNear = 25.0;  // r^2 / A below which the exact contour form is used

struct RadPatch {
    Vec3 v[4];        // corners, right-hand normal = the emitting side
    int corners = 4;  // 0: a cluster, no contour (the solver weighs each of its samples instead)
    Vec3 centre, normal;
    double area = 0;
};

// The projected solid angle of polygon v[0..n) seen from (p, n), clipped to n's side.
inline double projected_solid_angle(const Vec3* v, int count, const Vec3& p, const Vec3& n) {
    Vec3 in[8], out[8];
    int m = 0;
    // Sutherland-Hodgman against the plane dot(n, x - p) >= 0.
    for (int i = 0; i < count; ++i) {
        const Vec3 &a = v[i], &b = v[(i + 1) % count];
        double da = dot(n, a - p), db = dot(n, b - p);
        if (da >= 0) in[m++] = a;
        if ((da >= 0) != (db >= 0)) in[m++] = a + (b - a) * (da / (da - db));
    }
    if (m < 3) return 0;
    for (int i = 0; i < m; ++i) out[i] = in[i] - p;
    double sum = 0;
    for (int i = 0; i < m; ++i) {
        const Vec3 &a = out[i], &b = out[(i + 1) % m];
        Vec3 c = cross(a, b);
        double len = length(c);
        if (!(len > 0)) continue;
        double gamma = std::atan2(len, dot(a, b));
        sum += gamma * dot(n, c) / len;
    }
    return std::max(0.0, -0.5 * sum);
}

// The unoccluded projected solid angle of patch q from (p, n): 0 if p is behind it.
inline double patch_solid_angle(const RadPatch& q, const Vec3& p, const Vec3& n) {
    Vec3 d = q.centre - p;
    double r2 = dot(d, d);
    if (!(r2 > 0)) return 0;
    if (r2 > kNear * q.area) {
        double r = std::sqrt(r2);
        double cr = dot(n, d) / r, cs = -dot(q.normal, d) / r;
        if (cr <= 0 || cs <= 0) return 0;
        return q.area * cr * cs / r2;
    }
    if (dot(q.normal, p - q.centre) <= 0 && q.corners == 4) {
        // Behind a (nearly) flat patch: nothing, unless a corner is in front (curved).
        bool any = false;
        for (int i = 0; i < q.corners; ++i) any |= dot(q.normal, p - q.v[i]) > 0;
        if (!any) return 0;
    }
    return projected_solid_angle(q.v, q.corners, p, n);
}

}  // namespace rt
