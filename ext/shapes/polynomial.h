// Real roots of a polynomial of degree <= 6 on a closed interval, by isolation: the roots
// of the derivative (found the same way, recursively) cut the interval into pieces on which
// the polynomial is monotone, and each piece with a sign change holds exactly one root,
// found by Newton steps safeguarded by bisection. No closed-form (Ferrari) cancellation, no
// missed root where two are close: what the torus (degree 4) needs at grazing angles and a
// blob's summed field (degree 6, shapes/blob.h) on each stretch of the ray.
#pragma once
#include <algorithm>
#include <cmath>

namespace rt {

constexpr int kMaxPolyDegree = 6;

// p(x) for coefficients c[0..n] (c[i] multiplies x^i).
inline double poly_eval(const double* c, int n, double x) {
    double r = c[n];
    for (int i = n - 1; i >= 0; --i) r = r * x + c[i];
    return r;
}

// The one root of c on [a, b], where p(a) and p(b) have opposite signs, to within tol.
inline double poly_bracketed_root(const double* c, int n, double a, double b, double pa, double pb, double tol) {
    double dc[kMaxPolyDegree];
    for (int i = 0; i < n; ++i) dc[i] = (i + 1) * c[i + 1];
    // Start where the chord crosses zero: on a monotone piece it is close, and Newton then
    // converges in a few steps (from the midpoint it can creep along a flat stretch).
    double x = a - pa * (b - a) / (pb - pa);
    if (!(x > a && x < b)) x = 0.5 * (a + b);
    for (int it = 0; it < 100; ++it) {
        double px = poly_eval(c, n, x);
        if (px == 0) return x;
        if ((px < 0) == (pa < 0)) {
            a = x;
            pa = px;
        } else
            b = x;
        double dpx = poly_eval(dc, n - 1, x);
        double nx = dpx != 0 ? x - px / dpx : 0.5 * (a + b);
        // Newton's step when it stays inside the bracket, bisection otherwise.
        if (!(nx > a && nx < b)) nx = 0.5 * (a + b);
        if (std::fabs(nx - x) <= tol || b - a <= tol) return nx;
        x = nx;
    }
    return x;
}

// Roots of c[0..n] (n <= kMaxPolyDegree, c[n] != 0) in [lo, hi], ascending, into roots (room for n);
// returns the count.
inline int poly_roots(const double* c, int n, double lo, double hi, double* roots) {
    if (n == 1) {
        double r = -c[0] / c[1];
        if (r >= lo && r <= hi) {
            roots[0] = r;
            return 1;
        }
        return 0;
    }
    if (n == 2) {
        // Closed form (the stable pair); below the top level these are only cut points.
        double disc = c[1] * c[1] - 4 * c[2] * c[0];
        if (disc < 0) return 0;
        double q = -0.5 * (c[1] + std::copysign(std::sqrt(disc), c[1]));
        double r0 = q / c[2], r1 = q != 0 ? c[0] / q : r0;
        if (r0 > r1) std::swap(r0, r1);
        int k = 0;
        if (r0 >= lo && r0 <= hi) roots[k++] = r0;
        if (r1 >= lo && r1 <= hi && (k == 0 || r1 != roots[0])) roots[k++] = r1;
        return k;
    }
    double dc[kMaxPolyDegree];
    for (int i = 0; i < n; ++i) dc[i] = (i + 1) * c[i + 1];
    double cuts[kMaxPolyDegree + 1];
    int k = poly_roots(dc, n - 1, lo, hi, cuts + 1);
    cuts[0] = lo;
    cuts[k + 1] = hi;
    int count = 0;
    double tol = 1e-14 * (hi - lo) + 1e-300;
    double pa = poly_eval(c, n, lo);
    if (pa == 0) roots[count++] = lo;
    // A degree-n polynomial has at most n roots: the cap keeps a rounding-made extra one
    // (an exact zero at a cut counted next to a sign change) out of the caller's arrays.
    for (int i = 0; i <= k && count < n; ++i) {
        double a = cuts[i], b = cuts[i + 1];
        double pb = poly_eval(c, n, b);
        if (pb == 0) {
            if (count == 0 || roots[count - 1] != b) roots[count++] = b;
        } else if (pa != 0 && (pa < 0) != (pb < 0)) {
            roots[count++] = poly_bracketed_root(c, n, a, b, pa, pb, tol);
        }
        pa = pb;
    }
    return count;
}

}  // namespace rt
