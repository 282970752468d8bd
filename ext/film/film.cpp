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
template <FilterKind K>
void splat_all(const Filter& filter, const float* film, int stride, const float* radiance, const float* aov,
               size_t count, const FilmRows& rows, int band_begin, int band_end) {
    const int W = rows.width;
    const bool box = K == FilterKind::Box && filter.radius == 0.5;
    std::unique_ptr<GaussianTable> gauss;
    if (K == FilterKind::Gaussian) gauss = std::make_unique<GaussianTable>(filter);
    double wx[kMaxTaps], wy[kMaxTaps];
    // The box's run of consecutive samples in one pixel (a pixel's samples of a pass come
    // together, never split between calls): summed here, then added to the pixel once.
    // Adding sample by sample would chain every add on the previous one's store.
    double* run_acc = nullptr;
    double run[4] = {0, 0, 0, 0};
    auto flush = [&]() {
        if (run_acc)
            for (int c = 0; c < 4; ++c) run_acc[c] += run[c];
    };
    for (size_t i = 0; i < count; ++i) {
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
        if (box) {  // the classic case: weight 1 to the pixel it lies in
            if (!in_rows) continue;
            if (!own) {  // another band's pixel: it ends this run, as it would on one thread
                flush();
                run_acc = nullptr;
                continue;
            }
            double* acc = rows.accum + 4 * ((size_t)(py - rows.y_begin) * W + px);
            if (acc != run_acc) {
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

}  // namespace

void film_add(const Filter& filter, const float* film, int stride, const float* radiance, const float* aov,
              size_t count, const FilmRows& rows, int band_begin, int band_end) {
    switch (filter.kind) {
        case FilterKind::Box:
            return splat_all<FilterKind::Box>(filter, film, stride, radiance, aov, count, rows, band_begin, band_end);
        case FilterKind::Tent:
            return splat_all<FilterKind::Tent>(filter, film, stride, radiance, aov, count, rows, band_begin, band_end);
        case FilterKind::Gaussian:
            return splat_all<FilterKind::Gaussian>(filter, film, stride, radiance, aov, count, rows, band_begin,
                                                   band_end);
        case FilterKind::Mitchell:
            return splat_all<FilterKind::Mitchell>(filter, film, stride, radiance, aov, count, rows, band_begin,
                                                   band_end);
    }
}

void film_add(const Filter& filter, const float* film, int stride, const float* radiance, const float* aov,
              size_t count, const FilmRows& rows) {
    film_add(filter, film, stride, radiance, aov, count, rows, rows.y_begin, rows.y_end);
}

Film::Film(int width_, int y_begin_, int y_end_, const Filter& filter_, bool stats, bool aovs)
    : width(width_), y_begin(y_begin_), y_end(y_end_), filter(filter_) {
    const size_t pixels = (size_t)width * (size_t)(y_end - y_begin);
    accum.assign(4 * pixels, 0.0);
    if (stats) this->stats.assign(3 * pixels, 0.0);
    if (aovs) aov.assign(8 * pixels, 0.0);
    snap_accum = accum, snap_stats = this->stats, snap_aov = aov;
}

FilmRows Film::rows() {
    FilmRows r;
    r.width = width;
    r.y_begin = y_begin;
    r.y_end = y_end;
    r.accum = accum.data();
    r.stats = stats.empty() ? nullptr : stats.data();
    r.aov = aov.empty() ? nullptr : aov.data();
    return r;
}

void Film::add(const float* film, int stride, const float* radiance, const float* aov_in, size_t count, int threads) {
    const FilmRows r = rows();
    const int height = y_end - y_begin;
    // Bands of whole rows, one work item each: a pixel's sums belong to one band, which
    // takes the samples in their order, so the sums do not depend on the thread count.
    const int bands = std::max(1, std::min(height, 4 * resolve_threads(threads)));
    parallel_for((size_t)bands, threads, [&](size_t b, int) {
        const int lo = y_begin + (int)((int64_t)height * (int64_t)b / bands);
        const int hi = y_begin + (int)((int64_t)height * (int64_t)(b + 1) / bands);
        film_add(filter, film, stride, radiance, aov_in, count, r, lo, hi);
    });
}

void Film::snapshot() {
    std::copy(accum.begin(), accum.end(), snap_accum.begin());
    std::copy(stats.begin(), stats.end(), snap_stats.begin());
    std::copy(aov.begin(), aov.end(), snap_aov.begin());
}

}  // namespace rt
