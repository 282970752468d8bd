// Photon mapping for caustics (integrator='photon'; Jensen's caustic map, course notes
// chapter 25). Before the camera pass, photons leave the lights and are followed through
// mirrors and smooth glass (delta lobes) only; where one lands on a surface with a
// diffuse, Phong or rough lobe after at least one such bounce, it is stored: the caustic
// map holds exactly the light paths L S+ D. The camera pass (render_path with
// PathSettings::caustics, integrators/path.cpp) then takes, at each such surface, direct
// light by light sampling plus the caustic radiance
//     L_c(x, wo) = sum over the k nearest photons p of f(x, wi_p, wo) Phi_p / (pi r^2),
// r the distance to the k-th, and follows mirrors and glass as the Whitted integrator does.
//
// Photons are emitted in proportion to the lights' power: a point light of colour c
// sends the flux 4 pi (pi c) (the intensity that gives its Whitted brightness,
// lights/light_sampler.h; its falloff is not applied: photons spread as 1/d^2), an area
// light pi L_e A, cosine-distributed about its normal. The background sends none.
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include "integrators/photon_map.h"
#include "lights/area_light.h"
#include "scene.h"

namespace rt {

struct PhotonSettings {
    uint64_t photons = 200000;  // photons emitted (those that reach no caustic are not stored)
    int max_depth = 16;         // as PathSettings::max_depth: a photon path of s segments makes camera paths of s + 1
    uint32_t seed = 0;
    int threads = 0;
};

struct CausticMap {
    PhotonMap map;
    uint64_t emitted = 0;  // photons sent out (each stored photon's power is already divided by it)
    double radius = 0;     // farthest photon a caustic estimate takes (see trace_caustic_photons)
};

// Traces the photons in parallel; the map is the same at any thread count (photon i's
// random numbers depend only on i and the seed, and chunks are joined in order).
std::shared_ptr<CausticMap> trace_caustic_photons(const Scene& scene, const std::vector<AreaLight>& area,
                                                  const PhotonSettings& settings);

}  // namespace rt
