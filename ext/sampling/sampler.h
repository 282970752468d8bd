// The sample values of rt: every random decision is u(seed, pixel, sample, dimension), a
// pure function with no state, so an image does not depend on thread count, tile order
// or batch size. raytracer/sampling/sequences.py is the same definition in numpy (it makes
// the camera dimensions); tests/test_sampling.py checks the two agree bit for bit.
//
// Dimensions: 0,1 film x,y; 2,3 lens u,v; 4 time; 5-7 reserved; 8 and up belong to the
// integrators, which get their numbers from a cursor (sampling/dimensions.h) and call
// sample_value or sample_pair with them.
#pragma once
#include <cstddef>
#include <cstdint>

namespace rt {

enum class SamplerKind : int { Stratified = 0, Sobol = 1 };

// Chris Wellons' "lowbias32" integer hash: full avalanche, cheap.
constexpr uint32_t mix32(uint32_t x) {
    x ^= x >> 16;
    x *= 0x7feb352du;
    x ^= x >> 15;
    x *= 0x846ca68bu;
    x ^= x >> 16;
    return x;
}

// One 32-bit hash of three words; the order matters (hash3(a,b,c) != hash3(b,a,c)).
inline uint32_t hash3(uint32_t a, uint32_t b, uint32_t c) { return mix32(a ^ mix32(b ^ mix32(c + 0x9e3779b9u))); }

inline uint32_t reverse_bits(uint32_t x) {
    x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
    x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
    x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
    x = ((x >> 8) & 0x00ff00ffu) | ((x & 0x00ff00ffu) << 8);
    return (x >> 16) | (x << 16);
}

// Owen scrambling by hashing (Burley 2020, "Practical Hash-based Owen Scrambling", with
// the Laine-Karras style permutation constants given there): each bit is flipped by a hash
// of the bits above it, which is a nested uniform scramble of a base-2 digit sequence.
inline uint32_t laine_karras(uint32_t x, uint32_t seed) {
    x += seed;
    x ^= x * 0x6c50b47cu;
    x ^= x * 0xb82f1e52u;
    x ^= x * 0xc7afe638u;
    x ^= x * 0x8d22f6e6u;
    return x;
}
inline uint32_t owen_scramble(uint32_t x, uint32_t seed) { return reverse_bits(laine_karras(reverse_bits(x), seed)); }

// Generator matrices (as 32 column words) of the first four Sobol dimensions: dimension 0
// is van der Corput, 1-3 are Joe and Kuo's d = 2, 3, 4 (degree s, coefficients a, m_1..m_s).
struct SobolMatrices {
    uint32_t v[4][32];
    SobolMatrices() {
        const int s[4] = {0, 1, 2, 3}, a[4] = {0, 0, 1, 1};
        const uint32_t m0[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 3, 0}, {1, 3, 1}};
        for (int k = 0; k < 32; ++k) v[0][k] = 1u << (31 - k);
        for (int d = 1; d < 4; ++d) {
            uint32_t m[32];
            for (int k = 0; k < s[d]; ++k) m[k] = m0[d][k];
            for (int k = s[d]; k < 32; ++k) {
                // m_k = 2 a_1 m_{k-1} ^ ... ^ 2^(s-1) a_(s-1) m_(k-s+1) ^ 2^s m_(k-s) ^ m_(k-s)
                uint32_t x = m[k - s[d]] ^ (m[k - s[d]] << s[d]);
                for (int j = 1; j < s[d]; ++j)
                    if ((a[d] >> (s[d] - 1 - j)) & 1) x ^= m[k - j] << j;
                m[k] = x;
            }
            for (int k = 0; k < 32; ++k) v[d][k] = m[k] << (31 - k);
        }
    }
};

inline uint32_t sobol(uint32_t index, int dim) {
    static const SobolMatrices mats;
    uint32_t x = 0;
    for (int k = 0; index; index >>= 1, ++k)
        if (index & 1) x ^= mats.v[dim][k];
    return x;
}

