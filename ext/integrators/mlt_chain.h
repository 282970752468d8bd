// One Markov chain of primary-sample-space Metropolis (Kelemen et al. 2002; pbrt-v4's
// MLTSampler): the state is a vector of uniform values X[0], X[1], ..., one a sampler
// dimension (sampling/dimensions.h numbers them), grown lazily as a path asks for more.
// A step proposes either a large step (every value fresh: an independent sample) or a
// small step (each value moved by a normal of standard deviation kSigma, wrapped onto
// [0, 1)); a value untouched for n small steps is moved once by sigma sqrt(n) when it is
// next read, and one untouched since the last accepted large step is drawn fresh (it was
// never seen, so any uniform value is its value). A rejected step restores the values the
// proposal changed (a log of them, so that a rejection touches only those).
//
// The random numbers are a pure function of (key, dimension, purpose), the key hashing
// the chain and its step count (or a bootstrap sample's index), so a chain's whole history
// depends on the seed alone, not on threads.
#pragma once
#include <cmath>
#include <cstdint>
#include <vector>

#include "film/film.h"
#include "integrators/bdpt_kernel.h"
#include "sampling/sampler.h"

namespace rt {

namespace mlt_detail {

constexpr double kSigma = 0.01;  // a small step's standard deviation (pbrt-v4's default)

// Purposes of a step's random numbers: a dimension's large-step value, its fresh value,
// the two uniforms of its small step's normal; and the step's own decisions.
enum Purpose : uint32_t { kLarge = 0, kFresh = 1, kNormal1 = 2, kNormal2 = 3 };
constexpr uint32_t kLargeStepDim = 0xfffffff0u, kAcceptDim = 0xfffffff1u;

inline float uniform(uint32_t key, uint32_t dim, uint32_t purpose) {
    return to_unit(mix32(key ^ dim_key(dim) ^ mix32(purpose + 0x632be5abu)));
}

class Chain {
  public:
    // Starts the next proposal: key names this step's random numbers.
    void start(uint32_t key, bool large_step) {
        key_ = key;
        large_ = large_step;
        ++iteration_;
        undo_.clear();
    }
    // The proposal's value of dimension dim.
    float value(uint32_t dim) {
        if (dim >= x_.size()) x_.resize(dim + 1);
        Value& v = x_[dim];
        // The iterations since v was set and since the last accepted large step, modulo
        // 2^32 (exact below 2^32 proposals a chain, where its step keys repeat anyway).
        const uint32_t it = (uint32_t)iteration_, since_large = it - (uint32_t)last_large_;
        uint32_t age = it - v.modified;
        if (age > since_large) {  // unseen since the last accepted large step
            // (At a chain's first proposal, its large step, this is the proposal's value:
            // a rejection restores what it was before.)
            if (since_large == 0) undo_.push_back({dim, v.u, v.modified});
            v.u = uniform(key_, dim, kFresh);
            v.modified = (uint32_t)last_large_;
            age = since_large;
        }
        if (age == 0) return v.u;  // already moved by this proposal
        undo_.push_back({dim, v.u, v.modified});
        if (large_) {
            v.u = uniform(key_, dim, kLarge);
        } else {
            // Box-Muller: the normal of n small steps at once.
            const double n = (double)age;
            const double u1 = 1.0 - (double)uniform(key_, dim, kNormal1), u2 = uniform(key_, dim, kNormal2);
            const double z = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
            double w = v.u + kSigma * (n == 1 ? 1.0 : std::sqrt(n)) * z;  // (sqrt(1) is 1 exactly)
            w -= std::floor(w);
            v.u = (float)w;
            if (!(v.u < 1.0f)) v.u = 0.0f;  // rounded up to 1: wrapped
        }
        v.modified = it;
        return v.u;
    }
    // Dimensions first .. last into the cache, if the chain has them.
    void prefetch(uint32_t first, uint32_t last) const {
        if (last >= x_.size()) return;
        __builtin_prefetch(&x_[first]);
        __builtin_prefetch(&x_[last]);
        __builtin_prefetch(undo_.data() + undo_.size(), 1);  // where the changes are logged
    }
    void accept() {
        if (large_) last_large_ = iteration_;
    }
    void reject() {  // the values the proposal changed, as they were (latest change last)
        for (size_t k = undo_.size(); k-- > 0;) {
            const Undo& b = undo_[k];
            x_[b.dim] = {b.u, b.modified};
        }
        undo_.clear();
        --iteration_;
    }
    bool large() const { return large_; }

    // The current state's contributions and the proposal's: (film x, y, value), and the
    // sums of their luminance (the chain's target function).
    std::vector<FilmSplat> current, proposed;
    double f_current = 0, f_proposed = 0;
    uint32_t steps = 0;  // proposals made, rejected ones included (the keys' counter)
    // The chain's path depth (segments - 1: it keeps the one it started from) and this
    // proposal's strategy, picked from its value of kStart.strategy (mlt.cpp).
    int depth = 0, strategies = 1;
    bdpt_detail::Strategy strategy;

  private:
    // A dimension's value and the iteration that last set it, modulo 2^32 (-1: never).
    // 8 bytes, so that a step's reads of a chain's values touch few cache lines: the
    // chains' values together are far larger than the caches, and each step reads every
    // chain's.
    struct Value {
        float u = 0;
        uint32_t modified = UINT32_MAX;
    };
    struct Undo {  // a value as it was before this proposal changed it
        uint32_t dim;
        float u;
        uint32_t modified;
    };
    std::vector<Value> x_;
    std::vector<Undo> undo_;  // this proposal's changes, in order
    int64_t iteration_ = -1;  // pbrt's currentIteration: a rejected proposal's is reused
    int64_t last_large_ = 0;  // the last accepted large step (the first state is one)
    uint32_t key_ = 0;
    bool large_ = true;
};

}  // namespace mlt_detail

}  // namespace rt
