// Textures: images (mip-mapped, trilinear) read at the hit's (u, v), and procedural solid
// textures (3D checker, Perlin noise / turbulence, marble, wood) read at the hit's
// object-space point. Every texture has a scale and an offset applied before the lookup:
// uv' = uv * scale.xy + offset.xy for images, p' = p_obj * scale + offset for solids.
#pragma once
#include <cstdint>
#include <vector>

#include "math.h"

namespace rt {

enum class TextureKind : int32_t { Image = 0, Checker = 1, Noise = 2, Marble = 3, Wood = 4 };

// One level of an image's mip pyramid: linear RGB floats, row 0 at the top of the image.
struct MipLevel {
    int width = 0, height = 0;
    std::vector<float> rgb;  // width * height * 3
    Vec3 texel(int x, int y) const {
        const float* t = &rgb[3 * ((size_t)y * width + x)];
        return {t[0], t[1], t[2]};
    }
};

struct Texture {
    TextureKind kind = TextureKind::Image;
    Vec3 scale{1, 1, 1}, offset{0, 0, 0};
    Vec3 a{0, 0, 0}, b{1, 1, 1};   // the two colours procedural textures blend between
    int octaves = 4;               // noise octaves (turbulence)
    double frequency = 1;          // marble stripes / wood rings per unit of p'
    double turbulence = 1;         // how far noise displaces marble stripes and wood rings
    std::vector<MipLevel> levels;  // images: level 0 full size, each next half as big
    bool normal_map = false;       // an image of tangent-space normals (for set_bump)
    bool world_space = false;      // solid textures: read at the world point, not the object's
};

// Where a texture is read, and how large the ray's footprint is there.
struct TextureQuery {
    double u = 0, v = 0;
    Vec3 p_obj;
    Vec3 p_world;
    // Width of the ray cone at the hit divided by |cos(incidence)|: the longest extent of
    // the footprint on the surface, in scene units. 0 asks for the unfiltered value.
    double footprint = 0;
    double area = 0;  // |dp/du x dp/dv|: scene units^2 per unit of uv area (0: unknown)
    // Anisotropic footprint (images): its short extent (the cone width, scene units) and
    // its long axis as a uv vector (the whole length). minor = 0: isotropic, `footprint`.
    double minor = 0;
    double axis_du = 0, axis_dv = 0;
};

// How many trilinear taps an anisotropic lookup spreads along the footprint's long axis.
constexpr int kMaxAnisotropy = 8;

// Mip level (fractional, unclamped) whose texels match the footprint: the log2 of the
// footprint's extent in level-0 texels. Anisotropic queries: the extent of one tap.
double mip_level(const Texture& t, const TextureQuery& q);
// Taps along the long axis of an anisotropic footprint (1 when isotropic).
int anisotropic_taps(const TextureQuery& q);
// Bilinear lookup of one level at texture coordinates (u, v), wrapping (repeat).
Vec3 bilinear(const MipLevel& level, double u, double v);
// Trilinear: bilinear in the two levels around `lod`, blended.
Vec3 trilinear(const Texture& t, double u, double v, double lod);

// The texture's colour at q (filtered by the footprint).
Vec3 evaluate(const Texture& t, const TextureQuery& q);
// A scalar height for bump mapping, read in texture space at (u, v): images at uv, solid
// textures at (u, v, 0) (scale and offset apply). The mean of the three channels.
double height(const Texture& t, double u, double v, double lod);

// Perlin's improved gradient noise in [-1, 1] and its turbulence: sum over octaves of
// |noise(2^i p)| / 2^i.
double perlin(const Vec3& p);
double turbulence(const Vec3& p, int octaves);

}  // namespace rt
