#include "integrators/photon_map.h"

#include <algorithm>
#include <limits>
#include <stdexcept>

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

// Each level costs O(n) (bounds + nth_element) and there are log2(n) levels.
void PhotonMap::build_range(size_t lo, size_t hi) {
    while (hi - lo > 1) {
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
    // Max-heap on (distance, index): out.front() is the worst of the candidates kept.
    auto worse = [&](uint32_t a, uint32_t b) {
        double da = dist2(photons_[a].p, x), db = dist2(photons_[b].p, x);
        return da < db || (da == db && a < b);
    };
    double bound = max_r2;  // squared radius still worth searching
    auto consider = [&](uint32_t i) {
        double d = dist2(photons_[i].p, x);
        if (!(d <= bound)) return;
        if (out.size() < (size_t)k) {
            out.push_back(i);
            std::push_heap(out.begin(), out.end(), worse);
        } else {
            double dw = dist2(photons_[out.front()].p, x);
            if (d == dw && i > out.front()) return;  // same distance, later index: keep the old one
            std::pop_heap(out.begin(), out.end(), worse);
            out.back() = i;
            std::push_heap(out.begin(), out.end(), worse);
        }
        if (out.size() == (size_t)k) bound = std::min(bound, dist2(photons_[out.front()].p, x));
    };

    // Depth-first, near side first; a far subtree waits on a fixed stack with the squared
    // distance to its splitting plane, a lower bound for everything in it. A balanced tree of
    // < 2^32 photons is at most 32 levels deep, one pending far side a level.
    struct Pending { size_t lo, hi; double plane2; };
    Pending stack[64];
    int top = 0;
    stack[top++] = {0, photons_.size(), 0.0};
    while (top > 0) {
        Pending n = stack[--top];
        if (n.plane2 > bound) continue;
        while (n.hi > n.lo) {
            size_t mid = n.lo + (n.hi - n.lo) / 2;
            consider((uint32_t)mid);
            if (n.hi - n.lo == 1) break;
            int axis = axis_[mid];
            double diff = x[axis] - photons_[mid].p[axis];
            Pending near = diff < 0 ? Pending{n.lo, mid, 0.0} : Pending{mid + 1, n.hi, 0.0};
            Pending far = diff < 0 ? Pending{mid + 1, n.hi, diff * diff} : Pending{n.lo, mid, diff * diff};
            if (far.hi > far.lo && far.plane2 <= bound) stack[top++] = far;
            n = near;
        }
    }
    std::sort_heap(out.begin(), out.end(), worse);  // ascending (distance, index)
    r2 = out.size() == (size_t)k ? dist2(photons_[out.back()].p, x) : max_r2;
}

}  // namespace rt
