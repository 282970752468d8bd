// A photon map for the photon-mapping integrator: photons stored in a balanced kd-tree laid
// out implicitly in one array (pbrt-v3 / Jensen style), and k-nearest-neighbour queries for
// density estimation.
//
// Layout: build() reorders the photons so that the node of a range [lo, hi) is the photon at
// mid = (lo + hi) / 2, its left subtree [lo, mid) and its right subtree [mid + 1, hi), split on
// axis_[mid] (the widest axis of the range's bounds). A range of at most kLeaf photons is a
// leaf, left unsorted and scanned straight through (cheaper than descending 3 more levels).
// No per-node allocation, no pointers: the photons themselves are the tree, plus one byte a
// photon for the axis.
#pragma once
#include <cstdint>
#include <vector>

#include "math.h"

namespace rt {

struct Photon {
    Vec3 p;      // position
    Vec3 power;  // flux, RGB
    Vec3 wi;     // unit direction it came from (pointing away from the surface)
};

class PhotonMap {
  public:
    // O(n log n): std::nth_element median splits. Throws std::length_error past 2^32 - 1 photons
    // (indices are uint32_t). The photons are reordered; photons() is that order.
    void build(std::vector<Photon> photons);
    size_t size() const { return photons_.size(); }
    const std::vector<Photon>& photons() const { return photons_; }

    // The (at most k) photons nearest to x with squared distance <= max_r2, as indices into
    // photons(), written to `out` in order of increasing distance (ties by index, so the answer
    // does not depend on the traversal). r2 is the squared radius of the ball known to hold
    // exactly out.size() photons, the one a density estimate divides by: the k-th distance
    // when k photons were found, otherwise max_r2 (fewer than k photons lie in the whole search
    // ball; with max_r2 = inf that is inf). k <= 0 gives nothing and r2 = 0.
    // Const and thread-safe. The bounded max-heap of the search is a per-thread buffer that
    // only grows, so a caller that reuses `out` (capacity >= k) makes no allocation per query
    // once each thread has run one query with this k.
    void knn(const Vec3& x, int k, double max_r2, std::vector<uint32_t>& out, double& r2) const;

  private:
    static constexpr size_t kLeaf = 8;
    void build_range(size_t lo, size_t hi);
    std::vector<Photon> photons_;
    std::vector<uint8_t> axis_;  // split axis of the node at each index
};

}  // namespace rt
