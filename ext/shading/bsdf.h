// A gr material read physically (gr-api.md section 3), as the path tracer and the photon
// mapper see it: a mixture of up to four lobes,
//   diffuse     kd                 Lambertian, f = kd / pi
//   phong       ks, shininess e    normalised Phong, f = ks (e + 2) / (2 pi) cos^e(alpha),
//                                  alpha between wi and the mirror direction of wo
//   conductor   reflect            a mirror; with roughness a GGX rough conductor whose
//                                  Fresnel term is the constant `reflect`
//   dielectric  transmit, ior      a smooth dielectric (exact Fresnel: reflect F, refract
//                                  1 - F); with roughness Walter et al.'s (2007) rough one
// each weighted by its colour. Energy is conserved: where kd + ks + reflect + transmit
// exceeds 1 in some channel (classic scenes often have kd 0.7 and ks 0.5) every lobe is
// scaled down by that sum, so no surface reflects more than it receives.
//
// One lobe is chosen per sample with probability proportional to its mean weight. The
// smooth mirror and dielectric are delta lobes: sample() alone reaches them, eval() and
// pdf() cover the others, and a sample through a continuous lobe is weighted by the
// whole continuous mixture (f and pdf summed over those lobes), which keeps it unbiased.
//
// Directions are world-space unit vectors pointing away from the surface; wo toward the
// viewer (or, for photons, toward where the light came from). Shading happens about the
// shading normal n; the geometric normal ng decides which side wi is on.
#pragma once
#include <cmath>

#include "math.h"
#include "shading/fresnel.h"
#include "shading/glossy.h"
#include "shading/material.h"
#include "shading/microfacet.h"

namespace rt {

inline double mean(const Vec3& c) { return (c.x + c.y + c.z) / 3.0; }

// A cosine-distributed direction about unit n (Lambertian sampling; photons leaving an area
// light): unit to rounding, since r^2 + z^2 = 1 in an orthonormal frame.
inline Vec3 cosine_direction(const Vec3& n, double u1, double u2) {
    double r = std::sqrt(u1);
    float sp, cp;
    sincosf(2.0f * (float)M_PI * (float)u2, &sp, &cp);  // float is plenty for a direction
    Vec3 t1, t2;
    orthonormal_basis(n, t1, t2);
    return t1 * (r * cp) + t2 * (r * sp) + n * std::sqrt(std::max(0.0, 1.0 - u1));
}

struct BsdfSample {
    Vec3 wi;
    Vec3 weight;     // f |cos theta_i| / pdf: what the throughput is multiplied by
    double pdf = 0;  // of the continuous mixture (0 for a delta lobe)
    bool delta = false;
    bool transmitted = false;  // wi went through the surface (the ray changes medium)
};

class Bsdf {
  public:
    enum Lobe { Diffuse = 0, Phong = 1, Conductor = 2, Dielectric = 3, kLobes = 4 };

    // n, ng: shading and geometric normals on wo's side. eta_i, eta_t: the indices of
    // refraction on wo's side and beyond. radiance: the path carries radiance (camera
    // paths), so refraction scales it by (eta_i / eta_t)^2; photons carry flux, which it
    // does not scale.
    Bsdf() = default;  // a placeholder (BDPT's path vertices that are not on a surface)
    Bsdf(const Material& m, const Vec3& kd, const Vec3& n, const Vec3& ng, const Vec3& wo, double eta_i = 1.0,
         double eta_t = 1.0, bool radiance = true)
        : n_(n),
          ng_(ng),
          wo_(wo),
          eta_i_(eta_i),
          eta_t_(eta_t),
          radiance_(radiance),
          exponent_(m.shininess),
          alpha_(m.roughness > 0 ? std::max(1e-4, glossy_alpha(m.roughness)) : 0.0) {
        w_[Diffuse] = kd;
        w_[Phong] = m.ks;
        w_[Conductor] = m.reflect;
        w_[Dielectric] = m.transmit;
        Vec3 sum = kd + m.ks + m.reflect + m.transmit;
        double s = max_component(sum);
        const double cap = s > 1 ? 1.0 / s : 1.0;  // (multiplies: this runs at every path vertex)
        double total = 0;
        for (int k = 0; k < kLobes; ++k) {
            w_[k] = w_[k] * cap;
            w_[k] = {std::max(0.0, w_[k].x), std::max(0.0, w_[k].y), std::max(0.0, w_[k].z)};
            p_[k] = mean(w_[k]);
            total += p_[k];
        }
        const double inv_total = total > 0 ? 1.0 / total : 0.0;
        for (int k = 0; k < kLobes; ++k) p_[k] *= inv_total;
        lambert_ = p_[Diffuse] > 0 && p_[Phong] == 0 && p_[Conductor] == 0 && p_[Dielectric] == 0;
        cos_o_ = dot(wo, n);
    }

