// MLT's bootstrap, chains and steps (mlt.h), over BDPT's kernel (bdpt_kernel.h) with the
// chains' values in place of the sampler's.
#include "integrators/mlt.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "integrators/bdpt_kernel.h"
#include "integrators/mlt_chain.h"

namespace rt {

namespace mlt_detail {

// Each batch sample's values from its chain (sample k of a batch is chain k of the array
// being traced), and its light-tracing splats into the chain's proposal, scaled from
// BDPT's units (a splat's sum over the light subpaths, for every pixel) to a camera
// sample's (radiance at one film position).
// The splats, as the camera sample's radiance, are times the chain's strategies (n, one
// of which was picked).
struct ChainSource final : bdpt_detail::SampleSource {
    Chain* chains = nullptr;
    double per_pixel = 1;  // 1 / the image's pixels
    float value(size_t k, uint32_t dim) override { return chains[k].value(dim); }
    void splat(size_t k, float x, float y, const Vec3& c) override {
        const double w = per_pixel * chains[k].strategies;
        chains[k].proposed.push_back({x, y, c.x * w, c.y * w, c.z * w});
    }
    bdpt_detail::Strategy strategy(size_t k) override { return chains[k].strategy; }
};

// The strategy of chain c's proposal at its depth d: s = 0 .. d + 1, t = d + 2 - s (1 for
// d = 0, which only s = 0, t = 2 makes: rt runs no s = 1, t = 1), s from its value. The
// strategies that can add nothing are left out: s >= 2 without light subpaths (no light
// but the background), t = 1 with a lens (light tracing is for pinholes).
inline void pick_strategy(Chain& c, bool light_paths, bool pinhole) {
    if (c.depth == 0) {
        c.strategies = 1, c.strategy = {0, 2};
        return;
    }
    const int last = !light_paths ? 1 : pinhole ? c.depth + 1 : c.depth;  // the largest s
    c.strategies = last + 1;
    const int s = std::min((int)(c.value(bdpt_detail::kStart.strategy) * c.strategies), last);
    c.strategy = {s, c.depth + 2 - s};
}

// The keys of the random numbers: a bootstrap path's (sample j, depth d: j * depths + d;
// also its chain's first state), a chain's step's, and a chain's pick of its first state.
inline uint32_t bootstrap_key(uint32_t seed, uint64_t j) { return hash3(seed, (uint32_t)j, 0xb0075u); }
inline uint32_t step_key(uint32_t seed, uint64_t chain, uint32_t step) {
    return hash3(seed ^ 0x6d6c7400u, (uint32_t)chain, step);
}

inline double luminance(const FilmSplat& s) { return 0.2126 * s.r + 0.7152 * s.g + 0.0722 * s.b; }

}  // namespace mlt_detail

using mlt_detail::Chain;

MltRender::MltRender(const Scene& scene, const Camera& camera, const MltSettings& settings)
    : scene_(scene), camera_(camera), settings_(settings) {
    if (settings_.mutations_per_pixel < 1) throw std::invalid_argument("mlt: mutations_per_pixel must be >= 1");
    if (settings_.bootstrap < 1) throw std::invalid_argument("mlt: bootstrap must be >= 1");
    if (!(settings_.large_step >= 0 && settings_.large_step <= 1))
        throw std::invalid_argument("mlt: large_step must be within [0, 1]");
    const int64_t pixels = (int64_t)camera.width * (int64_t)camera.height;
    mutations_ = settings_.mutations_per_pixel * pixels;
    const int64_t chains = settings_.chains > 0 ? settings_.chains : MltSettings::kDefaultChains;
    count_ = (size_t)std::max<int64_t>(1, std::min(chains, mutations_));
    steps_total_ = (mutations_ + (int64_t)count_ - 1) / (int64_t)count_;
    kernel_ = std::make_unique<bdpt_detail::BdptKernel>(scene_, camera_, settings_, nullptr);
    source_ = std::make_unique<mlt_detail::ChainSource>();
    source_->per_pixel = 1.0 / (double)pixels;
    kernel_->source = source_.get();
    light_paths_ = !kernel_->light_cdf.empty() && kernel_->light_cdf.back() > 0 && settings_.max_depth >= 2;
    if (const char* e = std::getenv("RT_MLT_SIGMA")) mlt_detail::g_sigma = std::atof(e);  // EXPERIMENT
}

MltRender::~MltRender() = default;

// Every chain's proposal: its strategy and camera values (film x, y, lens, time) into the
// batch, then the batch traced by BDPT with the chains' own values; the camera sample's
// radiance (times the strategies) joins the light-tracing splat, and the target is their
// luminance.
void MltRender::trace(Chain* chains, size_t count, RayCounts& counts) {
    if (film_xy_.size() < 5 * count) film_xy_.resize(5 * count), radiance_.resize(3 * count);
    const double span = settings_.shutter_close - settings_.shutter_open;
    for (size_t k = 0; k < count; ++k) {
        Chain& c = chains[k];
        c.proposed.clear();
        mlt_detail::pick_strategy(c, light_paths_, kernel_->pinhole);
        float* f = film_xy_.data() + 5 * k;
        f[0] = (float)(c.value(kCamera.film) * camera_.width);
        f[1] = (float)(c.value(kCamera.film + 1) * camera_.height);
        f[2] = c.value(kCamera.lens), f[3] = c.value(kCamera.lens + 1);
        f[4] = (float)(settings_.shutter_open + span * c.value(kCamera.time));
    }
    SampleBatch batch;
    batch.film = film_xy_.data();
    batch.stride = 5;
    batch.count = count;
    SampleOutputs out;
    out.radiance = radiance_.data();
    source_->chains = chains;
    RayCounts n = render_samples(scene_, camera_, batch, *kernel_, settings_.threads, out);
    counts.primary += n.primary, counts.shadow += n.shadow, counts.secondary += n.secondary;
    for (size_t k = 0; k < count; ++k) {
        Chain& c = chains[k];
        const float* L = radiance_.data() + 3 * k;
        const double n = c.strategies;
        if (L[0] > 0 || L[1] > 0 || L[2] > 0)
            c.proposed.push_back({film_xy_[5 * k], film_xy_[5 * k + 1], L[0] * n, L[1] * n, L[2] * n});
        double f = 0;
        for (const FilmSplat& s : c.proposed) f += mlt_detail::luminance(s);
        c.f_proposed = std::isfinite(f) && f > 0 ? f : 0.0;
    }
}

// The bootstrap: independent samples (large steps of fresh chains), each a path of every
// depth, their mean target b_d a depth, and each chain's first state and depth picked
// among them in proportion to their target.
void MltRender::start(RayCounts& counts) {
    started_ = true;
    const uint32_t seed = settings_.seed;
    const size_t depths = (size_t)std::max(1, settings_.max_depth);
    const size_t samples = ((size_t)settings_.bootstrap + depths - 1) / depths;
    const size_t n = samples * depths;  // path j * depths + d: sample j's of depth d
    std::vector<double> cdf(n);
    f_sum_.assign(depths, 0.0), f_count_.assign(depths, (double)samples);
    constexpr size_t kBatch = 4096;
    std::vector<Chain> boot;
    double total = 0;
    for (size_t j0 = 0; j0 < n; j0 += kBatch) {
        const size_t m = std::min(kBatch, n - j0);
        boot.assign(m, Chain());
        for (size_t k = 0; k < m; ++k) {
            boot[k].start(mlt_detail::bootstrap_key(seed, j0 + k), true);
            boot[k].depth = (int)((j0 + k) % depths);
        }
        trace(boot.data(), m, counts);
        for (size_t k = 0; k < m; ++k) {
            cdf[j0 + k] = total += boot[k].f_proposed;
            f_sum_[boot[k].depth] += boot[k].f_proposed;
        }
    }
    b_ = brightness();
    chains_.assign(count_, Chain());
    if (!(total > 0)) return;  // a black image: nothing to splat
    // Systematic resampling: chain c's pick is at (c + u0) / chains of the way through the
    // cdf, so every depth (and region) gets its share of the chains to within one, while
    // the chains' starts together are still distributed in proportion to the target.
    const double u0 = mlt_detail::uniform(hash3(seed, 0, 0x5e1ec7u), 0, mlt_detail::kLarge);
    for (size_t c = 0; c < count_; ++c) {
        const double u = ((double)c + u0) / (double)count_ * total;
        size_t j = (size_t)(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin());
        j = std::min(j, n - 1);
        chains_[c].start(mlt_detail::bootstrap_key(seed, j), true);
        chains_[c].depth = (int)(j % depths);
    }
    chains_at_.assign(depths, 0);
    for (const Chain& c : chains_) ++chains_at_[c.depth];
    trace(chains_.data(), count_, counts);  // the first states, as the bootstrap traced them
    for (Chain& c : chains_) {
        std::swap(c.current, c.proposed);
        c.f_current = c.f_proposed;
        c.accept();
    }
}

int64_t MltRender::run(Film& film, int64_t steps, RayCounts& counts) {
    const int W = (int)camera_.width, H = (int)camera_.height;
    if (film.width != W || film.y_begin != 0 || film.y_end != H)
        throw std::invalid_argument("mlt: the film must hold the whole image");
    if (film.light_splat.size() < (size_t)3 * W * H) film.light_splat.assign((size_t)3 * W * H, 0.0);
    if (!started_) start(counts);
    const uint32_t seed = settings_.seed;
    auto add = [&](const std::vector<FilmSplat>& splats, double w) {
        for (const FilmSplat& s : splats) {
            const int px = std::min(std::max((int)std::floor(s.x), 0), W - 1);
            const int py = std::min(std::max((int)std::floor(s.y), 0), H - 1);
            double* o = film.light_splat.data() + 3 * ((size_t)py * W + px);
            o[0] += s.r * w, o[1] += s.g * w, o[2] += s.b * w;
        }
    };
    for (int64_t s = 0; s < steps && steps_done_ < steps_total_; ++s, ++steps_done_) {
        const bool last = steps_done_ == steps_total_ - 1;
        const size_t count = last ? (size_t)(mutations_ - (steps_total_ - 1) * (int64_t)count_) : count_;
        if (!(b_ > 0)) continue;
        std::vector<uint32_t> keys(count);
        for (size_t k = 0; k < count; ++k) {
            Chain& c = chains_[k];
            keys[k] = mlt_detail::step_key(seed, k, ++c.steps);
            c.start(keys[k],
                    mlt_detail::uniform(keys[k], mlt_detail::kLargeStepDim, mlt_detail::kLarge) < settings_.large_step);
        }
        trace(chains_.data(), count, counts);
        // Chain by chain in order on this thread: the film's sums do not depend on threads.
        for (size_t k = 0; k < count; ++k) {
            Chain& c = chains_[k];
            const double a = c.f_current > 0 ? std::min(1.0, c.f_proposed / c.f_current) : 1.0;
            // Depth d's splats times b_d / (its share of the chains): each depth's light is its
            // own brightness, however many chains it drew.
            const double bd = f_sum_[c.depth] / f_count_[c.depth];
            const double wd = bd * (double)count_ / (double)chains_at_[c.depth];
            if (a > 0 && c.f_proposed > 0) add(c.proposed, wd * a / c.f_proposed);
            if (a < 1) add(c.current, wd * (1 - a) / c.f_current);
            if (c.large()) f_sum_[c.depth] += c.f_proposed, f_count_[c.depth] += 1;  // an independent sample too
            if (mlt_detail::uniform(keys[k], mlt_detail::kAcceptDim, mlt_detail::kLarge) < a) {
                std::swap(c.current, c.proposed);
                c.f_current = c.f_proposed;
                c.accept();
            } else {
                c.reject();
            }
        }
    }
    // The mutations made so far, a pixel: the image is b / that times the sums, b the sum
    // over depths of the mean target of the bootstrap's samples and of every large step's
    // proposal at that depth.
    const int64_t done = std::min(mutations_, steps_done_ * (int64_t)count_);
    const double b = brightness();
    (void)b;
    film.light_paths = (double)done / ((double)W * H);
    return steps_total_ - steps_done_;
}

}  // namespace rt
