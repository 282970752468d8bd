#include "integrators/photon_map.h"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <utility>

namespace rt {

namespace {
inline double dist2(const Vec3& a, const Vec3& b) {
    Vec3 d = a - b;
    return dot(d, d);
}
}  // namespace

void PhotonMap::build(std::vector<Photon> photons) {
    if (photons.size() > std::numeric_limits<uint32_t>::max())
        throw std::length_error("photon map: more than 2^32 - 1 photons");
    photons_ = std::move(photons);
    axis_.assign(photons_.size(), 0);
    build_range(0, photons_.size());
}

// Each level costs O(n) (bounds + nth_element) and there are log2(n / kLeaf) levels.
void PhotonMap::build_range(size_t lo, size_t hi) {
    while (hi - lo > kLeaf) {
        Bounds3 b;
        for (size_t i = lo; i < hi; ++i) b.extend(photons_[i].p);
        Vec3 e = b.hi - b.lo;
        int axis = (e.x >= e.y && e.x >= e.z) ? 0 : (e.y >= e.z ? 1 : 2);
        size_t mid = lo + (hi - lo) / 2;
        std::nth_element(photons_.begin() + lo, photons_.begin() + mid, photons_.begin() + hi,
                         [axis](const Photon& a, const Photon& c) { return a.p[axis] < c.p[axis]; });
        axis_[mid] = (uint8_t)axis;
        build_range(lo, mid);  // recursion depth log2(n); the right half loops
        lo = mid + 1;
    }
}

void PhotonMap::knn(const Vec3& x, int k, double max_r2, std::vector<uint32_t>& out, double& r2) const {
    out.clear();
    r2 = 0;
    if (k <= 0) return;
    // Max-heap of (squared distance, index) pairs: front() is the worst candidate kept, and the
    // pair order breaks ties by index. It lives in a per-thread buffer that only ever grows, so
    // a query allocates nothing once its thread has seen a k this large.
    thread_local std::vector<std::pair<double, uint32_t>> heap;
    heap.clear();
    heap.reserve((size_t)k);
    double bound = max_r2;  // squared radius still worth searching
    auto consider = [&](uint32_t i) {
        std::pair<double, uint32_t> c{dist2(photons_[i].p, x), i};
        if (!(c.first <= bound)) return;
        if (heap.size() < (size_t)k) {
            heap.push_back(c);
            std::push_heap(heap.begin(), heap.end());
        } else {
            if (!(c < heap.front())) return;  // same distance, later index: keep the old one
            std::pop_heap(heap.begin(), heap.end());
            heap.back() = c;
            std::push_heap(heap.begin(), heap.end());
        }
        if (heap.size() == (size_t)k) bound = std::min(bound, heap.front().first);
    };

    // Depth-first, near side first; a far subtree waits on a fixed stack with the squared
    // distance to its splitting plane, a lower bound for everything in it. A balanced tree of
    // < 2^32 photons is at most 32 levels deep, one pending far side a level.
    struct Pending {
        size_t lo, hi;
        double plane2;
    };
    Pending stack[64];
    int top = 0;
    stack[top++] = {0, photons_.size(), 0.0};
    while (top > 0) {
        Pending n = stack[--top];
        if (n.plane2 > bound) continue;
        while (n.hi > n.lo) {
            if (n.hi - n.lo <= kLeaf) {  // a small subtree: a straight scan beats descending it
                for (size_t i = n.lo; i < n.hi; ++i) consider((uint32_t)i);
                break;
            }
            size_t mid = n.lo + (n.hi - n.lo) / 2;
            consider((uint32_t)mid);
            int axis = axis_[mid];
            double diff = x[axis] - photons_[mid].p[axis];
            Pending near = diff < 0 ? Pending{n.lo, mid, 0.0} : Pending{mid + 1, n.hi, 0.0};
            Pending far = diff < 0 ? Pending{mid + 1, n.hi, diff * diff} : Pending{n.lo, mid, diff * diff};
            if (far.hi > far.lo && far.plane2 <= bound) stack[top++] = far;
            n = near;
        }
    }
    std::sort_heap(heap.begin(), heap.end());  // ascending (distance, index)
    out.resize(heap.size());
    for (size_t j = 0; j < heap.size(); ++j) out[j] = heap[j].second;
    r2 = heap.size() == (size_t)k ? heap.back().first : max_r2;
}

}  // namespace rt
