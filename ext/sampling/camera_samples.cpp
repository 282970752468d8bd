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

// The Sobol sampler over samples [o_begin, o_end) of the request (pixel-major) into film
// and ids (the range's first sample first), in blocks
// of 64, one dimension at a time across the block: plain loops over arrays that the compiler
// vectorises (the table lookups become gathers), whether a pixel takes one sample or many.
// Per sample it computes exactly sobol_value's values (SobolGroup in sampling/sampler.h).
void sobol_samples(const CameraSampleRequest& req, size_t o_begin, size_t o_end, float* film, uint32_t* ids) {
    const SobolTables& t = sobol_tables();
    constexpr size_t kBlock = 64;
    uint32_t pix[kBlock], smp[kBlock], gs[kBlock], r[kBlock];
    float cx[kBlock], cy[kBlock], lx[kBlock], ly[kBlock], u[kBlock];
    const bool centre = req.spp == 1;
    size_t p = o_begin / req.per_pixel, last = (size_t)-1;
    uint32_t j = (uint32_t)(o_begin % req.per_pixel);
    uint32_t c_pix = 0, c_gs = 0;
    float c_cx = 0, c_cy = 0, c_lx = 0, c_ly = 0;
    for (size_t o0 = o_begin; o0 < o_end; o0 += kBlock) {
        const size_t n = std::min(kBlock, o_end - o0);
        for (size_t k = 0; k < n; ++k) {  // which pixel and sample each slot is (scalar)
            if (p != last) {              // the per-pixel values, once for each pixel
                last = p;
                uint32_t pixel = req.pixels[p];
                uint32_t px = pixel % (uint32_t)req.width, py = pixel / (uint32_t)req.width;
                c_pix = pixel, c_gs = hash3(req.seed, pixel, 0);
                c_cx = (float)px, c_cy = (float)py;
                c_lx = std::nextafter((float)(px + 1), 0.0f), c_ly = std::nextafter((float)(py + 1), 0.0f);
            }
            pix[k] = c_pix, gs[k] = c_gs;
            smp[k] = req.first + j;
            cx[k] = c_cx, cy[k] = c_cy, lx[k] = c_lx, ly[k] = c_ly;
            if (++j == req.per_pixel) j = 0, ++p;
        }
        float* f = film + 5 * (o0 - o_begin);
        for (size_t k = 0; k < n; ++k) r[k] = laine_karras(reverse_bits(smp[k]), gs[k]);
        for (uint32_t d = 0; d < 4; ++d) {
            if (d >= 2 && req.dims < 4) {
                for (size_t k = 0; k < n; ++k) f[5 * k + d] = 0.5f;
                continue;
            }
            if (d < 2 && centre) {
                for (size_t k = 0; k < n; ++k) u[k] = 0.5f;
            } else {
                for (size_t k = 0; k < n; ++k) u[k] = sobol_group_value(t, r[k], gs[k], d);
            }
            if (d == 0)
                for (size_t k = 0; k < n; ++k) f[5 * k] = place(cx[k], lx[k], u[k]);
            else if (d == 1)
                for (size_t k = 0; k < n; ++k) f[5 * k + 1] = place(cy[k], ly[k], u[k]);
            else
                for (size_t k = 0; k < n; ++k) f[5 * k + d] = u[k];
        }
        if (req.dims >= 5) {  // time: dimension 0 of group 1
            for (size_t k = 0; k < n; ++k) gs[k] = hash3(req.seed, pix[k], 1);
            for (size_t k = 0; k < n; ++k) r[k] = laine_karras(reverse_bits(smp[k]), gs[k]);
            for (size_t k = 0; k < n; ++k) f[5 * k + 4] = sobol_group_value(t, r[k], gs[k], 0);
        } else {
            for (size_t k = 0; k < n; ++k) f[5 * k + 4] = 0.0f;
        }
        uint32_t* id = ids + 2 * (o0 - o_begin);
        for (size_t k = 0; k < n; ++k) id[2 * k] = pix[k], id[2 * k + 1] = smp[k];
    }
}

// The stratified sampler, one sample at a time.
void stratified_samples(const CameraSampleRequest& req, size_t o_begin, size_t o_end, float* film, uint32_t* ids) {
    uint32_t nx, ny;
    strata(req.spp, nx, ny);
    size_t last = (size_t)-1;
    uint32_t pixel = 0, stratum_seed = 0;
    float cx = 0, cy = 0, lx = 0, ly = 0;
    for (size_t o = o_begin; o < o_end; ++o) {
        const size_t p = o / req.per_pixel;
        if (p != last) {  // the per-pixel values, once for each pixel
            last = p;
            pixel = req.pixels[p];
            uint32_t px = pixel % (uint32_t)req.width, py = pixel / (uint32_t)req.width;
            stratum_seed = req.spp > 1 ? hash3(req.seed, pixel, 0xffffffffu) : 0;
            cx = (float)px, cy = (float)py;
            lx = std::nextafter((float)(px + 1), 0.0f), ly = std::nextafter((float)(py + 1), 0.0f);
        }
        uint32_t s = req.first + (uint32_t)(o % req.per_pixel);
        float* f = film + 5 * (o - o_begin);
        float ox = 0.5f, oy = 0.5f;
        // Dimensions the camera does not use are not computed (a pinhole with a closed
        // shutter needs film x, y only); the ones it uses do not change.
        f[2] = f[3] = 0.5f;
        f[4] = 0.0f;
        if (req.spp > 1) {
            uint32_t k = permute(s % req.spp, req.spp, stratum_seed);
            ox = ((float)(k % nx) + random_value(req.seed, pixel, s, 0)) / (float)nx;
            oy = ((float)(k / nx) + random_value(req.seed, pixel, s, 1)) / (float)ny;
        }
        if (req.dims >= 4) f[2] = random_value(req.seed, pixel, s, 2), f[3] = random_value(req.seed, pixel, s, 3);
        if (req.dims >= 5) f[4] = random_value(req.seed, pixel, s, 4);
        f[0] = place(cx, lx, ox);
        f[1] = place(cy, ly, oy);
        uint32_t* id = ids + 2 * (o - o_begin);
        id[0] = pixel;
        id[1] = s;
    }
}

}  // namespace

void camera_samples_range(const CameraSampleRequest& req, size_t o_begin, size_t o_end, float* film, uint32_t* ids) {
    if (req.kind == SamplerKind::Sobol)
        sobol_samples(req, o_begin, o_end, film, ids);
    else
        stratified_samples(req, o_begin, o_end, film, ids);
}

void camera_samples(const CameraSampleRequest& req, float* film, uint32_t* ids) {
    const size_t chunk = 1024;  // pixels a work item
    size_t items = (req.pixel_count + chunk - 1) / chunk;
    parallel_for(items, req.threads, [&](size_t item, int) {
        size_t o_begin = item * chunk * req.per_pixel,
               o_end = std::min(req.pixel_count, (item + 1) * chunk) * req.per_pixel;
        camera_samples_range(req, o_begin, o_end, film + 5 * o_begin, ids + 2 * o_begin);
    });
}

}  // namespace rt