// The same products in the bit-reversed domain the scrambles work in, a byte at a time:
// reversed_sobol(rev(i), d) == rev(sobol(i, d)). rev[d][b][byte] XORs the reversed columns
// 31-8b-k for the bits k of that byte. Owen scrambling is rev . permutation . rev, so
// working reversed saves three of the four bit reversals a scrambled Sobol value costs
// (SobolGroup below); the result is bit for bit the definition's.
struct SobolTables {
    uint32_t rev[4][4][256];
    SobolTables() {
        SobolMatrices m;
        for (int d = 0; d < 4; ++d)
            for (int b = 0; b < 4; ++b)
                for (int byte = 0; byte < 256; ++byte) {
                    uint32_t x = 0;
                    for (int k = 0; k < 8; ++k)
                        if ((byte >> k) & 1) x ^= reverse_bits(m.v[d][31 - (8 * b + k)]);
                    rev[d][b][byte] = x;
                }
    }
};

inline const SobolTables& sobol_tables() {
    static const SobolTables tables;
    return tables;
}

// With the tables at hand (a loop over many samples fetches them once, which lets the
// compiler vectorise it: the lookups become gathers).
inline uint32_t reversed_sobol(const SobolTables& tables, uint32_t reversed_index, int dim) {
    const auto& t = tables.rev[dim];
    uint32_t r = reversed_index;
    return t[0][r & 0xff] ^ t[1][(r >> 8) & 0xff] ^ t[2][(r >> 16) & 0xff] ^ t[3][r >> 24];
}

inline uint32_t reversed_sobol(uint32_t reversed_index, int dim) {
    return reversed_sobol(sobol_tables(), reversed_index, dim);
}

// 24 random bits to a float in [0, 1): exact in float, never 1.
inline float to_unit(uint32_t x) { return (float)(x >> 8) * (1.0f / 16777216.0f); }

// Each dimension's key, mix32(dim * 0x85ebca6bu + 1u), tabulated for the first kDimKeys
// dimensions (the path tracer draws eight a vertex): a value then costs one hash.
constexpr uint32_t kDimKeys = 512;
struct DimKeys {
    uint32_t k[kDimKeys];
    constexpr DimKeys() : k() {
        for (uint32_t d = 0; d < kDimKeys; ++d) k[d] = mix32(d * 0x85ebca6bu + 1u);
    }
};
inline constexpr DimKeys kDimKeyTable{};
inline uint32_t dim_key(uint32_t dim) { return dim < kDimKeys ? kDimKeyTable.k[dim] : mix32(dim * 0x85ebca6bu + 1u); }

// The hash of (seed, pixel, sample) every independent value of that sample starts from:
// a path keeps it, so its further values cost one hash each.
inline uint32_t sample_hash(uint32_t seed, uint32_t pixel, uint32_t sample) { return hash3(seed, pixel, sample); }

// Independent uniform: the stratified sampler's jitter and all its dimensions past film.
inline float random_value_of(uint32_t sample_hash, uint32_t dim) { return to_unit(mix32(sample_hash ^ dim_key(dim))); }
inline float random_value(uint32_t seed, uint32_t pixel, uint32_t sample, uint32_t dim) {
    return random_value_of(sample_hash(seed, pixel, sample), dim);
}

// Owen-scrambled Sobol, padded in groups of four dimensions: dimensions 4g..4g+3 share
// one shuffled index (a 4-D Sobol net, so film and lens are stratified jointly), and each
// group of each pixel has its own shuffle and scramble, which decorrelates the groups.
//   index = owen_scramble(sample, group_seed)
//   u     = to_unit(owen_scramble(sobol(index, dim & 3), mix32(group_seed ^ (dim & 3))))
// computed in the reversed domain (see SobolTables).
// The u of dimension d (0..3) of a group with scramble seed group_seed and reversed
// shuffled index reversed_index: the one formula every caller computes the values by (the
// camera's samples, a SobolGroup, the path tracer's blocks).
inline float sobol_group_value(const SobolTables& t, uint32_t reversed_index, uint32_t group_seed, uint32_t d) {
    return to_unit(reverse_bits(laine_karras(reversed_sobol(t, reversed_index, (int)d), mix32(group_seed ^ d))));
}

