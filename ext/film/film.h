// The film: samples splatted into per-pixel sums. A sample at film position (x, y) adds
// w * L and w to every pixel whose centre c has c - r <= x < c + r in both axes (half-open,
// so a box of radius 0.5 gives each sample to exactly the pixel it lies in), w the
// filter's weight of the offset. Pixel = sum(w L) / sum(w). Each pixel takes the samples in
// the order given (Film::add deals bands of rows to threads, each pixel's sums one band's),
// so the float sums are the same whatever thread count traced or splatted them (with the
// box of radius 0.5, a run of samples in one pixel is summed first and added once: the
// caller keeps a pixel's samples of a pass in one call, so runs are fixed too).
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "film/filter.h"

namespace rt {

// A contribution splatted at an arbitrary film position (BDPT's light tracing).
struct FilmSplat {
    float x, y;
    double r, g, b;
};

struct FilmRows {
    int width = 0;
    int y_begin = 0, y_end = 0;  // the image rows these buffers hold
    double* accum = nullptr;     // (rows, width, 4): sum w R, w G, w B, sum w
    double* stats = nullptr;     // optional (rows, width, 3): n, sum Y, sum Y^2 of the pixel's own samples
    double* aov = nullptr;       // optional (rows, width, 8): albedo, normal, depth sums, hit count
    // optional (rows, width, 4): sum R, G, B, n of the pixel's own samples, a box-filtered
    // beauty beside the filtered one: what the denoiser reads (raytracer/denoise.py), which
    // needs each pixel's noise to be its own (a wider filter correlates neighbours' noise).
    double* beauty = nullptr;
};

// film: `stride` floats a sample, x and y first; radiance 3 floats a sample; aov (optional)
// kAovFloats a sample (integrators/common.h).
void film_add(const Filter& filter, const float* film, int stride, const float* radiance, const float* aov,
              size_t count, const FilmRows& rows);
// The same for rows [band_begin, band_end) of `rows` only: the sums of those rows come out
// exactly as film_add over all rows would leave them.
void film_add(const Filter& filter, const float* film, int stride, const float* radiance, const float* aov,
              size_t count, const FilmRows& rows, int band_begin, int band_end);

// The film a render splats into, held by the core: image rows [y_begin, y_end) (a band of
// the image and the rows its filter reaches), float64 sums as FilmRows lays them out, the
// statistics and AOV sums when asked for, and a snapshot of them all taken at the end of
// each pass (what previews and an interrupted render show). `beauty`: also the box-filtered
// beauty (FilmRows::beauty).
class Film {
  public:
    Film(int width, int y_begin, int y_end, const Filter& filter, bool stats, bool aovs, bool beauty = false);
    const int width, y_begin, y_end;
    const Filter filter;
    std::vector<double> accum, stats, aov, beauty;                      // live: empty when not kept
    std::vector<double> snap_accum, snap_stats, snap_aov, snap_beauty;  // at the last snapshot()
    // Splats samples as film_add does, over `threads` threads in bands of rows.
    void add(const float* film, int stride, const float* radiance, const float* aov, size_t count, int threads);
    void snapshot();
    FilmRows rows();
    // Light tracing (BDPT's t = 1): contributions at any film position, each added to the
    // pixels the filter reaches from it with the filter's weights, chunk by chunk in the
    // order given (the same sums at any thread count), and `paths` more light subpaths traced. A pixel's image is
    // sum(w L) / sum(w) + splat / light_paths.
    void add_splats(const std::vector<std::vector<FilmSplat>>& chunks, double paths);
    std::vector<double> light_splat, snap_light_splat;  // (rows, width, 3)
    double light_paths = 0, snap_light_paths = 0;
    // A batch's samples between tracing and splatting (integrators/batch.h), kept from batch
    // to batch: fresh buffers would be page-faulted and zeroed by the kernel every time.
    std::vector<float> batch_film, batch_radiance, batch_aov;
    std::vector<std::vector<FilmSplat>> batch_splats;  // a batch's light-tracing splats, chunk by chunk
    std::vector<uint32_t> splat_reach, splat_index;    // add()'s bands of samples, kept likewise
};

}  // namespace rt
