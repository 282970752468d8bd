// Bump mapping: the shading normal tilted by a height map (finite differences in texture
// space) or replaced by a tangent-space normal map. Both work in the frame the hit's
// dp/du and dp/dv give, so they follow the surface under any transform.
#pragma once
#include "math.h"
#include "textures/texture.h"

namespace rt {

// n: the unit outward shading normal; dpdu, dpdv: world derivatives of the hit point;
// lod: the mip level of the colour lookup. Returns the perturbed unit normal on n's side.
// Without a surface frame (dp/du or dp/dv zero) n is returned unchanged.
inline Vec3 bump_normal(const Texture& t, double strength, const Vec3& n, const Vec3& dpdu, const Vec3& dpdv, double u,
                        double v, double lod) {
    if (!(dot(dpdu, dpdu) > 0) || !(dot(dpdv, dpdv) > 0)) return n;
    if (t.normal_map) {
        // OpenGL convention: red +u, green +v, blue the normal; texel c means 2c - 1.
        Vec3 c = trilinear(t, u * t.scale.x + t.offset.x, v * t.scale.y + t.offset.y, lod);
        Vec3 m = c * 2.0 - Vec3(1, 1, 1);
        Vec3 T = normalize(dpdu - n * dot(n, dpdu));
        Vec3 B = dpdv - n * dot(n, dpdv) - T * dot(T, dpdv);
        B = dot(B, B) > 1e-30 ? normalize(B) : cross(n, T);
        Vec3 r = normalize(T * (m.x * strength) + B * (m.y * strength) + n * std::max(m.z, 1e-3));
        return dot(r, r) > 0 ? r : n;
    }
    // Step: half a texel of the level being read (images), or 1/1000 of a unit of the
    // procedural pattern, in each texture coordinate.
    double du, dv;
    if (t.kind == TextureKind::Image && !t.levels.empty()) {
        int l = std::clamp((int)std::floor(std::max(lod, 0.0)), 0, (int)t.levels.size() - 1);
        du = 0.5 / (t.levels[l].width * std::max(std::fabs(t.scale.x), 1e-12));
        dv = 0.5 / (t.levels[l].height * std::max(std::fabs(t.scale.y), 1e-12));
    } else {
        du = 1e-3 / std::max(std::fabs(t.scale.x), 1e-12);
        dv = 1e-3 / std::max(std::fabs(t.scale.y), 1e-12);
    }
    // Central differences: exact for a linear ramp, and no half-step bias across the kinks
    // of turbulence (a sum of |noise|).
    double dhdu = (height(t, u + du, v, lod) - height(t, u - du, v, lod)) / (2 * du);
    double dhdv = (height(t, u, v + dv, lod) - height(t, u, v - dv, lod)) / (2 * dv);
    // Displaced surface p + strength * h * n: its tangents, ignoring the change of n itself.
    Vec3 pu = dpdu + n * (strength * dhdu), pv = dpdv + n * (strength * dhdv);
    Vec3 r = normalize(cross(pu, pv));
    if (!(dot(r, r) > 0)) return n;
    return dot(r, n) < 0 ? -r : r;
}

}  // namespace rt
