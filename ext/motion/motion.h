// Motion blur: a primitive whose world transform changes over the shutter. Time 0 is the
// shutter opening, 1 its closing (raytracer/driver.py hands the core the shutter fraction,
// which is also Embree's RTCRay.time). In between, the transform is interpolated the way
// Embree interpolates a quaternion-decomposed instance (rtcSetGeometryTransformQuaternion):
//   M(t) p = T(t) + R(t) (S(t) p + shift(t)),
// T a translation, S an upper-triangular scale/skew matrix and the shift interpolated
// linearly, R a rotation, slerped (the short way round). A rotating object keeps its size,
// which a linear blend of matrices would not, and meshes (moved by Embree) and analytic
// shapes (moved here) follow the same path. The shift is -S c for the centre c of the
// object's bounds: an object turns about its own centre, and that centre moves in a
// straight line from where it is at open to where it is at close.
#pragma once
#include <embree3/rtcore.h>

#include <vector>

#include "math.h"

namespace rt {

// M p = t + R (S p + shift) with S = [[sx, sxy, sxz], [0, sy, syz], [0, 0, sz]] and R the
// unit quaternion q = (r, i, j, k).
struct Decomposition {
    double s[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};  // upper triangular
    Vec3 shift;
    double q[4] = {1, 0, 0, 0};
    Vec3 t;
    Vec3 scaled(const Vec3& p) const {  // S p + shift
        return Vec3(s[0][0] * p.x + s[0][1] * p.y + s[0][2] * p.z, s[1][1] * p.y + s[1][2] * p.z, s[2][2] * p.z) +
               shift;
    }
};

// The decomposition of an invertible affine map turning about object point `pivot` (QR by
// Gram-Schmidt; a mirror goes into sz).
Decomposition decompose(const Affine& m, const Vec3& pivot);
Affine compose(const Decomposition& d);
RTCQuaternionDecomposition to_embree(const Decomposition& d);

// A motion of one segment (n:motion: open and close) or of several (n:keyframes: the
// transform at evenly spaced steps over the shutter, raytracer/scene/keyframe_steps.py),
// each segment interpolated as above, as Embree interpolates an instance with that many
// time steps.
struct Motion {
    // The decompositions at shutter fractions k / (n - 1), k = 0 .. n - 1 (n >= 2), each
    // quaternion flipped into its predecessor's half (the short way round).
    std::vector<Decomposition> steps;
    struct Turn {
        double angle = 0;              // radians turned over the segment (0: no rotation)
        double half = 0, inv_sin = 0;  // slerp's angle between the quaternions and 1 / its sine
    };
    std::vector<Turn> turns;  // one a segment
    double angle = 0;         // the largest turn of a segment (0: no rotation)
    Motion() = default;
    // pivot: the object-space point the object turns about (its bounds' centre).
    Motion(const Affine& at_open, const Affine& at_close, const Vec3& pivot);
    // at[0] at open, at[n - 1] at close, evenly spaced.
    Motion(const Affine* at, size_t n, const Vec3& pivot);
    size_t segments() const { return steps.size() - 1; }
    // The world_from_object transform at shutter fraction u in [0, 1].
    Affine at(double u) const;
};

}  // namespace rt
