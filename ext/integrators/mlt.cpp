// MLT's bootstrap, chains and steps (mlt.h), over BDPT's kernel (bdpt_kernel.h) with the
// chains' values in place of the sampler's.
#include "integrators/mlt.h"

#include <algorithm>
#include <cmath>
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
    void prefetch(size_t k, uint32_t first, uint32_t last) override { chains[k].prefetch(first, last); }
};

// The strategy of chain c's proposal at its depth d: s = 0 .. d + 1, t = d + 2 - s (1 for
// d = 0, which only s = 0, t = 2 makes: rt runs no s = 1, t = 1), s from its value. The
// strategies that can add nothing are left out: s >= 2 without light subpaths (no light
// but the background), t = 1 with a lens (light tracing is for pinholes). Depth < 0 (the
// bootstrap's brightness samples): the whole BDPT estimator, every strategy, roulette on.
inline void pick_strategy(Chain& c, bool light_paths, bool pinhole) {
    if (c.depth <= 0) {
        c.strategies = 1, c.strategy = c.depth < 0 ? bdpt_detail::Strategy{} : bdpt_detail::Strategy{0, 2};
        return;
    }
    const int last = !light_paths ? 1 : pinhole ? c.depth + 1 : c.depth;  // the largest s
    c.strategies = last + 1;
    const int s = std::min((int)(c.value(bdpt_detail::kStart.strategy) * c.strategies), last);
    c.strategy = {s, c.depth + 2 - s};
}

// The keys of the random numbers: a bootstrap BDPT sample's (the brightness), a bootstrap
// path's (path j of the depth-major list: also its chain's first state), a chain's step's,
// and the chains' pick of their first states.
inline uint32_t brightness_key(uint32_t seed, uint64_t j) { return hash3(seed, (uint32_t)j, 0xb1697u); }
inline uint32_t bootstrap_key(uint32_t seed, uint64_t j) { return hash3(seed, (uint32_t)j, 0xb0075u); }
inline uint32_t step_key(uint32_t seed, uint64_t chain, uint32_t step) {
    return hash3(seed ^ 0x6d6c7400u, (uint32_t)chain, step);
}

inline double luminance(const FilmSplat& s) { return 0.2126 * s.r + 0.7152 * s.g + 0.0722 * s.b; }

// The wavefront's workers, kept from step to step (run_wavefront's keep).
struct Lanes {
    std::vector<Lane<bdpt_detail::BdptKernel>> lanes;
};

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
    lanes_ = std::make_unique<mlt_detail::Lanes>();
    light_paths_ = !kernel_->light_cdf.empty() && kernel_->light_cdf.back() > 0 && settings_.max_depth >= 2;
}

MltRender::~MltRender() = default;

