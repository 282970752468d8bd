// Streams of rays traced through Embree in packets of 16. The integrators gather the rays
// of one chunk of samples (primary, shadow or secondary) into a flat array and hand it
// here; packets are what make Embree fast (../shared/perf-notes.md: 65 M vs 29 M rays/s).
#pragma once
#include <embree3/rtcore.h>

#include <vector>

#include "math.h"

namespace rt {

struct Ray {
    Vec3 o, d;       // d unit length
    double tmax;     // farthest t that counts
    float time = 0;  // the sample's time within the shutter (motion blur); secondary and
                     // shadow rays carry their parent's
};

// Writes a ray in place, field by field. A braced Ray assigned instead is built on the stack
// and copied in 16-byte pieces that straddle the stores of its fields, which stalls store
// forwarding (a sixth of the profile's samples in Whitted's hit kernel fell on one such
// copy, though writing in place saved only 0-3% of the core's time).
inline void set_ray(Ray& r, const Vec3& o, const Vec3& d, double tmax, float time) {
    r.o = o, r.d = d, r.tmax = tmax, r.time = time;
}

struct Hit {
    float t;
    float u, v;
    Vec3 ng;  // geometric normal as Embree reports it (object space for instances)
    unsigned geom_id, prim_id, inst_id;
    bool hit() const { return geom_id != RTC_INVALID_GEOMETRY_ID; }
};

// Closest hits for rays[0..n). `coherent` tells Embree the rays start together (primary).
void intersect_stream(RTCScene scene, const Ray* rays, size_t n, Hit* hits, bool coherent);
// occluded[i] = whether anything lies on rays[i] before its tmax.
void occluded_stream(RTCScene scene, const Ray* rays, size_t n, bool* occluded);

}  // namespace rt
