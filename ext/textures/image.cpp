// Image lookups: bilinear within a level, trilinear between levels of the mip pyramid
// (built in Python, raytracer/textures/image.py), the level chosen from the ray cone's
// footprint so that a receding textured plane does not alias.
#include <cmath>
#include <cstdint>

#include "textures/texture.h"

namespace rt {

namespace {

// Index i wrapped into [0, n). Doubles beyond int64's range are first reduced by fmod
// (rare: only absurd texture coordinates get there); the common path is integer only.
inline int wrap_index(double i, int n) {
    if (!(std::fabs(i) < 1e15)) i = std::isfinite(i) ? std::fmod(i, (double)n) : 0.0;
    int64_t k = (int64_t)i % n;
    return (int)(k < 0 ? k + n : k);
}

}  // namespace

Vec3 bilinear(const MipLevel& level, double u, double v) {
    // Texel centres sit at (i + 0.5) / width; v = 0 is the bottom row of the image.
    double x = u * level.width - 0.5, y = (1.0 - v) * level.height - 0.5;
    double fx0 = std::floor(x), fy0 = std::floor(y);
    double fx = x - fx0, fy = y - fy0;
    int x0 = wrap_index(fx0, level.width), y0 = wrap_index(fy0, level.height);
    int x1 = x0 + 1 == level.width ? 0 : x0 + 1, y1 = y0 + 1 == level.height ? 0 : y0 + 1;
    Vec3 top = level.texel(x0, y0) * (1 - fx) + level.texel(x1, y0) * fx;
    Vec3 bottom = level.texel(x0, y1) * (1 - fx) + level.texel(x1, y1) * fx;
    return top * (1 - fy) + bottom * fy;
}

int anisotropic_taps(const TextureQuery& q) {
    if (!(q.minor > 0) || !(q.footprint > q.minor)) return 1;
    return (int)std::min<double>(kMaxAnisotropy, std::ceil(q.footprint / q.minor));
}

double mip_level(const Texture& t, const TextureQuery& q) {
    if (t.levels.empty() || !(q.footprint > 0) || !(q.area > 0)) return 0;
    const MipLevel& l0 = t.levels[0];
    // Texels per scene unit along the surface, from the uv area the texels cover there.
    double texels_per_unit = std::sqrt((double)l0.width * l0.height * std::fabs(t.scale.x * t.scale.y) / q.area);
    // Each anisotropic tap covers the short extent, or its share of the long one.
    double extent = q.minor > 0 ? std::max(q.minor, q.footprint / anisotropic_taps(q)) : q.footprint;
    return std::log2(extent * texels_per_unit);
}

Vec3 trilinear(const Texture& t, double u, double v, double lod) {
    int last = (int)t.levels.size() - 1;
    if (!(lod > 0)) return bilinear(t.levels[0], u, v);
    if (lod >= last) return bilinear(t.levels[last], u, v);
    int l = (int)std::floor(lod);
    double f = lod - l;
    return bilinear(t.levels[l], u, v) * (1 - f) + bilinear(t.levels[l + 1], u, v) * f;
}

}  // namespace rt
