// The camera dimensions of many samples at once (raytracer/sampling/samplers.py calls this
// through _core.camera_samples; samplers.camera_samples_reference is the same definition in
// numpy, checked bit for bit by the tests). Per sample, 5 floats: film x, y in pixels, lens
// u, v and time u in [0, 1) (Python maps that onto the shutter interval).
//
// Film position within pixel (px, py):
//   spp == 1            the centre (the classic look), whichever sampler
//   sobol               (u0, u1) of the pixel's Owen-scrambled Sobol sample
//   stratified          stratum k = permute(s, spp, hash(seed, pixel)) of the nx x ny grid
//                       (strata(spp)), jittered by (u0, u1)
// The offset is added to the exact integer corner last and kept below the next pixel's
// corner (float rounding could otherwise carry px + 0.99999997 to px + 1).
#pragma once
#include <cstddef>
#include <cstdint>

#include "sampling/sampler.h"

namespace rt {

struct CameraSampleRequest {
    SamplerKind kind = SamplerKind::Sobol;
    uint32_t seed = 0;
    int width = 1;
    uint32_t spp = 1;                  // the pixel's full sample budget (sets the strata)
    const uint32_t* pixels = nullptr;  // pixel indices y * width + x
    size_t pixel_count = 0;
    uint32_t first = 0, per_pixel = 1;  // sample indices first .. first + per_pixel - 1 of each
    int dims = 5;                       // 2: film only (lens 0.5, 0.5 and time 0 written), 4: film and lens, 5: all
    int threads = 0;                    // camera_samples only
};

// Writes pixel_count * per_pixel samples, pixel-major: film (5 floats) and ids (pixel, sample).
void camera_samples(const CameraSampleRequest& req, float* film, uint32_t* ids);
// Samples [o_begin, o_end) of the request (o = pixel * per_pixel + j, as camera_samples
// numbers them) into film and ids from their start, on the calling thread: the values are
// camera_samples's, whatever the range.
void camera_samples_range(const CameraSampleRequest& req, size_t o_begin, size_t o_end, float* film, uint32_t* ids);

// nx x ny strata with nx * ny = spp, nx the largest divisor of spp not above sqrt(spp).
void strata(uint32_t spp, uint32_t& nx, uint32_t& ny);

}  // namespace rt
