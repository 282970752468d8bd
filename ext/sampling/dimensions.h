// Which sampler dimension each random decision of a sample reads, handed out in order as
// pbrt's Sampler::Get1D / Get2D do: an integrator asks its cursor for the next value or pair
// and never numbers dimensions itself. The numbering is a pure function of the order of the
// requests, so it is as deterministic as the requests are (images do not depend on threads).
//
// Dimensions 0-4 are the camera's (film x, y; lens u, v; time: camera_samples.h), 5-7 are
// spare; the integrators' start at kCameraDims. The Sobol sampler stratifies dimensions
// 4g..4g+3 jointly (sampler.h), which is why the layouts below keep pairs from straddling
// a group and the path tracer's vertices to whole groups.
#pragma once
#include <cstdint>

namespace rt {

class Dims {
  public:
    constexpr explicit Dims(uint32_t first) : next_(first) {}
    // The dimension of the next value, or the first of the next pair, and step past it.
    constexpr uint32_t next_1d() { return next_++; }
    constexpr uint32_t next_2d() {
        uint32_t d = next_;
        next_ += 2;
        return d;
    }
    // Dimensions a decision owns but did not need this time (a light behind the surface),
    // passed over so that the decisions after it keep their numbers.
    constexpr void skip(uint32_t n) { next_ += n; }
    // The next n dimensions as a cursor of their own (a region handed out later, bounce by
    // bounce or light by light), and this cursor past them.
    constexpr Dims take(uint32_t n) {
        Dims d(next_);
        next_ += n;
        return d;
    }
    constexpr uint32_t first() const { return next_; }

  private:
    uint32_t next_;
};

// Camera dimensions: film x, y, lens u, v, time, three spare.
struct CameraDims {
    uint32_t film, lens, time, count;
};
constexpr CameraDims camera_layout() {
    Dims d(0);
    CameraDims c{};
    c.film = d.next_2d();
    c.lens = d.next_2d();
    c.time = d.next_1d();
    d.skip(3);  // spare: the integrators start on a group of four
    c.count = d.first();
    return c;
}
constexpr CameraDims kCamera = camera_layout();
constexpr uint32_t kCameraDims = kCamera.count;
// raytracer/sampling/sequences.py numbers them so too.
static_assert(kCamera.film == 0 && kCamera.lens == 2 && kCamera.time == 4 && kCameraDims == 8, "camera dimensions");

}  // namespace rt
