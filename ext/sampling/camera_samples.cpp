#include "sampling/camera_samples.h"

#include <cmath>

#include "parallel.h"

namespace rt {

void strata(uint32_t spp, uint32_t& nx, uint32_t& ny) {
    nx = (uint32_t)std::sqrt((double)spp);
    while (nx * nx > spp) --nx;
    while ((nx + 1) * (nx + 1) <= spp) ++nx;
    while (spp % nx) --nx;
    ny = spp / nx;
}

namespace {

// Corner + offset, never reaching the next corner (limit: the float just below it).
inline float place(float corner, float limit, float offset) {
    float x = corner + offset;
    return x < limit ? x : limit;
}

void sobol_pixel(const CameraSampleRequest& req, const SobolPixel& g0, const SobolPixel& g1, float cx, float cy,
                 float lx, float ly, uint32_t pixel, float* f, uint32_t* ids) {
    const SobolTables& t = sobol_tables();
    constexpr uint32_t kBlock = 64;
    uint32_t r[kBlock];
    float u[kBlock];
    for (uint32_t j0 = 0; j0 < req.per_pixel; j0 += kBlock) {
        const uint32_t n = std::min(kBlock, req.per_pixel - j0);
        const uint32_t s0 = req.first + j0;
        for (uint32_t j = 0; j < n; ++j) r[j] = laine_karras(reverse_bits(s0 + j), g0.seed);
        float* fb = f + 5 * (size_t)j0;
        // Film x, y (the pixel centre with one sample a pixel), then lens u, v.
        for (uint32_t d = 0; d < 4; ++d) {
            if (d >= 2 && req.dims < 4) break;
            if (d < 2 && req.spp == 1) {
                for (uint32_t j = 0; j < n; ++j) u[j] = 0.5f;
            } else {
                for (uint32_t j = 0; j < n; ++j) u[j] = g0.value(t, r[j], d);
            }
            if (d == 0)
                for (uint32_t j = 0; j < n; ++j) fb[5 * j] = place(cx, lx, u[j]);
            else if (d == 1)
                for (uint32_t j = 0; j < n; ++j) fb[5 * j + 1] = place(cy, ly, u[j]);
            else
                for (uint32_t j = 0; j < n; ++j) fb[5 * j + d] = u[j];
        }
        if (req.dims < 4)
            for (uint32_t j = 0; j < n; ++j) fb[5 * j + 2] = fb[5 * j + 3] = 0.5f;
        if (req.dims >= 5) {
            for (uint32_t j = 0; j < n; ++j) fb[5 * j + 4] = g1.value(t, laine_karras(reverse_bits(s0 + j), g1.seed), 0);
        } else {
            for (uint32_t j = 0; j < n; ++j) fb[5 * j + 4] = 0.0f;
        }
        for (uint32_t j = 0; j < n; ++j) {
            ids[2 * (j0 + j)] = pixel;
            ids[2 * (j0 + j) + 1] = s0 + j;
        }
    }
}

}  // namespace

void camera_samples(const CameraSampleRequest& req, float* film, uint32_t* ids) {
    uint32_t nx, ny;
    strata(req.spp, nx, ny);
    const size_t chunk = 1024;  // pixels a work item
    size_t items = (req.pixel_count + chunk - 1) / chunk;
    parallel_for(items, req.threads, [&](size_t item, int) {
        size_t end = std::min(req.pixel_count, (item + 1) * chunk);
        for (size_t p = item * chunk; p < end; ++p) {
            uint32_t pixel = req.pixels[p];
            uint32_t px = pixel % (uint32_t)req.width, py = pixel / (uint32_t)req.width;
            // Per-pixel hashes, only those this request uses: with progressive passes a call
            // may take just one or two samples of each pixel, so these are not negligible.
            const bool sobol = req.kind == SamplerKind::Sobol;
            const uint32_t stratum_seed = !sobol && req.spp > 1 ? hash3(req.seed, pixel, 0xffffffffu) : 0;
            SobolPixel g0, g1;  // film + lens; time
            if (sobol) g0 = SobolPixel(req.seed, pixel, 0, req.dims >= 4 ? 4 : 2);
            if (sobol && req.dims >= 5) g1 = SobolPixel(req.seed, pixel, 1, 1);
            const float cx = (float)px, cy = (float)py;
            const float lx = std::nextafter((float)(px + 1), 0.0f), ly = std::nextafter((float)(py + 1), 0.0f);
            // Many samples of a pixel: in blocks, dimension by dimension, loops the compiler
            // vectorises (about 1.7x faster at 16 a call, slower below 8).
            if (sobol && req.per_pixel >= 8) {
                sobol_pixel(req, g0, g1, cx, cy, lx, ly, pixel, film + 5 * p * req.per_pixel,
                            ids + 2 * p * req.per_pixel);
                continue;
            }
            for (uint32_t j = 0; j < req.per_pixel; ++j) {
                uint32_t s = req.first + j;
                size_t o = p * req.per_pixel + j;
                float* f = film + 5 * o;
                float ox = 0.5f, oy = 0.5f;
                // Dimensions the camera does not use are not computed (a pinhole with a
                // closed shutter needs film x, y only); the ones it uses do not change.
                f[2] = f[3] = 0.5f;
                f[4] = 0.0f;
                if (req.kind == SamplerKind::Sobol) {
                    uint32_t r = g0.reversed_index(s);  // film and lens: one 4-D net
                    if (req.spp > 1) ox = g0.value(r, 0), oy = g0.value(r, 1);
                    if (req.dims >= 4) f[2] = g0.value(r, 2), f[3] = g0.value(r, 3);
                    if (req.dims >= 5) f[4] = g1.value(g1.reversed_index(s), 0);
                } else {
                    if (req.spp > 1) {
                        uint32_t k = permute(s % req.spp, req.spp, stratum_seed);
                        ox = ((float)(k % nx) + random_value(req.seed, pixel, s, 0)) / (float)nx;
                        oy = ((float)(k / nx) + random_value(req.seed, pixel, s, 1)) / (float)ny;
                    }
                    if (req.dims >= 4) f[2] = random_value(req.seed, pixel, s, 2), f[3] = random_value(req.seed, pixel, s, 3);
                    if (req.dims >= 5) f[4] = random_value(req.seed, pixel, s, 4);
                }
                f[0] = place(cx, lx, ox);
                f[1] = place(cy, ly, oy);
                ids[2 * o] = pixel;
                ids[2 * o + 1] = s;
            }
        }
    });
}

}  // namespace rt
