// The classic CS488 lighting of one light at one point (gr-api.md section 1):
//   kd * max(0, n.l) + ks * max(0, r.v)^p, r the mirror of l about n.
// The specular term is skipped when the light is behind the surface (n.l <= 0): r would
// point into the surface and light it from below, which no author of a classic scene meant.
#pragma once
#include <algorithm>

#include "math.h"
#include "shading/material.h"

namespace rt {

// x^p for the Phong lobe. Shininess is almost always a whole number in scenes; powers by
// squaring are exact there and several times cheaper than std::pow.
inline double specular_power(double x, double p) {
    if (p >= 0 && p < 4096 && p == std::floor(p)) {
        unsigned n = (unsigned)p;
        double result = 1.0, base = x;
        while (n) {
            if (n & 1) result *= base;
            base *= base;
            n >>= 1;
        }
        return result;
    }
    return std::pow(x, p);
}

// kd is passed on its own: a texture replaces the material's kd by kd * texture at the hit.
inline Vec3 phong(const Vec3& kd, const Material& m, const Vec3& n, const Vec3& l, const Vec3& v) {
    double ndotl = dot(n, l);
    if (ndotl <= 0) return {0, 0, 0};
    Vec3 r = n * (2.0 * ndotl) - l;
    double rv = dot(r, v);
    Vec3 c = kd * ndotl;
    if (rv > 0 && (m.ks.x > 0 || m.ks.y > 0 || m.ks.z > 0)) c += m.ks * specular_power(rv, m.shininess);
    return c;
}

inline Vec3 phong(const Material& m, const Vec3& n, const Vec3& l, const Vec3& v) { return phong(m.kd, m, n, l, v); }

// Cel shading (the render option npr={shading='toon', bands=}): the diffuse cosine n.l
// quantised to `bands` levels evenly spaced from 0 to 1, floor(n.l * bands) of bands - 1
// steps (so the darkest band is as dark as the shadow), and the specular lobe a hard
// highlight: ks where Phong's (r.v)^p is above one half, 0 elsewhere.
inline double toon_level(double ndotl, int bands) {
    if (ndotl <= 0) return 0.0;
    int k = std::min((int)(ndotl * bands), bands - 1);
    return (double)k / (double)(bands - 1);
}

inline Vec3 toon(const Vec3& kd, const Material& m, const Vec3& n, const Vec3& l, const Vec3& v, int bands) {
    double ndotl = dot(n, l);
    if (ndotl <= 0) return {0, 0, 0};
    Vec3 r = n * (2.0 * ndotl) - l;
    double rv = dot(r, v);
    Vec3 c = kd * toon_level(ndotl, bands);
    if (rv > 0 && (m.ks.x > 0 || m.ks.y > 0 || m.ks.z > 0) && specular_power(rv, m.shininess) > 0.5) c += m.ks;
    return c;
}

}  // namespace rt