// Every chain's proposal: its strategy and camera values (film x, y, lens, time) into the
// batch, then the batch traced by BDPT with the chains' own values; the camera sample's
// radiance (times the strategies) joins the light-tracing splat, and the target is their
// luminance.
void MltRender::trace(Chain* chains, size_t count, RayCounts& counts) {
    if (film_xy_.size() < 5 * count) film_xy_.resize(5 * count), radiance_.resize(3 * count);
    const double span = settings_.shutter_close - settings_.shutter_open;
    // Values that nothing reads are not drawn: the lens's when the driver traces a
    // pinhole's rays from the film position alone, the time's without a shutter interval
    // (span times any value is span times 0). A chain's values are each their own
    // dimension's, so the others are the same.
    const bool lens = !(camera_.type == LensType::Pinhole && camera_.path.empty()), moves = span != 0;
    for (size_t k = 0; k < count; ++k) {
        Chain& c = chains[k];
        c.proposed.clear();
        mlt_detail::pick_strategy(c, light_paths_, kernel_->pinhole);
        float* f = film_xy_.data() + 5 * k;
        f[0] = (float)(c.value(kCamera.film) * camera_.width);
        f[1] = (float)(c.value(kCamera.film + 1) * camera_.height);
        f[2] = lens ? c.value(kCamera.lens) : 0.5f, f[3] = lens ? c.value(kCamera.lens + 1) : 0.5f;
        f[4] = (float)(settings_.shutter_open + span * (moves ? c.value(kCamera.time) : 0.0f));
    }
    SampleBatch batch;
    batch.film = film_xy_.data();
    batch.stride = 5;
    batch.count = count;
    SampleOutputs out;
    out.radiance = radiance_.data();
    source_->chains = chains;
    // (The source's values are the chains': no lane's sampler values are drawn or kept.)
    RayCounts n = render_samples(scene_, camera_, batch, *kernel_, settings_.threads, out, &lanes_->lanes);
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

// The bootstrap: `bootstrap` BDPT samples (every strategy) give the image's brightness b;
// then `bootstrap` paths (large steps of fresh chains, each of one depth and one strategy)
// give each depth's share of b, and each chain its first state and depth, picked among them
// in proportion to their target. A quarter of the paths are spread evenly over the depths,
// the rest over the depths in proportion to the light found near them (kNear), so that a
// high max_depth does not spend most of them where there is none.
void MltRender::start(RayCounts& counts) {
    started_ = true;
    const uint32_t seed = settings_.seed;
    constexpr size_t kBatch = 4096;
    std::vector<Chain> boot;
    // The brightness: BDPT samples, whose mean luminance is the image's, with BDPT's
    // variance (a path of one strategy, times their number, spreads far more).
    const size_t nb = (size_t)settings_.bootstrap;
    double bsum = 0;
    for (size_t j0 = 0; j0 < nb; j0 += kBatch) {
        const size_t m = std::min(kBatch, nb - j0);
        boot.assign(m, Chain());
        for (size_t k = 0; k < m; ++k)
            boot[k].start(mlt_detail::brightness_key(seed, j0 + k), true), boot[k].depth = -1;
        trace(boot.data(), m, counts);
        for (size_t k = 0; k < m; ++k) bsum += boot[k].f_proposed;
    }
    b_ = bsum / (double)nb;
    const size_t depths = (size_t)std::max(1, settings_.max_depth);
    std::vector<std::vector<uint32_t>> keys(depths);  // each depth's paths (their keys)
    std::vector<std::vector<double>> fs(depths);      // and their targets
    f_sum_.assign(depths, 0.0), f_count_.assign(depths, 0.0);
    rgb_sum_.assign(depths, {0.0, 0.0, 0.0});
    rgb_sq_.assign(depths, {0.0, 0.0, 0.0});
    uint64_t next_key = 0;
    // Paths of depth d, n[d] of them, traced in batches.
    auto paths = [&](const std::vector<size_t>& n) {
        std::vector<int> which;
        for (size_t d = 0; d < depths; ++d) which.insert(which.end(), n[d], (int)d);
        for (size_t j0 = 0; j0 < which.size(); j0 += kBatch) {
            const size_t m = std::min(kBatch, which.size() - j0);
            boot.assign(m, Chain());
            for (size_t k = 0; k < m; ++k) {
                const int d = which[j0 + k];
                keys[d].push_back(mlt_detail::bootstrap_key(seed, next_key++));
                boot[k].start(keys[d].back(), true);
                boot[k].depth = d;
            }
            trace(boot.data(), m, counts);
            for (size_t k = 0; k < m; ++k) {
                fs[boot[k].depth].push_back(boot[k].f_proposed);
                add_target(boot[k]);
            }
        }
    };
    const size_t n1 = std::max<size_t>(1, (nb / 4 + depths - 1) / depths);  // a depth, evenly
    paths(std::vector<size_t>(depths, n1));
    // The rest in proportion to the light of the depths near d, (mean target of depth k)
    // kNear^|d - k|, k != d: so a depth's count does not depend on its own paths (its mean
    // stays unbiased), and the light of a depth next to lit ones is looked for.
    constexpr double kNear = 0.8;
    std::vector<double> near(depths, 0.0);  // two sweeps: from below, then from above
    double near_sum = 0, run = 0;
    for (size_t d = 1; d < depths; ++d) near[d] = run = kNear * std::max(run, f_sum_[d - 1] / f_count_[d - 1]);
    run = 0;
    for (size_t d = depths - 1; d-- > 0;) {
        run = kNear * std::max(run, f_sum_[d + 1] / f_count_[d + 1]);
        near[d] = std::max(near[d], run);
    }
    for (double v : near) near_sum += v;
    const size_t rest = nb > n1 * depths ? nb - n1 * depths : 0;
    if (near_sum > 0 && rest > 0) {
        std::vector<size_t> n2(depths);
        for (size_t d = 0; d < depths; ++d) n2[d] = (size_t)std::llround((double)rest * near[d] / near_sum);
        paths(n2);
    }
    chains_.assign(count_, Chain());
    chains_at_.assign(depths, 0);
    expected_.assign(depths, 0.0);
    // The cdf over every path, depth by depth: path j of depth d weighs f_j / (depth d's
    // paths), so that depth d's run of it is its mean target.
    std::vector<double> cdf;
    std::vector<std::pair<uint32_t, int>> of;  // each cdf entry's key and depth
    double total = 0;
    for (size_t d = 0; d < depths; ++d)
        for (size_t j = 0; j < fs[d].size(); ++j) {
            cdf.push_back(total += fs[d][j] / f_count_[d]);
            of.push_back({keys[d][j], (int)d});
        }
    if (!(total > 0) || !(b_ > 0)) {  // a black image: nothing to splat
        b_ = 0;
        return;
    }
    // Systematic resampling: chain c's pick is at (c + u0) / chains of the way through the
    // cdf, so the chains' starts together are distributed in proportion to the target, and
    // depth d, one run of the cdf, gets floor or ceil of its expected share e_d of the
    // chains (ceil with probability e_d's fraction): at least one if e_d >= 1.
    const double u0 = mlt_detail::uniform(hash3(seed, 0, 0x5e1ec7u), 0, mlt_detail::kLarge);
    for (size_t c = 0; c < count_; ++c) {
        const double u = ((double)c + u0) / (double)count_ * total;
        size_t j = (size_t)(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin());
        j = std::min(j, cdf.size() - 1);
        chains_[c].start(of[j].first, true);
        chains_[c].depth = of[j].second;
    }
    // Shuffled (Fisher-Yates by hashed values), so that a partial last step, the first
    // chains, is a random subset of them, not the first depths'.
    for (size_t c = count_ - 1; c > 0; --c) {
        const size_t r = (size_t)(mlt_detail::uniform(hash3(seed, (uint32_t)c, 0x5b0ff1eu), 0, mlt_detail::kLarge) *
                                  (double)(c + 1));
        std::swap(chains_[c], chains_[std::min(r, c)]);
    }
    for (const Chain& c : chains_) ++chains_at_[c.depth];
    for (size_t d = 0; d < depths; ++d) expected_[d] = f_sum_[d] / f_count_[d] / total * (double)count_;
    trace(chains_.data(), count_, counts);  // the first states, as the bootstrap traced them
    for (Chain& c : chains_) {
        std::swap(c.current, c.proposed);
        c.f_current = c.f_proposed;
        c.accept();
    }
}

// An independent path's target into its depth's sums (its share of b, and the brightness's
// second estimate), and its colour (depth_means).
void MltRender::add_target(const Chain& c) {
    f_sum_[c.depth] += c.f_proposed, f_count_[c.depth] += 1;
    if (!(c.f_proposed > 0)) return;
    double rgb[3] = {0, 0, 0};
    for (const FilmSplat& s : c.proposed) rgb[0] += s.r, rgb[1] += s.g, rgb[2] += s.b;
    for (int k = 0; k < 3; ++k) rgb_sum_[c.depth][k] += rgb[k], rgb_sq_[c.depth][k] += rgb[k] * rgb[k];
}

// The weight of a splat of depth d (times a / f or (1 - a) / f): depth d's light, b_d = b
// times its share (the mean target of its independent samples, the bootstrap's and the
// large steps', over the sum of those means), over its chains' share of all chains. A depth
// expected to get at least one chain has floor or ceil of e_d: over the n_d it got, so its
// light is b_d whatever its count. A rarer depth has one chain with probability e_d, none
// otherwise: over e_d (Horvitz-Thompson), so that its light is b_d on average and not lost.
double MltRender::depth_weight(int d) const {
    const double bd = b_ * (f_sum_[d] / f_count_[d]) / depth_mean_sum();
    const double share = expected_[d] >= 1 ? (double)chains_at_[d] : expected_[d];
    return bd * (double)count_ / share;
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
        std::vector<double> wd(f_sum_.size());  // each depth's, as the step starts
        for (size_t d = 0; d < wd.size(); ++d) wd[d] = chains_at_[d] ? depth_weight((int)d) : 0.0;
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
            const double w = wd[c.depth];
            weights_ += w;
            if (a > 0 && c.f_proposed > 0) add(c.proposed, w * a / c.f_proposed);
            if (a < 1) add(c.current, w * (1 - a) / c.f_current);
            if (c.large()) {  // an independent sample too
                add_target(c);
            }
            if (mlt_detail::uniform(keys[k], mlt_detail::kAcceptDim, mlt_detail::kLarge) < a) {
                std::swap(c.current, c.proposed);
                c.f_current = c.f_proposed;
                c.accept();
            } else {
                c.reject();
            }
        }
    }
    // Each mutation splats luminance w in all (its depth's weight), so the image is the
    // sums times b over the mean w a pixel: its mean luminance is b. (A step of every chain
    // splats count_ b on average, exactly but for the depths with under one chain expected;
    // a partial last step, of a random subset of the chains, splats about its share.)
    const double b = brightness();
    film.light_paths = b > 0 ? weights_ / b / ((double)W * H) : 0.0;
    return steps_total_ - steps_done_;
}

// Two unbiased estimates of the image's brightness: the bootstrap's BDPT mean b_, and the
// sum over the depths of the mean targets of their one-strategy paths (the bootstrap's and
// every large step's so far). Weighted by their numbers of samples, a BDPT sample counting
// as one path of each depth: weights of counts, not of the values' spread, which would
// favour whichever estimate has missed the rare heavy samples. The second gains a sample
// with every large step, so the brightness converges as the render goes on instead of
// staying the bootstrap's: where BDPT's light comes in rare samples of great weight, a mean
// of 10^5 of them is more often low.
double MltRender::brightness() const {
    if (!(b_ > 0)) return b_;
    double paths = 0;
    for (double n : f_count_) paths += n;
    const double wb = (double)settings_.bootstrap * (double)f_sum_.size();
    return (wb * b_ + paths * depth_mean_sum()) / (wb + paths);
}

// The sum over the depths of their independent paths' mean targets.
double MltRender::depth_mean_sum() const {
    double sum = 0;
    for (size_t d = 0; d < f_sum_.size(); ++d) sum += f_sum_[d] / f_count_[d];
    return sum;
}

}  // namespace rt
