// Procedural textures: solid (3D) functions of the object-space point, so a texture is
// carved through the object and sticks to it under any transform.
#include <cmath>
#include <cstdint>

#include "textures/texture.h"

namespace rt {

namespace {

// Integral from 0 to x of the square wave s(x) = +1 on [2k, 2k+1), -1 on [2k+1, 2k+2).
inline double square_integral(double x) {
    double r = x - 2.0 * std::floor(0.5 * x);
    return r < 1 ? r : 2 - r;
}
// The square wave averaged over [x - h, x + h] (a box filter of width 2h).
inline double filtered_square(double x, double h) {
    if (h < 1e-9) return (((int64_t)std::floor(x)) & 1) ? -1.0 : 1.0;
    return (square_integral(x + h) - square_integral(x - h)) / (2 * h);
}

inline Vec3 mix(const Vec3& a, const Vec3& b, double t) { return a * (1 - t) + b * t; }

}  // namespace

// The 3D checker is the product of three square waves (+1 on even cells, where the colour
// is a), so its box-filtered value over the footprint is the product of three filtered
// waves, in closed form: no aliasing far away, sharp edges close up. Cells are centred on
// whole-number points, so the faces scenes put on whole-number planes (a floor at y = 0,
// the unit cube's sides) lie mid-cell and are not cut by a cell boundary.
Vec3 checker(const Texture& t, const Vec3& p, double width) {
    double h = 0.5 * width;
    double s = filtered_square(p.x + 0.5, h * std::fabs(t.scale.x)) *
               filtered_square(p.y + 0.5, h * std::fabs(t.scale.y)) *
               filtered_square(p.z + 0.5, h * std::fabs(t.scale.z));
    return mix(t.b, t.a, 0.5 + 0.5 * s);
}

Vec3 solid(const Texture& t, const Vec3& p, double width) {
    switch (t.kind) {
        case TextureKind::Checker:
            return checker(t, p, width);
        case TextureKind::Noise: {
            // Turbulence over its full range: sum of 2^-i for the octaves used.
            double norm = 2.0 - std::ldexp(1.0, 1 - t.octaves);
            return mix(t.a, t.b, std::clamp(turbulence(p, t.octaves) / norm, 0.0, 1.0));
        }
        case TextureKind::Marble: {
            double s = std::sin(2 * M_PI * t.frequency * p.x + t.turbulence * turbulence(p, t.octaves));
            return mix(t.a, t.b, 0.5 + 0.5 * s);
        }
        case TextureKind::Wood: {
            double r = std::sqrt(p.x * p.x + p.z * p.z) * t.frequency + t.turbulence * turbulence(p, t.octaves);
            double ring = r - std::floor(r);
            // Smooth rise, sharp fall: late wood is a thin dark band.
            return mix(t.a, t.b, std::pow(ring, 3.0));
        }
        case TextureKind::Image:
            break;
    }
    return t.a;
}

Vec3 evaluate(const Texture& t, const TextureQuery& q) {
    if (t.kind == TextureKind::Image) {
        double u = q.u * t.scale.x + t.offset.x, v = q.v * t.scale.y + t.offset.y;
        double lod = mip_level(t, q);
        int n = anisotropic_taps(q);
        if (n == 1) return trilinear(t, u, v, lod);
        // A receding surface's footprint is a long ellipse: average n trilinear taps spread
        // along its long axis, each at the level of the short one (a cheap anisotropic
        // filter; one isotropic level for the whole length would blur across it).
        Vec3 sum;
        double du = q.axis_du * t.scale.x, dv = q.axis_dv * t.scale.y;
        for (int k = 0; k < n; ++k) {
            double s = (k + 0.5) / n - 0.5;
            sum += trilinear(t, u + s * du, v + s * dv, lod);
        }
        return sum / n;
    }
    // Solid textures are filtered with the world footprint: exact in world space and for
    // objects placed without scaling (the core does not see the object's own scale here).
    Vec3 p = (t.world_space ? q.p_world : q.p_obj) * t.scale + t.offset;
    return solid(t, p, q.footprint);
}

double height(const Texture& t, double u, double v, double lod) {
    Vec3 c;
    if (t.kind == TextureKind::Image) {
        c = trilinear(t, u * t.scale.x + t.offset.x, v * t.scale.y + t.offset.y, lod);
    } else {
        c = solid(t, Vec3(u, v, 0) * t.scale + t.offset, 0);
    }
    return (c.x + c.y + c.z) / 3.0;
}

}  // namespace rt
