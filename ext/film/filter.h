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

struct Filter {
    FilterKind kind = FilterKind::Box;
    double radius = 0.5;
    double scale = 1;  // 1 / the integral of the raw profile

    static Filter make(FilterKind kind, double radius) {
        Filter f;
        f.kind = kind;
        f.radius = radius;
        double r = radius, s = r / 3.0;
        switch (kind) {
            case FilterKind::Box: f.scale = 1.0 / (2 * r); break;
            case FilterKind::Tent: f.scale = 1.0 / r; break;
            case FilterKind::Gaussian:
                f.scale = 1.0 / (s * std::sqrt(2 * M_PI) * std::erf(r / (s * std::sqrt(2.0))) -
                                 2 * r * std::exp(-r * r / (2 * s * s)));
                break;
            case FilterKind::Mitchell: f.scale = 2.0 / r; break;  // the [-2, 2] kernel integrates to 1
        }
        return f;
    }

    double raw(double x) const {
        switch (kind) {
            case FilterKind::Box: return raw_of<FilterKind::Box>(x);
            case FilterKind::Tent: return raw_of<FilterKind::Tent>(x);
            case FilterKind::Gaussian: return raw_of<FilterKind::Gaussian>(x);
            case FilterKind::Mitchell: return raw_of<FilterKind::Mitchell>(x);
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
            case FilterKind::Box: return 1;
            case FilterKind::Tent: return 1 - a / radius;
            case FilterKind::Gaussian: {
                double s2 = 2 * (radius / 3.0) * (radius / 3.0);
                return std::exp(-a * a / s2) - std::exp(-radius * radius / s2);
            }
            case FilterKind::Mitchell: {
                const double B = 1.0 / 3, C = 1.0 / 3;
                double t = 2 * a / radius;
                if (t < 1)
                    return ((12 - 9 * B - 6 * C) * t * t * t + (-18 + 12 * B + 6 * C) * t * t + (6 - 2 * B)) / 6;
                return ((-B - 6 * C) * t * t * t + (6 * B + 30 * C) * t * t + (-12 * B - 48 * C) * t +
                        (8 * B + 24 * C)) / 6;
            }
        }
        return 0;
    }

    // The normalised 1-D profile.
    double weight(double x) const { return raw(x) * scale; }
    template <FilterKind K>
    double weight_of(double x) const { return raw_of<K>(x) * scale; }
};

}  // namespace rt