struct SobolGroup {
    uint32_t seed, reversed_index;  // the group's scramble seed and rev(shuffled sample index)
    SobolGroup(uint32_t seed_, uint32_t pixel, uint32_t sample, uint32_t group)
        : seed(hash3(seed_, pixel, group)), reversed_index(laine_karras(reverse_bits(sample), seed)) {}
    float value(uint32_t dim) const {  // dim within the group, 0..3
        return sobol_group_value(sobol_tables(), reversed_index, seed, dim);
    }
};

// Dimensions 4 group .. 4 group + 3 of n <= kSobolBlock samples at once (sample k is
// index[k] of pixel[k]), value d of sample k into u[d * stride + k]: sobol_value's values
// bit for bit, in loops over the samples that the compiler vectorises (the table lookups
// become gathers), which is several times faster than a SobolGroup a sample. The path
// tracer draws its first vertex's values so, a chunk at a time.
constexpr size_t kSobolBlock = 64;
// Only the dimensions d whose bit (1 << d) is set in `dims` are written.
inline void sobol_group_block(uint32_t seed, const uint32_t* pixel, const uint32_t* index, size_t n, uint32_t group,
                              float* u, size_t stride, uint32_t dims = 0xf) {
    const SobolTables& t = sobol_tables();
    uint32_t gs[kSobolBlock], r[kSobolBlock];
    for (size_t k = 0; k < n; ++k) gs[k] = hash3(seed, pixel[k], group);
    for (size_t k = 0; k < n; ++k) r[k] = laine_karras(reverse_bits(index[k]), gs[k]);
    for (uint32_t d = 0; d < 4; ++d)
        if (dims >> d & 1)
            for (size_t k = 0; k < n; ++k) u[d * stride + k] = sobol_group_value(t, r[k], gs[k], d);
}

inline float sobol_value(uint32_t seed, uint32_t pixel, uint32_t sample, uint32_t dim) {
    return SobolGroup(seed, pixel, sample, dim >> 2).value(dim & 3);
}

inline float sample_value(SamplerKind kind, uint32_t seed, uint32_t pixel, uint32_t sample, uint32_t dim) {
    return kind == SamplerKind::Sobol ? sobol_value(seed, pixel, sample, dim) : random_value(seed, pixel, sample, dim);
}

// Dimensions dim and dim + 1 (dim even): the same values as two sample_value calls, with
// the group's hashing done once (an even pair never straddles a group of four).
inline void sample_pair(SamplerKind kind, uint32_t seed, uint32_t pixel, uint32_t sample, uint32_t dim, float& u1,
                        float& u2) {
    if (kind == SamplerKind::Sobol && !(dim & 1)) {
        SobolGroup g(seed, pixel, sample, dim >> 2);
        u1 = g.value(dim & 3);
        u2 = g.value((dim + 1) & 3);
        return;
    }
    u1 = sample_value(kind, seed, pixel, sample, dim);
    u2 = sample_value(kind, seed, pixel, sample, dim + 1);
}

}  // namespace rt

namespace rt {

// Kensler's hashed permutation ("Correlated Multi-Jittered Sampling", 2013): element i of
// a pseudo-random permutation of 0..n-1 chosen by p. The stratified sampler visits a
// pixel's strata in this order, so any prefix of its samples (a progressive pass) is spread
// over the whole pixel.
inline uint32_t permute(uint32_t i, uint32_t n, uint32_t p) {
    uint32_t w = n - 1;
    w |= w >> 1, w |= w >> 2, w |= w >> 4, w |= w >> 8, w |= w >> 16;
    do {
        i ^= p;
        i *= 0xe170893du;
        i ^= p >> 16;
        i ^= (i & w) >> 4;
        i ^= p >> 8;
        i *= 0x0929eb3fu;
        i ^= p >> 23;
        i ^= (i & w) >> 1;
        i *= 1 | p >> 27;
        i *= 0x6935fa69u;
        i ^= (i & w) >> 11;
        i *= 0x74dcb303u;
        i ^= (i & w) >> 2;
        i *= 0x9e501cc3u;
        i ^= (i & w) >> 2;
        i *= 0xc860a3dfu;
        i &= w;
        i ^= i >> 5;
    } while (i >= n);
    return (i + p) % n;
}

}  // namespace rt
