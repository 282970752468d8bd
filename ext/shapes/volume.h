// gr.volume: direct volume rendering of a scalar grid in the unit cube [0, 1]^3 of its
// model frame (gr-api.md section 4, docs/volumes.md). Registered as an analytic kind so that
// the DAG, node transforms, instancing and motion place it as they place any shape, but it is
// no surface: intersect never finds it. The integrators' driver composites it along every
// ray instead (media/volume.h, volume_along in integrators/driver.cpp).
//
// Its numbers: nx, ny, nz, step (model units between samples along a ray), points (transfer
// control points), then the tail: nx * ny * nz grid values (x fastest), then points entries
// {value, r, g, b, alpha} with ascending values.
#pragma once
#include <array>

#include "math.h"
#include "shapes/shape.h"

namespace rt {

constexpr int kVolumeHeader = 5;

struct VolumeShape : ShapeDefaults<VolumeShape> {
    static constexpr const char* name = "volume";
    static constexpr std::array<const char*, kVolumeHeader> params{"nx", "ny", "nz", "step", "points"};
    static constexpr const char* tail = "data";  // the grid's values, x fastest, then the transfer points
    static constexpr int tail_fields = 1;
    static constexpr bool solid = false;  // not a CSG operand: it bounds no surface
    static int param_count(const double* q) { return kVolumeHeader + (int)(q[0] * q[1] * q[2]) + 5 * (int)q[4]; }
    static bool intersect(const double*, const Vec3&, const Vec3&, double, double, double&, Vec3&) { return false; }
    static void uv(const double*, const Vec3&, const Vec3&, double& u, double& v, Vec3& dpdu, Vec3& dpdv) {
        u = v = 0;
        dpdu = dpdv = Vec3(0, 0, 0);
    }
    static void bounds(const double*, Vec3& lo, Vec3& hi) {
        lo = Vec3(0, 0, 0);
        hi = Vec3(1, 1, 1);
    }
};

}  // namespace rt
