#include "film/film.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "parallel.h"

namespace rt {

namespace {

constexpr int kMaxTaps = 64;  // per axis: radius up to 31.5 pixels

// The Gaussian's normalised profile at kSteps + 1 evenly spaced |x| in [0, r], read with
// linear interpolation: within 1e-6 of the exact weight (relative to its peak), and a
// lookup instead of an exp per tap, which was a twentieth of a path-traced render's time.
struct GaussianTable {
    static constexpr int kSteps = 1024;
    double per_step;       // kSteps / r
    double v[kSteps + 2];  // one past the end, so that |x| = r interpolates
    explicit GaussianTable(const Filter& f) : per_step(kSteps / f.radius) {
        for (int i = 0; i <= kSteps; ++i) v[i] = f.weight_of<FilterKind::Gaussian>(i / per_step);
        v[kSteps] = v[kSteps + 1] = 0;
    }
    double operator()(double x) const {
        double a = std::fabs(x) * per_step;
        if (!(a < kSteps)) return 0;
        int i = (int)a;
        double t = a - i;
        return v[i] + t * (v[i + 1] - v[i]);
    }
};

// The pixels p with centre p + 0.5 in [x - r, x + r) ... written as p in (x - r - 0.5, x + r - 0.5],
// clipped to [lo_limit, hi_limit); their weights go to w.
template <FilterKind K>
inline void taps(const Filter& f, const GaussianTable* g, double x, int lo_limit, int hi_limit, int& lo, int& n,
                 double* w) {
    int first = (int)std::floor(x - f.radius - 0.5) + 1;
    int last = (int)std::floor(x + f.radius - 0.5);
    int a = std::max(first, lo_limit), b = std::min(last, hi_limit - 1);
    n = 0;
    for (int p = a; p <= b && n < kMaxTaps; ++p)
        w[n++] = K == FilterKind::Gaussian ? (*g)(p + 0.5 - x) : f.weight_of<K>(p + 0.5 - x);
    lo = a;
}

// The samples' share of rows [band_begin, band_end) of `rows`: what film_add does, for
// those rows only, so that threads given disjoint bands add every pixel's samples in the
// same order as one thread given them all (a box run is broken where it would be then).
// index: the samples to take, in order (nullptr: all of [0, count)), count of them.
template <FilterKind K>
void splat_all(const Filter& filter, const float* film, int stride, const float* radiance, const float* aov,
               const uint32_t* index, size_t count, const FilmRows& rows, int band_begin, int band_end) {
    const int W = rows.width;
    const bool box = K == FilterKind::Box && filter.radius == 0.5;
    std::unique_ptr<GaussianTable> gauss;
    if (K == FilterKind::Gaussian) gauss = std::make_unique<GaussianTable>(filter);
    double wx[kMaxTaps], wy[kMaxTaps];
    // The box's run of consecutive samples in one pixel (a pixel's samples of a pass come
    // together, never split between calls): summed here, then added to the pixel once.
    // Adding sample by sample would chain every add on the previous one's store. A run is
    // consecutive in the whole batch, so it is the same whichever band takes it.
    double* run_acc = nullptr;
    size_t run_last = 0;  // the run's last sample
    double run[4] = {0, 0, 0, 0};
    auto flush = [&]() {
        if (run_acc)
            for (int c = 0; c < 4; ++c) run_acc[c] += run[c];
    };
    for (size_t k = 0; k < count; ++k) {
        const size_t i = index ? index[k] : k;
        const double x = film[(size_t)stride * i], y = film[(size_t)stride * i + 1];
        const float* L = radiance + 3 * i;
        // The pixel the sample lies in: its own statistics and AOVs (never splatted).
        int px = std::min(W - 1, std::max(0, (int)std::floor(x)));
        int py = (int)std::floor(y);
        bool in_rows = py >= rows.y_begin && py < rows.y_end;
        bool own = py >= band_begin && py < band_end;
        if (own && rows.stats) {
            double Y = (L[0] + L[1] + L[2]) / 3.0;
            double* s = rows.stats + 3 * ((size_t)(py - rows.y_begin) * W + px);
            s[0] += 1;
            s[1] += Y;
            s[2] += Y * Y;
        }
        if (own && rows.aov && aov) {
            const float* a = aov + 7 * i;  // integrators/whitted.h kAovFloats
            double* s = rows.aov + 8 * ((size_t)(py - rows.y_begin) * W + px);
            if (std::isfinite(a[6])) {
                for (int k = 0; k < 6; ++k) s[k] += a[k];
                s[6] += a[6];
                s[7] += 1;
            }
        }
        if (own && rows.beauty) {
            double* b = rows.beauty + 4 * ((size_t)(py - rows.y_begin) * W + px);
            b[0] += L[0], b[1] += L[1], b[2] += L[2], b[3] += 1;
        }
        if (box) {  // the classic case: weight 1 to the pixel it lies in
            if (!in_rows || !own) continue;
            double* acc = rows.accum + 4 * ((size_t)(py - rows.y_begin) * W + px);
            const bool next = run_acc && i == run_last + 1;
            run_last = i;
            if (acc != run_acc || !next) {
                flush();
                run_acc = acc;
                run[0] = L[0], run[1] = L[1], run[2] = L[2], run[3] = 1;
            } else {
                run[0] += L[0], run[1] += L[1], run[2] += L[2], run[3] += 1;
            }
            continue;
        }
        int x0, nx, y0, ny;
        taps<K>(filter, gauss.get(), y, band_begin, band_end, y0, ny, wy);
        if (ny <= 0) continue;
        taps<K>(filter, gauss.get(), x, 0, W, x0, nx, wx);
        // (R, G, B, 1) times the weight into (sum wR, wG, wB, w): a 4-wide loop the
        // compiler turns into one vector multiply-add a tap.
        const double l4[4] = {L[0], L[1], L[2], 1.0};
        for (int j = 0; j < ny; ++j) {
            double* acc = rows.accum + 4 * ((size_t)(y0 + j - rows.y_begin) * W + x0);
            const double wyj = wy[j];
            for (int k = 0; k < nx; ++k, acc += 4) {
                const double w = wx[k] * wyj;
                for (int c = 0; c < 4; ++c) acc[c] += w * l4[c];
            }
        }
    }
    flush();
}

// The samples `index` (or all) of rows [band_begin, band_end).
void splat(const Filter& filter, const float* film, int stride, const float* radiance, const float* aov,
           const uint32_t* index, size_t count, const FilmRows& rows, int band_begin, int band_end) {
    switch (filter.kind) {
        case FilterKind::Box:
            return splat_all<FilterKind::Box>(filter, film, stride, radiance, aov, index, count, rows, band_begin,
                                              band_end);
        case FilterKind::Tent:
            return splat_all<FilterKind::Tent>(filter, film, stride, radiance, aov, index, count, rows, band_begin,
                                               band_end);
        case FilterKind::Gaussian:
            return splat_all<FilterKind::Gaussian>(filter, film, stride, radiance, aov, index, count, rows, band_begin,
                                                   band_end);
        case FilterKind::Mitchell:
            return splat_all<FilterKind::Mitchell>(filter, film, stride, radiance, aov, index, count, rows, band_begin,
                                                   band_end);
    }
}

}  // namespace

void film_add(const Filter& filter, const float* film, int stride, const float* radiance, const float* aov,
              size_t count, const FilmRows& rows, int band_begin, int band_end) {
    splat(filter, film, stride, radiance, aov, nullptr, count, rows, band_begin, band_end);
}

void film_add(const Filter& filter, const float* film, int stride, const float* radiance, const float* aov,
              size_t count, const FilmRows& rows) {
    film_add(filter, film, stride, radiance, aov, count, rows, rows.y_begin, rows.y_end);
}

Film::Film(int width_, int y_begin_, int y_end_, const Filter& filter_, bool stats, bool aovs, bool beauty_)
    : width(width_), y_begin(y_begin_), y_end(y_end_), filter(filter_) {
    const size_t pixels = (size_t)width * (size_t)(y_end - y_begin);
    accum.assign(4 * pixels, 0.0);
    if (stats) this->stats.assign(3 * pixels, 0.0);
    if (aovs) aov.assign(8 * pixels, 0.0);
    if (beauty_) beauty.assign(4 * pixels, 0.0);
    light_splat.assign(3 * pixels, 0.0);
    snap_accum = accum, snap_stats = this->stats, snap_aov = aov, snap_beauty = beauty;
    snap_light_splat = light_splat;
}

FilmRows Film::rows() {
    FilmRows r;
    r.width = width;
    r.y_begin = y_begin;
    r.y_end = y_end;
    r.accum = accum.data();
    r.stats = stats.empty() ? nullptr : stats.data();
    r.aov = aov.empty() ? nullptr : aov.data();
    r.beauty = beauty.empty() ? nullptr : beauty.data();
    return r;
}

void Film::add(const float* film, int stride, const float* radiance, const float* aov_in, size_t count, int threads) {
    const FilmRows r = rows();
    const double rad = filter.radius;
    // The rows a sample at height y reaches: its own pixel's (statistics, AOVs) and its
    // filter taps' (taps() above: pixel centres within the radius).
    auto first_row = [rad](double y) { return std::min((int)std::floor(y), (int)std::floor(y - rad - 0.5) + 1); };
    auto last_row = [rad](double y) { return std::max((int)std::floor(y), (int)std::floor(y + rad - 0.5)); };
    // The rows this batch's samples reach: a batch of a later pass (more samples a pixel)
    // covers a few rows of the film, and bands over the whole film left all of it to one.
    // (The rows below are monotonic in y, so the extreme samples give them.)
    float ymin = INFINITY, ymax = -INFINITY;
    for (size_t i = 0; i < count; ++i) {
        const float y = film[(size_t)stride * i + 1];
        ymin = std::min(ymin, y), ymax = std::max(ymax, y);
    }
    if (!(ymin <= ymax)) return;  // no samples (or no finite ones)
    const int row0 = std::max(first_row(ymin), y_begin), row1 = std::min(last_row(ymax) + 1, y_end);
    if (row0 >= row1) return;  // nothing lands on the film
    const int height = row1 - row0;
    // Bands of whole rows, one work item each: a pixel's sums belong to one band, which
    // takes the samples in their order, so the sums do not depend on the thread count or
    // on where the bands fall.
    const int bands = std::max(1, std::min(height, 4 * resolve_threads(threads)));
    auto band_row = [&](int b) { return row0 + (int)((int64_t)height * (int64_t)b / bands); };
    if (bands == 1 || count < 4096) {
        parallel_for((size_t)bands, threads, [&](size_t b, int) {
            splat(filter, film, stride, radiance, aov_in, nullptr, count, r, band_row((int)b), band_row((int)b + 1));
        });
        return;
    }
    // Each band takes only the samples that reach its rows (its own pixel's, for statistics
    // and AOVs, and the filter's taps), found in one pass: every band scanning every sample
    // was a twelfth of a Whitted render. The lists keep the samples' order (slices of the
    // batch in order, each slice's entries in order), so each pixel's sums are as before.
    std::vector<int> band_of(height);
    for (int b = 0; b < bands; ++b)
        for (int y = band_row(b); y < band_row(b + 1); ++y) band_of[y - row0] = b;
    const size_t slices = (size_t)bands;
    std::vector<uint32_t>& reach = splat_reach;  // a sample's first and last band, or last < first
    if (reach.size() < 2 * count) reach.resize(2 * count);
    std::vector<size_t> counts(slices * bands, 0);  // [slice][band]
    auto slice_begin = [&](size_t c) { return count * c / slices; };
    // Each slice counts (and below, places) in its own storage, copied out once: counters
    // shared between threads' cache lines were most of this function's time.
    parallel_for(slices, threads, [&](size_t c, int) {
        std::vector<size_t> n(bands, 0);
        for (size_t i = slice_begin(c); i < slice_begin(c + 1); ++i) {
            const double y = film[(size_t)stride * i + 1];
            const int lo = std::max(first_row(y), row0), hi = std::min(last_row(y), row1 - 1);
            uint32_t* e = reach.data() + 2 * i;
            if (lo > hi) {
                e[0] = 1, e[1] = 0;
                continue;
            }
            e[0] = (uint32_t)band_of[lo - row0], e[1] = (uint32_t)band_of[hi - row0];
            for (uint32_t b = e[0]; b <= e[1]; ++b) ++n[b];
        }
        std::copy(n.begin(), n.end(), counts.begin() + c * bands);
    });
    // Band b's list: slice 0's entries of b, then slice 1's, ...
    std::vector<size_t> start(slices * bands + 1, 0), band_start(bands + 1, 0);
    size_t at = 0;
    for (int b = 0; b < bands; ++b) {
        band_start[b] = at;
        for (size_t c = 0; c < slices; ++c) start[c * bands + b] = at, at += counts[c * bands + b];
    }
    band_start[bands] = at;
    std::vector<uint32_t>& index = splat_index;
    if (index.size() < at) index.resize(at);
    parallel_for(slices, threads, [&](size_t c, int) {
        std::vector<size_t> pos(start.begin() + c * bands, start.begin() + (c + 1) * bands);
        uint32_t* out = index.data();
        for (size_t i = slice_begin(c); i < slice_begin(c + 1); ++i)
            for (uint32_t b = reach[2 * i]; b <= reach[2 * i + 1]; ++b) out[pos[b]++] = (uint32_t)i;
    });
    parallel_for((size_t)bands, threads, [&](size_t b, int) {
        splat(filter, film, stride, radiance, aov_in, index.data() + band_start[b], band_start[b + 1] - band_start[b],
              r, band_row((int)b), band_row((int)b + 1));
    });
}

namespace {

// Light-tracing contributions into the film's splat sums (rows [y_begin, y_end) of
// width pixels): each to the pixels the filter reaches from it, with the filter's weights.
template <FilterKind K>
void splat_light(const Filter& filter, const std::vector<std::vector<FilmSplat>>& chunks, int width, int y_begin,
                 int y_end, double* out) {
    std::unique_ptr<GaussianTable> gauss;
    if (K == FilterKind::Gaussian) gauss = std::make_unique<GaussianTable>(filter);
    double wx[kMaxTaps], wy[kMaxTaps];
    for (const auto& chunk : chunks)
        for (const FilmSplat& sp : chunk) {
            int x0, nx, y0, ny;
            taps<K>(filter, gauss.get(), sp.y, y_begin, y_end, y0, ny, wy);
            taps<K>(filter, gauss.get(), sp.x, 0, width, x0, nx, wx);
            for (int j = 0; j < ny; ++j)
                for (int i = 0; i < nx; ++i) {
                    const double w = wy[j] * wx[i];
                    double* o = out + 3 * ((size_t)(y0 + j - y_begin) * width + (x0 + i));
                    o[0] += w * sp.r, o[1] += w * sp.g, o[2] += w * sp.b;
                }
        }
}

}  // namespace

void Film::add_splats(const std::vector<std::vector<FilmSplat>>& chunks, double paths) {
    // As pbrt-v4 and Mitsuba splat: the filter is normalised (its weights integrate to 1,
    // so a contribution keeps its energy) and the camera's samples are reconstructed with
    // it too, so the light-traced part of an image is as smooth as the rest. (Added to the
    // one pixel it lay in, a wide filter's image had twice the variance or more where light
    // tracing carried it.) The box of radius 0.5 gives weight 1 to that one pixel.
    double* out = light_splat.data();
    switch (filter.kind) {
        case FilterKind::Box:
            splat_light<FilterKind::Box>(filter, chunks, width, y_begin, y_end, out);
            break;
        case FilterKind::Tent:
            splat_light<FilterKind::Tent>(filter, chunks, width, y_begin, y_end, out);
            break;
        case FilterKind::Gaussian:
            splat_light<FilterKind::Gaussian>(filter, chunks, width, y_begin, y_end, out);
            break;
        case FilterKind::Mitchell:
            splat_light<FilterKind::Mitchell>(filter, chunks, width, y_begin, y_end, out);
            break;
    }
    light_paths += paths;
}

void Film::snapshot() {
    std::copy(accum.begin(), accum.end(), snap_accum.begin());
    std::copy(stats.begin(), stats.end(), snap_stats.begin());
    std::copy(aov.begin(), aov.end(), snap_aov.begin());
    std::copy(beauty.begin(), beauty.end(), snap_beauty.begin());
    std::copy(light_splat.begin(), light_splat.end(), snap_light_splat.begin());
    snap_light_paths = light_paths;
}

}  // namespace rt
