// BDPT's path vertices and their multiple-importance weights (Veach 1997 section 10.2,
// pbrt-v4's MISWeight, the power heuristic). A path made by strategy (s, t) could also
// have been made by every other split (s', t') with s' + t' = s + t; its weight is
//     w = p_s^2 / sum_i p_i^2,
// each p_i the density of the whole path under strategy i, found as ratios from p_s: moving
// the split one vertex multiplies the density by pdf_rev / pdf_fwd of that vertex, where
// pdf_fwd is the density (per unit area) with which its own subpath made it and pdf_rev the
// density with which the other subpath would have. A delta vertex (a mirror, smooth glass,
// a point light) has density 0 on both sides, counted as 1 in the ratios (they cancel), and
// the strategies that would join the subpaths at it are left out: they can never make such
// a path. So are the strategies rt does not run: (1, 1), and t = 1 for non-pinhole cameras.
// Russian roulette is not in the densities (the weights need only sum to one: each
// strategy's estimate stays unbiased with its own roulette). A medium vertex (a scattering
// event in a participating medium, bdpt_media.h) is a vertex like a surface's whose
// scattering is the Henyey-Greenstein phase function: its densities per unit volume are
// the direction's density over the squared distance, with no cosine (pbrt-v4's
// ConvertDensity); as in pbrt-v4 the free-flight distances' densities are in no
// strategy's density (each strategy samples or estimates the same transmittance, so the
// weights still sum to one).
#pragma once
#include <cmath>
#include <cstdint>
#include <vector>

#include "math.h"
#include "shading/bsdf.h"

namespace rt {

enum class VertexKind : uint8_t { Camera, PointLight, AreaLight, Surface, Medium };

struct PathVertex {
    Vec3 p;
    Vec3 ng, ns;                  // geometric and shading normals on wo's side; an area light's outward normal
    Vec3 wo;                      // toward the vertex before it on its subpath
    Vec3 beta;                    // the subpath's throughput arriving here (radiance or light power)
    Vec3 kd;                      // the textured diffuse colour
    double eta_i = 1, eta_t = 1;  // indices of refraction on wo's side and beyond
    double pdf_fwd = 0, pdf_rev = 0;
    double g = 0;  // a medium vertex's Henyey-Greenstein asymmetry
    int32_t material = -1;
    int32_t light = -1;  // a light endpoint's LightSampler entry
    VertexKind kind = VertexKind::Surface;
    bool delta = false;        // its subpath left it by a delta lobe
    bool connectible = false;  // a continuous lobe: a shadow ray may join it
    // A surface vertex's material read with wo toward its subpath (vertex_bsdf(v, mat, v.wo,
    // radiance): the joins' and splats' BSDF, made once), and whether it is diffuse alone.
    Bsdf bsdf;
    bool lambert = false;
    bool on_surface() const { return kind == VertexKind::Surface || kind == VertexKind::AreaLight; }
};

// A solid-angle density at `from` of the direction toward `to`, as a density per unit
// area at `to` (times |cos| at `to` when it is on a surface).
inline double to_area(double pdf, const PathVertex& from, const PathVertex& to) {
    Vec3 w = to.p - from.p;
    double d2 = dot(w, w);
    if (!(d2 > 0)) return 0;
    if (to.on_surface()) pdf *= std::fabs(dot(to.ng, w)) / std::sqrt(d2);
    return pdf / d2;
}

// The material of surface vertex v read with wo toward direction `wo` (either side of it).
inline Bsdf vertex_bsdf(const PathVertex& v, const Material& mat, const Vec3& wo, bool radiance) {
    const bool flip = dot(wo, v.ng) < 0;
    return Bsdf(mat, v.kd, flip ? -v.ns : v.ns, flip ? -v.ng : v.ng, wo, flip ? v.eta_t : v.eta_i,
                flip ? v.eta_i : v.eta_t, radiance);
}

// The solid-angle density with which surface vertex v, reached from direction wa, scatters
// toward wb.
inline double scatter_pdf(const PathVertex& v, const Material& mat, const Vec3& wa, const Vec3& wb) {
    if (v.lambert) {  // Bsdf::eval's diffuse lobe alone: the same arithmetic, without making the Bsdf
        const bool flip = dot(wa, v.ng) < 0;
        const Vec3 n = flip ? -v.ns : v.ns, ng = flip ? -v.ng : v.ng;
        if (dot(wa, n) <= 0) return 0;
        const double cos_i = dot(wb, n);
        if (!(dot(wb, ng) > 0) || cos_i <= 0) return 0;
        return cos_i * M_1_PI;
    }
    double pdf = 0;
    vertex_bsdf(v, mat, wa, true).eval(wb, pdf);
    return pdf;
}

// What a strategy (s, t) changes in its subpaths' densities before the weight is found
// (pbrt's ScopedAssignments): the reverse densities of the join's two vertices on each
// side, and for s = 1 the light vertex it sampled (its density as a light subpath's start).
struct JoinDensities {
    double pt_rev = 0, pt_minus_rev = 0;  // camera vertices t - 1 and t - 2
    double qs_rev = 0, qs_minus_rev = 0;  // light vertices s - 1 and s - 2
    double q0_fwd = 0;                    // s = 1: the sampled light vertex's pdf_fwd
    bool q0_delta_light = false;          // s = 1: it is a point light
};

// The power-heuristic weight of strategy (s, t) for the path of light vertices
// lit[0..s-1] and camera vertices cam[0..t-1]. t1: whether t = 1 strategies are run.
inline double mis_weight(const std::vector<PathVertex>& cam, int t, const std::vector<PathVertex>& lit, int s,
                         const JoinDensities& j, bool t1) {
    if (s + t == 2) return 1;
    auto remap0 = [](double f) { return f != 0 ? f : 1.0; };
    double sum = 0, r = 1;
    // Splits moved toward the camera: strategy (s + t - i, i).
    for (int i = t - 1; i > 0; --i) {
        const PathVertex& v = cam[i];
        double rev = i == t - 1 ? j.pt_rev : i == t - 2 ? j.pt_minus_rev : v.pdf_rev;
        r *= remap0(rev) / remap0(v.pdf_fwd);
        bool delta = i == t - 1 ? false : v.delta;
        bool delta_before = cam[i - 1].delta;
        bool run = i > 1 || (t1 && s + t - 1 != 1);
        if (!delta && !delta_before && run) sum += r * r;
    }
    // Splits moved toward the light: strategy (i, s + t - i).
    r = 1;
    for (int i = s - 1; i >= 0; --i) {
        if (s == 1) {  // the light vertex is the sample, not lit[0]
            r *= remap0(j.qs_rev) / remap0(j.q0_fwd);
            if (!j.q0_delta_light) sum += r * r;
            break;
        }
        const PathVertex& v = lit[i];
        double rev = i == s - 1 ? j.qs_rev : i == s - 2 ? j.qs_minus_rev : v.pdf_rev;
        r *= remap0(rev) / remap0(v.pdf_fwd);
        bool delta = i == s - 1 ? false : v.delta;
        bool delta_before = i > 0 ? lit[i - 1].delta : v.kind == VertexKind::PointLight;
        if (!delta && !delta_before) sum += r * r;
    }
    double w = 1.0 / (1.0 + sum);
    return std::isfinite(w) ? w : 0.0;
}

}  // namespace rt
