// Reconstruction filters: separable, w(dx, dy) = f(dx) f(dy), each 1-D profile scaled to
// integrate to 1 over its support [-radius, radius] (so the 2-D weight integrates to 1).
// The film divides by the sum of weights anyway; the normalisation makes the weights
// meaningful on their own (tests/test_filters.py integrates them).
//   box       f = 1                                   default radius 0.5 (one pixel)
//   tent      f = 1 - |x|/r                           default radius 1
//   gaussian  f = exp(-x^2/2s^2) - exp(-r^2/2s^2), s = r/3      default radius 1.5
//   mitchell  Mitchell-Netravali B = C = 1/3 on [-2, 2], stretched to [-r, r]; it has
//             small negative lobes                     default radius 2
#pragma once
#include <cmath>

namespace rt {

enum class FilterKind : int { Box = 0, Tent = 1, Gaussian = 2, Mitchell = 3 };

// Each filter's name (--filter NAME[:RADIUS], _core.FilterKind) and default radius in pixels.
struct FilterInfo {
    FilterKind kind;
    const char* name;
    double default_radius;
};
constexpr FilterInfo kFilters[] = {{FilterKind::Box, "box", 0.5},
                                   {FilterKind::Tent, "tent", 1.0},
                                   {FilterKind::Gaussian, "gaussian", 1.5},
                                   {FilterKind::Mitchell, "mitchell", 2.0}};
constexpr int kFilterKinds = sizeof(kFilters) / sizeof(kFilters[0]);
constexpr double kMaxFilterRadius = 31.5;  // the splat's tap table holds 64 taps an axis

struct Filter {
    FilterKind kind = FilterKind::Box;
    double radius = 0.5;
    double scale = 1;  // 1 / the integral of the raw profile
    // Constants of the profiles, so the per-tap work has no division: 1/r, 1/(2 s^2), the
    // Gaussian's floor exp(-r^2 / 2 s^2).
    double inv_radius = 2, inv_2s2 = 1, gauss_floor = 0;

    static Filter make(FilterKind kind, double radius) {
        Filter f;
        f.kind = kind;
        f.radius = radius;
        double r = radius, s = r / 3.0;
        f.inv_radius = 1.0 / r;
        f.inv_2s2 = 1.0 / (2 * s * s);
        f.gauss_floor = std::exp(-r * r * f.inv_2s2);
        switch (kind) {
            case FilterKind::Box:
                f.scale = 1.0 / (2 * r);
                break;
            case FilterKind::Tent:
                f.scale = 1.0 / r;
                break;
            case FilterKind::Gaussian:
                f.scale = 1.0 / (s * std::sqrt(2 * M_PI) * std::erf(r / (s * std::sqrt(2.0))) -
                                 2 * r * std::exp(-r * r / (2 * s * s)));
                break;
            case FilterKind::Mitchell:
                f.scale = 2.0 / r;
                break;  // the [-2, 2] kernel integrates to 1
        }
        return f;
    }

    double raw(double x) const {
        switch (kind) {
            case FilterKind::Box:
                return raw_of<FilterKind::Box>(x);
            case FilterKind::Tent:
                return raw_of<FilterKind::Tent>(x);
            case FilterKind::Gaussian:
                return raw_of<FilterKind::Gaussian>(x);
            case FilterKind::Mitchell:
                return raw_of<FilterKind::Mitchell>(x);
        }
        return 0;
    }

    // The profile of a kind known at compile time: the film's inner loop is instantiated
    // once per kind so that no switch runs per tap.
    template <FilterKind K>
    double raw_of(double x) const {
        double a = std::fabs(x);
        if (a > radius) return 0;
        switch (K) {
            case FilterKind::Box:
                return 1;
            case FilterKind::Tent:
                return 1 - a * inv_radius;
            case FilterKind::Gaussian:
                return std::exp(-a * a * inv_2s2) - gauss_floor;
            case FilterKind::Mitchell: {
                // B = C = 1/3: the standard piecewise cubic's coefficients, divided by 6.
                constexpr double B = 1.0 / 3, C = 1.0 / 3;
                constexpr double p3 = (12 - 9 * B - 6 * C) / 6, p2 = (-18 + 12 * B + 6 * C) / 6, p0 = (6 - 2 * B) / 6;
                constexpr double q3 = (-B - 6 * C) / 6, q2 = (6 * B + 30 * C) / 6, q1 = (-12 * B - 48 * C) / 6,
                                 q0 = (8 * B + 24 * C) / 6;
                double t = 2 * a * inv_radius;
                return t < 1 ? (p3 * t + p2) * t * t + p0 : ((q3 * t + q2) * t + q1) * t + q0;
            }
        }
        return 0;
    }

    // The normalised 1-D profile.
    double weight(double x) const { return raw(x) * scale; }
    template <FilterKind K>
    double weight_of(double x) const {
        return raw_of<K>(x) * scale;
    }
};

}  // namespace rt
