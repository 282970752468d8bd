#include "motion/motion.h"

#include <algorithm>
#include <cmath>

namespace rt {

namespace {

// Shepperd's method: the unit quaternion of a rotation matrix, stable for every angle.
void quaternion_of(const double r[3][3], double q[4]) {
    double tr = r[0][0] + r[1][1] + r[2][2];
    if (tr > 0) {
        double s = 2 * std::sqrt(tr + 1);
        q[0] = s / 4;
        q[1] = (r[2][1] - r[1][2]) / s;
        q[2] = (r[0][2] - r[2][0]) / s;
        q[3] = (r[1][0] - r[0][1]) / s;
    } else if (r[0][0] > r[1][1] && r[0][0] > r[2][2]) {
        double s = 2 * std::sqrt(1 + r[0][0] - r[1][1] - r[2][2]);
        q[0] = (r[2][1] - r[1][2]) / s;
        q[1] = s / 4;
        q[2] = (r[0][1] + r[1][0]) / s;
        q[3] = (r[0][2] + r[2][0]) / s;
    } else if (r[1][1] > r[2][2]) {
        double s = 2 * std::sqrt(1 + r[1][1] - r[0][0] - r[2][2]);
        q[0] = (r[0][2] - r[2][0]) / s;
        q[1] = (r[0][1] + r[1][0]) / s;
        q[2] = s / 4;
        q[3] = (r[1][2] + r[2][1]) / s;
    } else {
        double s = 2 * std::sqrt(1 + r[2][2] - r[0][0] - r[1][1]);
        q[0] = (r[1][0] - r[0][1]) / s;
        q[1] = (r[0][2] + r[2][0]) / s;
        q[2] = (r[1][2] + r[2][1]) / s;
        q[3] = s / 4;
    }
}

void rotation_of(const double q[4], double r[3][3]) {
    double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    double w = q[0] / n, x = q[1] / n, y = q[2] / n, z = q[3] / n;
    r[0][0] = 1 - 2 * (y * y + z * z);
    r[0][1] = 2 * (x * y - w * z);
    r[0][2] = 2 * (x * z + w * y);
    r[1][0] = 2 * (x * y + w * z);
    r[1][1] = 1 - 2 * (x * x + z * z);
    r[1][2] = 2 * (y * z - w * x);
    r[2][0] = 2 * (x * z - w * y);
    r[2][1] = 2 * (y * z + w * x);
    r[2][2] = 1 - 2 * (x * x + y * y);
}

double qdot(const double a[4], const double b[4]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]; }

}  // namespace

Decomposition decompose(const Affine& m, const Vec3& pivot) {
    Decomposition d;
    Vec3 a[3], e[3];
    for (int c = 0; c < 3; ++c) a[c] = Vec3(m.m[0][c], m.m[1][c], m.m[2][c]);
    // Gram-Schmidt on the columns: A = Q S, S upper triangular with s[i][j] = e_i . a_j.
    for (int c = 0; c < 3; ++c) {
        Vec3 v = a[c];
        for (int k = 0; k < c; ++k) {
            d.s[k][c] = dot(e[k], a[c]);
            v = v - e[k] * d.s[k][c];
        }
        d.s[c][c] = length(v);
        e[c] = v / d.s[c][c];
        for (int k = c + 1; k < 3; ++k) d.s[k][c] = 0;
    }
    if (dot(cross(e[0], e[1]), e[2]) < 0) {  // a mirror: Q must be a rotation
        e[2] = -e[2];
        d.s[2][2] = -d.s[2][2];
    }
    double r[3][3];
    for (int i = 0; i < 3; ++i)
        for (int c = 0; c < 3; ++c) r[i][c] = e[c][i];
    quaternion_of(r, d.q);
    // t + R (S p - S c) = m p: t is where the pivot goes.
    d.shift = Vec3(0, 0, 0);
    d.shift = -d.scaled(pivot);
    d.t = m.point(pivot);
    return d;
}

