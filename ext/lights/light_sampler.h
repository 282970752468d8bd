// Next-event estimation for the path tracer and the photon mapper: one light is picked
// per shading point, and a direction toward it drawn. The lights are
//   point lights      delta lights (gr.light); a spherical one's direction spread over its
//                     cone as under Whitted. They are not geometry: rays never hit them.
//   area lights       emissive spheres, discs, rectangles, boxes and meshes
//                     (lights/area_light.h), also hit by rays
//   the background    a colour, gradient or environment image, hit by rays that leave
// A light is picked in proportion to its power (pi x mean emission x area; for a point
// light pi x 4 pi x its mean colour, see below); a non-black background gets half the picks when
// there are other lights (its power has no finite area to go by), all of them otherwise.
//
// A classic point light of colour c and falloff (c0, c1, c2) gives the irradiance
//     E = pi c cos(theta) / (c0 + c1 d + c2 d^2),
// so that a white Lambertian surface (f = 1 / pi) facing it shows c times the falloff,
// exactly as under the Whitted integrator: switching a classic scene to the path tracer
// keeps its direct light and adds the indirect. (A physical point light of intensity I is
// falloff {0, 0, 1} with c = I / pi.)
#pragma once
#include <algorithm>
#include <memory>
#include <utility>
#include <vector>

#include "lights/area_light.h"
#include "lights/background.h"
#include "lights/sphere_light.h"
#include "shading/bsdf.h"
#include "shading/material.h"

namespace rt {

struct LightSample {
    Vec3 dir;            // unit, toward the light
    double dist;         // to the light (a shadow ray stops short of it); INFINITY: the background
    Vec3 li;             // what f |cos| is multiplied by: the arriving radiance over the sample's density
    double pdf;          // solid-angle density including the pick (0 for a delta light)
    int32_t entry = -1;  // the light picked (LightSampler's numbering: kind_of, index_of)
    Vec3 n{0, 0, 0};     // an area light's outward normal at the sample point
};

// What a light sends, its flux (RGB): light picking and photon emission both go by it.
// A point light's follows from its irradiance E = pi c cos / falloff (above), 4 pi x pi c;
// an emitter's is pi L_e A (a Lambertian emitter's radiant exitance times its area).
inline Vec3 point_light_flux(const PointLight& l) { return l.colour * (4.0 * M_PI * M_PI); }
inline Vec3 area_light_flux(const AreaLight& a, const std::vector<Material>& materials) {
    return materials[a.material].emission * (M_PI * area_light_area(a));
}

class LightSampler {
  public:
    enum Kind : int32_t { Point = 0, Area = 1, Sky = 2 };

    LightSampler(const std::vector<PointLight>& points, const std::vector<AreaLight>& area,
                 const std::vector<Material>& materials, const Background& sky)
        : points_(points), area_(area), materials_(materials), sky_(sky) {
        std::vector<double> w;
        for (size_t i = 0; i < points.size(); ++i) {
            entries_.push_back({Point, (int32_t)i});
            w.push_back(std::max(0.0, mean(point_light_flux(points[i]))));
        }
        for (size_t i = 0; i < area.size(); ++i) {
            entries_.push_back({Area, (int32_t)i});
            w.push_back(std::max(0.0, mean(area_light_flux(area[i], materials))));
        }
        double total = 0;
        for (double x : w) total += x;
        bool sky_lit = !sky.black();
        if (sky_lit) {
            // Half the picks (or all of them) to the background.
            double share = total > 0 ? total : 1.0;
            entries_.push_back({Sky, 0});
            w.push_back(share);
            total += share;
        }
        for (size_t i = 0; i < w.size(); ++i) {
            double p = total > 0 ? w[i] / total : 0.0;
            entries_[i].p = p;
            entries_[i].inv_p = p > 0 ? 1.0 / p : 0.0;
            cdf_.push_back((cdf_.empty() ? 0.0 : cdf_.back()) + p);
            if (entries_[i].kind == Area && area[entries_[i].index].solid >= 0)
                light_of_solid_.push_back({area[entries_[i].index].solid, (int32_t)i});
            if (entries_[i].kind == Sky) sky_p_ = p;
        }
        if (!cdf_.empty()) cdf_.back() = 1.0;
        // Sorted by solid, the first of a solid's lights first (a box's faces share one).
        std::stable_sort(light_of_solid_.begin(), light_of_solid_.end(),
                         [](const auto& a, const auto& b) { return a.first < b.first; });
    }

    bool empty() const { return cdf_.empty() || cdf_.back() <= 0; }
    // Whether sample() reads its u_pick: with one light it has nothing to pick.
    bool picks() const { return cdf_.size() > 1; }
    // The light sample() picks with u_pick: its kind and its index among the point or the
    // area lights (what rt explain names, integrators/recorder.h).
    struct Picked {
        Kind kind;
        int32_t index;
    };
    Picked picked(double u_pick) const {
        size_t i = picks() ? (size_t)(std::upper_bound(cdf_.begin(), cdf_.end(), u_pick) - cdf_.begin()) : 0;
        if (i >= entries_.size()) i = entries_.size() - 1;
        return {entries_[i].kind, entries_[i].index};
    }

