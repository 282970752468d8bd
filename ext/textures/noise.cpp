// Ken Perlin's improved noise (2002): gradients from 12 cube-edge directions chosen by a
// permutation of 0..255, quintic fade. The permutation is a fixed shuffle, so every run
// and every thread sees the same noise.
#include <array>
#include <cmath>
#include <cstdint>

#include "textures/texture.h"

namespace rt {

namespace {

struct Permutation {
    std::array<uint8_t, 512> p;
    Permutation() {
        std::array<uint8_t, 256> q;
        for (int i = 0; i < 256; ++i) q[i] = (uint8_t)i;
        uint32_t s = 0x2545F491u;  // fixed seed: a deterministic Fisher-Yates shuffle
        for (int i = 255; i > 0; --i) {
            s = s * 1664525u + 1013904223u;
            int j = (int)((s >> 8) % (uint32_t)(i + 1));
            std::swap(q[i], q[j]);
        }
        for (int i = 0; i < 512; ++i) p[i] = q[i & 255];
    }
};
const Permutation kPerm;

inline double fade(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }
inline double lerp(double t, double a, double b) { return a + t * (b - a); }
inline double grad(int hash, double x, double y, double z) {
    int h = hash & 15;
    double u = h < 8 ? x : y, v = h < 4 ? y : (h == 12 || h == 14 ? x : z);
    return ((h & 1) ? -u : u) + ((h & 2) ? -v : v);
}

}  // namespace

double perlin(const Vec3& pt) {
    double fx = std::floor(pt.x), fy = std::floor(pt.y), fz = std::floor(pt.z);
    int X = (int)(int64_t)fx & 255, Y = (int)(int64_t)fy & 255, Z = (int)(int64_t)fz & 255;
    double x = pt.x - fx, y = pt.y - fy, z = pt.z - fz;
    double u = fade(x), v = fade(y), w = fade(z);
    const auto& p = kPerm.p;
    int A = p[X] + Y, AA = p[A] + Z, AB = p[A + 1] + Z;
    int B = p[X + 1] + Y, BA = p[B] + Z, BB = p[B + 1] + Z;
    double r = lerp(w,
                    lerp(v, lerp(u, grad(p[AA], x, y, z), grad(p[BA], x - 1, y, z)),
                         lerp(u, grad(p[AB], x, y - 1, z), grad(p[BB], x - 1, y - 1, z))),
                    lerp(v, lerp(u, grad(p[AA + 1], x, y, z - 1), grad(p[BA + 1], x - 1, y, z - 1)),
                         lerp(u, grad(p[AB + 1], x, y - 1, z - 1), grad(p[BB + 1], x - 1, y - 1, z - 1))));
    return std::clamp(r, -1.0, 1.0);
}

double turbulence(const Vec3& p, int octaves) {
    double sum = 0, amp = 1, f = 1;
    for (int i = 0; i < octaves; ++i) {
        sum += amp * std::fabs(perlin(p * f));
        amp *= 0.5;
        f *= 2;
    }
    return sum;
}

}  // namespace rt
