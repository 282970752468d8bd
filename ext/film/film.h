// The film: samples splatted into per-pixel sums. A sample at film position (x, y) adds
// w * L and w to every pixel whose centre c has c - r <= x < c + r in both axes (half-open,
// so a box of radius 0.5 gives each sample to exactly the pixel it lies in), w the
// filter's weight of the offset. Pixel = sum(w L) / sum(w). Samples are added in the order
// given, one thread, so the float sums are the same whatever thread count traced them
// (with the box of radius 0.5, a run of samples in one pixel is summed first and added
// once: the caller keeps a pixel's samples of a pass in one call, so runs are fixed too).
#pragma once
#include <cstddef>
#include <cstdint>

#include "film/filter.h"

namespace rt {

struct FilmRows {
    int width = 0;
    int y_begin = 0, y_end = 0;  // the image rows these buffers hold
    double* accum = nullptr;     // (rows, width, 4): sum w R, w G, w B, sum w
    double* stats = nullptr;     // optional (rows, width, 3): n, sum Y, sum Y^2 of the pixel's own samples
    double* aov = nullptr;       // optional (rows, width, 8): albedo, normal, depth sums, hit count
};

// film: `stride` floats a sample, x and y first; radiance 3 floats a sample; aov (optional)
// kAovFloats a sample (integrators/whitted.h).
void film_add(const Filter& filter, const float* film, int stride, const float* radiance, const float* aov,
              size_t count, const FilmRows& rows);

}  // namespace rt