    // A light sample seen from p by a ray at shutter fraction `time` (a moving emitter is
    // sampled where it is then). False when the picked light sends nothing toward p.
    bool sample(const Vec3& p, double time, double u_pick, double u1, double u2, LightSample& s) const {
        if (empty()) return false;
        size_t i = picks() ? (size_t)(std::upper_bound(cdf_.begin(), cdf_.end(), u_pick) - cdf_.begin()) : 0;
        if (i >= entries_.size()) i = entries_.size() - 1;
        const Entry& e = entries_[i];
        if (!(e.p > 0)) return false;
        switch (e.kind) {
            case Point: {
                const PointLight& l = points_[e.index];
                Vec3 to = l.position - p;
                double d = length(to);
                if (!(d > 0)) return false;
                Vec3 arriving = l.colour * (M_PI * l.attenuation(d) / e.p);
                if (l.radius > 0 && d > l.radius) {
                    ConeSample c = sample_sphere_cone(to, d, l.radius, u1, u2);
                    s = {c.dir, c.dist, arriving, 0.0};
                } else {
                    s = {to / d, d, arriving, 0.0};
                }
                s.entry = (int32_t)i;
                return true;
            }
            case Area: {
                const AreaLight& a = area_[e.index];
                EmitterSample es;
                Vec3 n;
                bool ok = a.motion ? sample_area_light(moved(a, time), p, u1, u2, es, &n)
                                   : sample_area_light(a, p, u1, u2, es, &n);
                if (!ok || !(es.weight > 0)) return false;
                const Vec3& le = materials_[a.material].emission;
                s = {es.dir, es.dist, le * (es.weight * e.inv_p), e.p / es.weight, (int32_t)i, n};
                return true;
            }
            default: {
                double pdf;
                Vec3 d = sky_.sample(u1, u2, pdf);
                if (!(pdf > 0)) return false;
                s = {d, INFINITY, sky_.radiance(d) / (pdf * e.p), pdf * e.p, (int32_t)i};
                return true;
            }
        }
    }

    // The density (solid angle, pick included) with which sample() from p at `time` reaches
    // the point y (normal n_y) of the emissive primitive `solid`; 0 for emitters it never samples.
    double emitter_pdf(int32_t solid, double time, const Vec3& p, const Vec3& y, const Vec3& n_y) const {
        auto it = std::lower_bound(light_of_solid_.begin(), light_of_solid_.end(), solid,
                                   [](const auto& a, int32_t s) { return a.first < s; });
        if (it == light_of_solid_.end() || it->first != solid) return 0;
        int32_t i = it->second;
        // A box's six faces are six lights picked by area: p_face / area_face is the same
        // for all of them, so the first face's pick and area serve for any face.
        const AreaLight& a = area_[entries_[i].index];
        return entries_[i].p * (a.motion ? area_light_pdf(moved(a, time), p, y, n_y) : area_light_pdf(a, p, y, n_y));
    }

    // The lights as sample() numbers them (LightSample::entry): for BDPT's light subpaths.
    size_t count() const { return entries_.size(); }
    Kind kind_of(size_t i) const { return entries_[i].kind; }
    int32_t index_of(size_t i) const { return entries_[i].index; }
    double pick_of(size_t i) const { return entries_[i].p; }
    // The light of emissive primitive `solid` (a box's first face), or -1.
    int32_t entry_of_solid(int32_t solid) const {
        auto it = std::lower_bound(light_of_solid_.begin(), light_of_solid_.end(), solid,
                                   [](const auto& a, int32_t s) { return a.first < s; });
        return it == light_of_solid_.end() || it->first != solid ? -1 : it->second;
    }

    // The density with which sample() picks background direction d.
    double background_pdf(const Vec3& d) const { return sky_p_ > 0 ? sky_p_ * sky_.pdf(d) : 0.0; }

  private:
    struct Entry {
        Kind kind;
        int32_t index;
        double p = 0;      // probability of being picked
        double inv_p = 0;  // and its inverse
    };
    const std::vector<PointLight>& points_;
    const std::vector<AreaLight>& area_;
    const std::vector<Material>& materials_;
    const Background& sky_;
    std::vector<Entry> entries_;
    std::vector<double> cdf_;
    std::vector<std::pair<int32_t, int32_t>> light_of_solid_;  // (SurfaceHit::solid, index in entries_)
    double sky_p_ = 0;
};

// The power heuristic (beta = 2) weight of a strategy of density a against one of density b.
inline double power_heuristic(double a, double b) {
    if (!(a > 0)) return 0;
    double a2 = a * a, b2 = b * b;
    return a2 / (a2 + b2);
}

}  // namespace rt
