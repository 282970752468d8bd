// Importance sampling of a lat-long Environment (environment.h) for next-event estimation
// and MIS: a piecewise-constant 2-D distribution over the image's texels, the row picked from
// the marginal, the column from that row's conditional, then a uniform (u, v) offset inside
// the texel, so [0,1)^2 maps one-to-one onto the sphere.
//
// Why the 3x3 max: lookup() is bilinear, so radiance seen inside texel (i, j) mixes the texels
// around it. A weight taken from the texel alone would be 0 beside a lone bright texel while
// lookup() is not, and the estimator L / pdf would be biased there. The max luminance over the
// 3x3 neighbourhood bounds lum(lookup(d)) inside the texel (luminance is linear, bilinear
// weights are convex), so L / pdf stays bounded. A small floor (1e-3 of the mean) keeps
// pdf > 0 everywhere, whatever the image holds.
//
// The texel weight is multiplied by sin(theta) of its row centre because a texel's solid angle
// shrinks towards the poles; the pdf in solid angle then divides by the exact sin(theta) of
// the direction (dw = 2 pi^2 sin(theta) du dv).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "lights/environment.h"
#include "math.h"

namespace rt {

struct EnvironmentSampler {
    int width = 0, height = 0;
    std::vector<float> func;          // (height, width) texel weights w(j, i), sin(theta) included
    std::vector<double> conditional;  // (height, width + 1) CDF over each row's columns, 0 .. 1
    std::vector<double> marginal;     // height + 1 CDF over rows, 0 .. 1
    double total = 0;                 // sum of func
    double mean_lum = 0;              // see mean_luminance()

    static double luminance(const float* p) {
        double l = 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
        return l > 0 && std::isfinite(l) ? l : 0.0;  // negative or NaN texels carry no light
    }

    // An all-black image gets the uniform-in-texels distribution (still a valid pdf) and a
    // mean luminance of 0, so light selection never picks it.
    void build(const Environment& env) {
        *this = EnvironmentSampler();
        if (!env.present() || env.width < 1 || env.height < 1) return;
        width = env.width, height = env.height;
        const size_t W = (size_t)width, H = (size_t)height;
        std::vector<double> lum(W * H);
        for (size_t k = 0; k < W * H; ++k) lum[k] = luminance(env.rgb + 3 * k);

        // Max over the 3x3 neighbourhood: first along rows (wrapping), then across rows (clamping).
        std::vector<double> row_max(W * H), m(W * H);
        for (size_t j = 0; j < H; ++j)
            for (size_t i = 0; i < W; ++i) {
                const double* r = &lum[j * W];
                row_max[j * W + i] = std::max(r[i], std::max(r[(i + W - 1) % W], r[(i + 1) % W]));
            }
        for (size_t j = 0; j < H; ++j) {
            size_t up = j ? j - 1 : 0, down = std::min(H - 1, j + 1);
            for (size_t i = 0; i < W; ++i)
                m[j * W + i] = std::max(row_max[j * W + i], std::max(row_max[up * W + i], row_max[down * W + i]));
        }
        std::vector<double> sin_c(H);
        double mean_m = 0, sin_sum = 0;
        for (size_t j = 0; j < H; ++j) {
            sin_c[j] = std::sin(M_PI * (j + 0.5) / H);
            for (size_t i = 0; i < W; ++i) mean_m += m[j * W + i] * sin_c[j];
            sin_sum += sin_c[j] * W;
        }
        mean_m /= sin_sum;  // solid-angle weighted mean of the neighbourhood maxima
        double floor = mean_m > 0 ? 1e-3 * mean_m : 1.0;

        func.resize(W * H);
        conditional.resize(H * (W + 1));
        marginal.resize(H + 1);
        marginal[0] = 0;
        for (size_t j = 0; j < H; ++j) {
            double* c = &conditional[j * (W + 1)];
            c[0] = 0;
            for (size_t i = 0; i < W; ++i) {
                func[j * W + i] = (float)((m[j * W + i] + floor) * sin_c[j]);
                c[i + 1] = c[i] + func[j * W + i];
            }
            double row = c[W];
            for (size_t i = 1; i < W; ++i) c[i] /= row;
            c[W] = 1;
            marginal[j + 1] = marginal[j] + row;
        }
        total = marginal[H];
        for (size_t j = 1; j < H; ++j) marginal[j] /= total;
        marginal[H] = 1;
        mean_lum = integrate_lookup(lum) / (4 * M_PI);
    }

    bool empty() const { return func.empty(); }

