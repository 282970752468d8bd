// The Whitted-style split of a hit on a mirror or a smooth dielectric into one reflected and
// one refracted ray, shared by the camera passes that follow specular paths only (Whitted's
// and radiosity's). The weights are left to the caller so each multiplies its throughput in
// its own order (the images keep their bits).
#pragma once
#include "integrators/common.h"
#include "shading/fresnel.h"

namespace rt {

struct SpecularSplit {
    Vec3 mirror;            // the mirror ray's weight: reflect, plus Fresnel's (or all, on TIR) share of transmit
    bool refracts = false;  // a refracted ray continues, direction t_dir, weight transmit * (1 - F)
    Vec3 t_dir;
    double F = 0;  // Fresnel reflectance at the interface
    double eta_i = 1, eta_t = 1;
    MediumStack after;  // the media the refracted ray is inside
};

// Ray direction d hits s (material mat, shading normal ns) from inside `media`.
inline SpecularSplit specular_split(const Scene& scene, const MediumStack& media, const SurfaceHit& s,
                                    const Material& mat, const Vec3& d, const Vec3& ns) {
    SpecularSplit out;
    out.mirror = mat.reflect;
    if (!mat.transparent()) return out;
    out.after = cross_interface(scene, media, s, mat, out.eta_i, out.eta_t);
    out.F = fresnel_dielectric(-dot(d, ns), out.eta_i, out.eta_t);
    const double eta = out.eta_i / out.eta_t;
    bool ok = out.F < 1.0 && refract(d, ns, eta, out.t_dir);
    // A bumped normal can bend the refracted ray back out: use the face.
    if (ok && dot(out.t_dir, s.ng) >= 0) ok = refract(d, s.ng, eta, out.t_dir) && dot(out.t_dir, s.ng) < 0;
    out.refracts = ok;
    if (ok)
        out.mirror += mat.transmit * out.F;
    else
        out.mirror += mat.transmit;  // total internal reflection
    return out;
}

// The mirror direction about ns; a shading normal can mirror a ray below the real surface,
// and then the face's normal is used.
inline Vec3 mirror_direction(const Vec3& d, const Vec3& ns, const Vec3& ng) {
    Vec3 r = normalize(reflect(d, ns));
    if (dot(r, ng) <= 0) r = normalize(reflect(d, ng));
    return r;
}

}  // namespace rt
