// Metropolis light transport (integrator='mlt', gr-api.md section 4): Kelemen et al.'s
// primary-sample-space Metropolis (2002) over the bidirectional estimator (bdpt.h), as
// pbrt-v4's MLTIntegrator: a path of depth d (d + 1 segments, d < max_depth) is made by one
// strategy of the n = d + 2 that can make it (n = 1 for d = 0: s = 0, t = 2), s picked by
// the sample's value of kStart.strategy, t = n - s: a camera subpath of exactly t vertices
// and a light subpath of exactly s, without Russian roulette (BdptKernel's fixed strategy,
// SampleSource::strategy), its one contribution times its MIS weight times n. The target
// is that contribution's luminance.
//
//   bootstrap  `bootstrap` BDPT samples (every strategy, Russian roulette) give the
//              image's brightness b, their mean luminance; then `bootstrap` paths of one
//              depth and one strategy each (a quarter spread evenly over the depths, the
//              rest where light was found near them) give each depth's share of b (their
//              mean target over the sum of those means) and each chain its first state and
//              depth, picked among them in proportion to the target (systematic resampling:
//              so the chains start in their stationary distribution, and a depth gets
//              floor or ceil of its expected share of the chains)
//   chains     `chains` Markov chains, run in lockstep: a step is one proposal of every
//              chain (each at its own depth), traced together as one batch of the wavefront
//              driver (driver.h), each chain's values read through BdptKernel's SampleSource
//   mutations  a proposal is a large step (an independent sample, whose target also goes
//              into its depth's share) with probability `large_step`, else a small one
//              (mlt_chain.h); both the current state and the proposal are splatted,
//              weighted by the acceptance probability a and 1 - a (expected values), then
//              the proposal is accepted with probability a
//
// A splat of depth d is weighted by b_d (b times its share) over its chains' share of all
// chains (MltRender::depth_weight), so that each depth's light is b_d however many chains
// it drew; the film's pixel is the sum of what was splatted into it times b over the
// weights splatted a pixel (Film::light_splat, light_paths), so the image's mean luminance
// is b. That b is the bootstrap's BDPT mean combined with the depths' mean targets (the
// bootstrap's paths and every large step so far), by their numbers of samples
// (MltRender::brightness): it converges as the render goes on. Splats go to the pixel they
// fall in (a box filter), whatever the render's filter. Every chain's random numbers are its own (seeded by the seed,
// the chain and the step), and the splats are added chain by chain in a fixed order on one thread: the image is the
// same at any thread count.
#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "cameras/camera.h"
#include "film/film.h"
#include "integrators/bdpt.h"
#include "scene.h"

namespace rt {

// The estimator's settings (max_depth, seed, threads, lights, ...) and the chains'.
struct MltSettings : BdptSettings {
    int64_t mutations_per_pixel = 1;
    double large_step = 0.3;     // the probability of a large step
    int64_t bootstrap = 100000;  // samples of the bootstrap pass
    int64_t chains = 0;          // 0: kDefaultChains; at most one a mutation
    double shutter_open = 0, shutter_close = 0;
    static constexpr int64_t kDefaultChains = 1024;
};

namespace mlt_detail {
class Chain;
struct ChainSource;
struct Lanes;
}  // namespace mlt_detail
namespace bdpt_detail {
struct BdptKernel;
}

// A render's chains, kept from call to call (so a render can go in rounds, each ending
// with a snapshot of the film). The first call runs the bootstrap.
class MltRender {
  public:
    MltRender(const Scene& scene, const Camera& camera, const MltSettings& settings);
    ~MltRender();
    // Steps of every chain (the last one partial: mutations_per_pixel * pixels mutations in
    // all) into `film`, which must hold the whole image; returns the steps left.
    int64_t run(Film& film, int64_t steps, RayCounts& counts);
    int64_t steps_total() const { return steps_total_; }
    int64_t steps_done() const { return steps_done_; }
    // The image's mean luminance b so far: the bootstrap's BDPT samples' mean and the
    // one-strategy paths' (depth_means), weighted by their numbers.
    double brightness() const;
    // Each depth's mean colour (r, g, b) of its paths of one strategy so far, the
    // bootstrap's and the large steps' (their luminance is the depth's mean target): their
    // sum over the depths is an estimate of the image's mean, independent of BDPT's.
    // squares: the mean of each channel's square instead (for their variance).
    std::vector<std::array<double, 3>> depth_means(bool squares = false) const {
        std::vector<std::array<double, 3>> m(rgb_sum_.size());
        const auto& sums = squares ? rgb_sq_ : rgb_sum_;
        for (size_t d = 0; d < m.size(); ++d)
            for (int c = 0; c < 3; ++c) m[d][c] = f_count_[d] > 0 ? sums[d][c] / f_count_[d] : 0.0;
        return m;
    }
    const std::vector<double>& depth_paths() const { return f_count_; }
    size_t chains() const { return count_; }

  private:
    void start(RayCounts& counts);
    void trace(mlt_detail::Chain* chains, size_t count, RayCounts& counts);  // their proposals
    double depth_weight(int d) const;
    double depth_mean_sum() const;
    void add_target(const mlt_detail::Chain& c);
    const Scene& scene_;
    const Camera& camera_;
    MltSettings settings_;
    std::unique_ptr<bdpt_detail::BdptKernel> kernel_;
    std::unique_ptr<mlt_detail::ChainSource> source_;
    std::unique_ptr<mlt_detail::Lanes> lanes_;  // the wavefront's workers, kept from step to step
    std::vector<mlt_detail::Chain> chains_;
    std::vector<float> film_xy_, radiance_;
    int64_t mutations_ = 0, steps_total_ = 0, steps_done_ = 0;
    size_t count_ = 0;                                     // chains
    bool light_paths_ = false;                             // light subpaths can start (s >= 2 strategies)
    std::vector<int64_t> chains_at_;                       // chains at each depth
    std::vector<double> expected_;                         // chains each depth was expected to get (e_d)
    double b_ = 0;                                         // the bootstrap's BDPT samples' mean luminance
    std::vector<double> f_sum_, f_count_;                  // targets of the independent paths, by depth
    std::vector<std::array<double, 3>> rgb_sum_, rgb_sq_;  // and their colours (and squares)
    bool started_ = false;
    double weights_ = 0;  // the weights of the mutations splatted so far (depth_weight)
};

}  // namespace rt