    // Sampler values u1 (picks the row, then v inside it) and u2 (the column, then u), each in
    // [0, 1). pdf is in solid angle; it is 0 (and the sample useless) only for a direction
    // exactly at a pole, where sin(theta) = 0, or when nothing was built.
    Vec3 sample(double u1, double u2, double& pdf) const {
        if (empty()) {  // nothing built: a useless sample rather than a crash
            pdf = 0;
            return {0, 1, 0};
        }
        int j = pick(marginal.data(), height, u1);
        const double* c = &conditional[(size_t)j * (width + 1)];
        int i = pick(c, width, u2);
        double dv = (u1 - marginal[j]) / (marginal[j + 1] - marginal[j]);
        double du = (u2 - c[i]) / (c[i + 1] - c[i]);
        double v = (j + std::min(std::max(dv, 0.0), 1.0)) / height;
        double u = (i + std::min(std::max(du, 0.0), 1.0)) / width;
        double theta = M_PI * v, phi = 2 * M_PI * (u - 0.5);
        double st = std::sin(theta);
        // The inverse of Environment::lookup: u = 0.5 + atan2(d.x, -d.z) / 2 pi, v = acos(d.y) / pi.
        Vec3 d{st * std::sin(phi), std::cos(theta), -st * std::cos(phi)};
        pdf = st > 0 ? texel_pdf_uv(j, i) / (2 * M_PI * M_PI * st) : 0.0;
        return d;
    }

    // The solid-angle pdf of sample() producing unit direction d.
    double pdf(const Vec3& d) const {
        if (empty()) return 0;
        double u = 0.5 + std::atan2(d.x, -d.z) / (2 * M_PI);
        double theta = std::acos(std::max(-1.0, std::min(1.0, d.y)));
        // sin(theta) from x and z: sin(acos(y)) loses all precision near the poles.
        double st = std::hypot(d.x, d.z) / length(d);
        if (!(st > 0)) return 0;
        int i = std::min(width - 1, std::max(0, (int)std::floor(u * width)));
        int j = std::min(height - 1, std::max(0, (int)std::floor(theta / M_PI * height)));
        return texel_pdf_uv(j, i) / (2 * M_PI * M_PI * st);
    }

    // The solid-angle weighted mean over the sphere of lum(lookup(d)), computed exactly for the
    // bilinear lookup (not the texel average, which over-weights the poles' rows).
    double mean_luminance() const { return mean_lum; }

  private:
    double texel_pdf_uv(int j, int i) const { return func[(size_t)j * width + i] / total * width * height; }

    // The bin k of an (n + 1)-entry CDF with cdf[k] <= u < cdf[k + 1]: std::upper_bound never
    // lands on an empty bin (its upper edge would equal its lower one).
    static int pick(const double* cdf, int n, double u) {
        int k = (int)(std::upper_bound(cdf, cdf + n + 1, u) - cdf) - 1;
        return std::min(n - 1, std::max(0, k));
    }

    // Integral over the sphere of the bilinear lookup's luminance. Lookup is linear in the
    // texels, each texel weighted by a tent in x (wrapping: it integrates to 1/W in u) times
    // a weight in y = v H - 0.5 that is a tent between row centres and 1 beyond the first and
    // last centres (the clamp). Between consecutive row centres the weights are linear, so
    // 4-point Gauss-Legendre against sin(theta) is exact to rounding for any usable H.
    double integrate_lookup(const std::vector<double>& lum) const {
        const size_t W = (size_t)width, H = (size_t)height;
        std::vector<double> row_weight(H, 0.0);  // integral of the row's y-weight * sin(theta) dtheta
        static const double gx[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526};
        static const double gw[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538};
        auto piece = [&](double y0, double y1, int row_a, int row_b) {  // weight of row_a 1 at y0, 0 at y1
            for (int q = 0; q < 4; ++q) {
                double y = 0.5 * (y0 + y1) + 0.5 * (y1 - y0) * gx[q];
                double s = std::sin(M_PI * (y + 0.5) / H) * (M_PI / H) * 0.5 * (y1 - y0) * gw[q];
                double t = row_a == row_b ? 0.0 : (y - y0) / (y1 - y0);
                row_weight[row_a] += (1 - t) * s;
                if (row_b != row_a) row_weight[row_b] += t * s;
            }
        };
        piece(-0.5, 0.0, 0, 0);
        for (size_t j = 0; j + 1 < H; ++j) piece((double)j, j + 1.0, (int)j, (int)j + 1);
        piece(H - 1.0, H - 0.5, (int)H - 1, (int)H - 1);
        double sum = 0;
        for (size_t j = 0; j < H; ++j) {
            double r = 0;
            for (size_t i = 0; i < W; ++i) r += lum[j * W + i];
            sum += r * row_weight[j];
        }
        return sum * 2 * M_PI / W;
    }
};

}  // namespace rt