    bool delta_lobe(int k) const { return (k == Conductor || k == Dielectric) && alpha_ == 0; }
    // The diffuse lobe alone has weight (a property of the material and kd, not of wo).
    bool lambert() const { return lambert_; }
    // Whether any continuous lobe has weight: light sampling is useless otherwise.
    bool continuous() const {
        for (int k = 0; k < kLobes; ++k)
            if (p_[k] > 0 && !delta_lobe(k)) return true;
        return false;
    }

    // f |cos theta_i| of the continuous lobes for direction wi, and the density with which
    // sample() produces wi through them.
    Vec3 eval(const Vec3& wi, double& pdf) const {
        pdf = 0;
        Vec3 f{0, 0, 0};
        if (cos_o_ <= 0) return f;
        double cos_i = dot(wi, n_);
        bool same_side = dot(wi, ng_) > 0;
        if (lambert_) return lobe_eval(Diffuse, wi, cos_i, same_side, pdf);
        for (int k = 0; k < kLobes; ++k) {
            if (p_[k] <= 0 || delta_lobe(k)) continue;
            double lp = 0;
            Vec3 lf = lobe_eval(k, wi, cos_i, same_side, lp);
            f += lf;
            pdf += p_[k] * lp;
        }
        return f;
    }

    // u_lobe picks the lobe (and, on a dielectric, reflection or refraction); u1, u2 the
    // direction. False when the sample carries nothing (the path ends).
    bool sample(double u_lobe, double u1, double u2, BsdfSample& s) const {
        if (cos_o_ <= 0) return false;
        if (lambert_) return sample_lambert(u1, u2, s);
        int k = 0;
        double lo = 0;
        for (; k < kLobes - 1; ++k) {
            if (u_lobe < lo + p_[k]) break;
            lo += p_[k];
        }
        if (p_[k] <= 0) return false;
        double u_rest = std::min(1.0 - 1e-9, std::max(0.0, (u_lobe - lo) / p_[k]));  // what is left of u_lobe
        s.delta = delta_lobe(k);
        s.transmitted = false;
        if (s.delta) return sample_delta(k, u_rest, s);
        Vec3 wi;
        switch (k) {
            case Diffuse:
                wi = cosine_direction(n_, u1, u2);
                break;
            case Phong: {
                double c = std::pow(u1, 1.0 / (exponent_ + 1.0)), sn = std::sqrt(std::max(0.0, 1.0 - c * c));
                double phi = 2.0 * M_PI * u2;
                Vec3 r = mirror(n_), t1, t2;
                orthonormal_basis(r, t1, t2);
                wi = t1 * (sn * std::cos(phi)) + t2 * (sn * std::sin(phi)) + r * c;
                break;
            }
            case Conductor: {
                Vec3 m = sample_ggx_visible_normal(n_, wo_, alpha_, u1, u2);
                if (dot(wo_, m) <= 0) return false;
                wi = mirror(m);
                break;
            }
            default: {  // rough dielectric: reflect with probability F at the drawn facet
                Vec3 m = sample_ggx_visible_normal(n_, wo_, alpha_, u1, u2);
                double c = dot(wo_, m);
                if (c <= 0) return false;
                double F = fresnel_dielectric(c, eta_i_, eta_t_);
                // Each event must leave on its own side: a reflection through a steep facet
                // can point below the surface and a refraction above it. eval() would read
                // such a direction as the other event, so it is no sample at all.
                if (u_rest < F) {
                    wi = mirror(m);
                    if (dot(wi, ng_) <= 0) return false;
                } else if (!refract(-wo_, m, eta_i_ / eta_t_, wi) || dot(wi, ng_) >= 0) {
                    return false;
                }
            }
        }
        wi = normalize(wi);
        Vec3 f = eval(wi, s.pdf);
        if (!(s.pdf > 0) || max_component(f) <= 0) return false;
        s.wi = wi;
        s.weight = f / s.pdf;
        s.transmitted = dot(wi, ng_) < 0;
        return true;
    }

    // The refraction factor a radiance path picks up crossing into eta_t: (eta_i / eta_t)^2.
    double radiance_scale() const { return radiance_ ? (eta_i_ * eta_i_) / (eta_t_ * eta_t_) : 1.0; }

  private:
    Vec3 mirror(const Vec3& m) const { return m * (2.0 * dot(wo_, m)) - wo_; }

    // sample() of a purely Lambertian surface (most of a Cornell box): f cos / pdf is kd,
    // without the mixture's lobe pick and evaluation.
    bool sample_lambert(double u1, double u2, BsdfSample& s) const {
        Vec3 wi = cosine_direction(n_, u1, u2);  // unit already
        double cos_i = dot(wi, n_);
        if (!(cos_i > 0) || dot(wi, ng_) <= 0 || max_component(w_[Diffuse]) <= 0) return false;
        s.wi = wi;
        s.pdf = cos_i * M_1_PI;
        s.weight = w_[Diffuse];
        s.delta = s.transmitted = false;
        return true;
    }