Affine compose(const Decomposition& d) {
    double r[3][3];
    rotation_of(d.q, r);
    Affine a;
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            double x = 0;
            for (int k = 0; k <= j; ++k) x += r[i][k] * d.s[k][j];
            a.m[i][j] = x;
        }
    }
    Vec3 t = d.t + Vec3(r[0][0] * d.shift.x + r[0][1] * d.shift.y + r[0][2] * d.shift.z,
                        r[1][0] * d.shift.x + r[1][1] * d.shift.y + r[1][2] * d.shift.z,
                        r[2][0] * d.shift.x + r[2][1] * d.shift.y + r[2][2] * d.shift.z);
    a.m[0][3] = t.x;
    a.m[1][3] = t.y;
    a.m[2][3] = t.z;
    return a;
}

RTCQuaternionDecomposition to_embree(const Decomposition& d) {
    RTCQuaternionDecomposition e;
    rtcInitQuaternionDecomposition(&e);
    rtcQuaternionDecompositionSetScale(&e, (float)d.s[0][0], (float)d.s[1][1], (float)d.s[2][2]);
    rtcQuaternionDecompositionSetSkew(&e, (float)d.s[0][1], (float)d.s[0][2], (float)d.s[1][2]);
    rtcQuaternionDecompositionSetShift(&e, (float)d.shift.x, (float)d.shift.y, (float)d.shift.z);
    rtcQuaternionDecompositionSetQuaternion(&e, (float)d.q[0], (float)d.q[1], (float)d.q[2], (float)d.q[3]);
    rtcQuaternionDecompositionSetTranslation(&e, (float)d.t.x, (float)d.t.y, (float)d.t.z);
    return e;
}

Motion::Motion(const Affine& a, const Affine& b, const Vec3& pivot) {
    const Affine both[2] = {a, b};
    *this = Motion(both, 2, pivot);
}

Motion::Motion(const Affine* at, size_t n, const Vec3& pivot) {
    for (size_t k = 0; k < n; ++k) {
        steps.push_back(decompose(at[k], pivot));
        if (k == 0) continue;
        const Decomposition& open = steps[k - 1];
        Decomposition& close = steps[k];
        // Embree slerps the short way: flip each step's quaternion into the previous one's half.
        if (qdot(open.q, close.q) < 0)
            for (double& x : close.q) x = -x;
        double c = std::min(1.0, qdot(open.q, close.q));
        Turn t;
        t.angle = 2 * std::acos(c);
        if (c < 0.9999) {  // slerp; nearly equal rotations blend linearly (normalised in compose)
            t.half = std::acos(c);
            t.inv_sin = 1 / std::sin(t.half);
        }
        turns.push_back(t);
        angle = std::max(angle, t.angle);
    }
}

Affine Motion::at(double time) const {
    // The segment and the fraction u through it (one segment: u = time exactly).
    size_t k = 0, last = steps.size() - 2;
    double u = time;
    if (last > 0) {
        double x = time * double(last + 1);
        k = x <= 0 ? 0 : std::min(last, size_t(x));
        u = x - double(k);
    }
    const Decomposition &open = steps[k], &close = steps[k + 1];
    const double half = turns[k].half, inv_sin = turns[k].inv_sin;
    Decomposition d;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) d.s[i][j] = (1 - u) * open.s[i][j] + u * close.s[i][j];
    d.t = open.t * (1 - u) + close.t * u;
    d.shift = open.shift * (1 - u) + close.shift * u;
    double w0 = 1 - u, w1 = u;
    if (half > 0) {
        w0 = std::sin((1 - u) * half) * inv_sin;
        w1 = std::sin(u * half) * inv_sin;
    }
    for (int k = 0; k < 4; ++k) d.q[k] = w0 * open.q[k] + w1 * close.q[k];
    return compose(d);
}

}  // namespace rt