    bool sample_delta(int k, double u, BsdfSample& s) const {
        s.pdf = 0;
        Vec3 r = normalize(mirror(n_));
        if (dot(r, ng_) <= 0) r = normalize(reflect(-wo_, ng_));  // a shading normal mirrored it under the face
        if (k == Conductor) {
            s.wi = r;
            s.weight = w_[k] / p_[k];
            return true;
        }
        double F = fresnel_dielectric(cos_o_, eta_i_, eta_t_);
        Vec3 t;
        bool ok = F < 1.0 && refract(-wo_, n_, eta_i_ / eta_t_, t);
        if (ok && dot(t, ng_) >= 0) ok = refract(-wo_, ng_, eta_i_ / eta_t_, t) && dot(t, ng_) < 0;
        if (!ok) F = 1.0;  // total internal reflection
        // Reflection or refraction chosen with probability F and 1 - F: F cancels.
        if (u < F) {
            s.wi = r;
            s.weight = w_[k] / p_[k];
        } else {
            s.wi = t;
            s.weight = w_[k] * (radiance_scale() / p_[k]);
            s.transmitted = true;
        }
        return true;
    }

    // One continuous lobe's f |cos_i| and pdf (before the lobe's selection probability).
    Vec3 lobe_eval(int k, const Vec3& wi, double cos_i, bool same_side, double& pdf) const {
        pdf = 0;
        const Vec3 zero{0, 0, 0};
        switch (k) {
            case Diffuse:
                if (!same_side || cos_i <= 0) return zero;
                pdf = cos_i * M_1_PI;
                return w_[k] * pdf;
            case Phong: {
                if (!same_side || cos_i <= 0) return zero;
                double c = dot(wi, mirror(n_));
                if (c <= 0) return zero;
                double lobe = std::pow(c, exponent_);
                pdf = (exponent_ + 1.0) / (2.0 * M_PI) * lobe;
                return w_[k] * ((exponent_ + 2.0) / (2.0 * M_PI) * lobe * cos_i);
            }
            case Conductor: {
                if (!same_side || cos_i <= 0) return zero;
                Vec3 m = normalize(wo_ + wi);
                double om = dot(wo_, m);
                if (om <= 0) return zero;
                double D = ggx_d(dot(m, n_), alpha_), g_o = ggx_g1(wo_, m, n_, alpha_);
                pdf = g_o * D / (4.0 * cos_o_);  // visible normals' G1 (wo.m) D / cos_o, over 4 (wo.m)
                double G = g_o * ggx_g1(wi, m, n_, alpha_);
                return w_[k] * (D * G / (4.0 * cos_o_));
            }
            default:
                return dielectric_eval(wi, cos_i, same_side, pdf);
        }
    }

    Vec3 dielectric_eval(const Vec3& wi, double cos_i, bool same_side, double& pdf) const {
        const Vec3 zero{0, 0, 0};
        const Vec3& w = w_[Dielectric];
        if (same_side) {
            if (cos_i <= 0) return zero;
            Vec3 m = normalize(wo_ + wi);
            double om = dot(wo_, m);
            if (om <= 0) return zero;
            double F = fresnel_dielectric(om, eta_i_, eta_t_);
            double D = ggx_d(dot(m, n_), alpha_), g_o = ggx_g1(wo_, m, n_, alpha_);
            pdf = F * g_o * D / (4.0 * cos_o_);
            double G = g_o * ggx_g1(wi, m, n_, alpha_);
            return w * (F * D * G / (4.0 * cos_o_));
        }
        if (cos_i >= 0) return zero;
        // The generalised half vector of a refraction, turned to the wo side.
        Vec3 m = normalize(wo_ * eta_i_ + wi * eta_t_);
        if (dot(m, n_) < 0) m = -m;
        double om = dot(wo_, m), im = dot(wi, m);
        if (om <= 0 || im >= 0) return zero;
        double F = fresnel_dielectric(om, eta_i_, eta_t_);
        if (F >= 1.0) return zero;
        double D = ggx_d(dot(m, n_), alpha_), g_o = ggx_g1(wo_, m, n_, alpha_);
        double denom = eta_i_ * om + eta_t_ * im;
        denom *= denom;
        double jacobian = eta_t_ * eta_t_ * std::fabs(im) / denom;  // d omega_m / d omega_i
        pdf = (1.0 - F) * (g_o * om * D / cos_o_) * jacobian;       // visible normals' density
        double G = g_o * ggx_g1(wi, m, n_, alpha_);
        // f |cos_i| = (1 - F) D G |wi.m| |wo.m| eta_t^2 / (|cos_o| denom), times the radiance scale.
        return w * ((1.0 - F) * D * G * om * jacobian / cos_o_ * radiance_scale());
    }

    Vec3 n_, ng_, wo_;
    double eta_i_ = 1, eta_t_ = 1;
    bool radiance_ = true;
    double exponent_ = 0, alpha_ = 0;
    double cos_o_ = 0;
    bool lambert_ = false;  // the diffuse lobe alone has weight
    Vec3 w_[kLobes];
    double p_[kLobes] = {0, 0, 0, 0};
};

}  // namespace rt
