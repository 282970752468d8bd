// The radiosity integrator (integrators/radiosity_solve.h solves, once a render; this is
// the camera pass that reads the solution). Where a camera ray meets a meshed surface it
// takes the surface's emission (its front) and kd / pi times the irradiance of the solution
// interpolated bilinearly inside the element (kd after the texture); mirrors and glass are
// followed as the Whitted integrator does (reflect, and the Fresnel split of transmit;
// roughness ignored). The solution is view-independent: another camera reuses it.
//
// A diffuse surface the mesh does not carry (a CSG solid, a cylinder, an implicit surface,
// a moving primitive: RadiosityMesh::skipped) is lit where the camera sees it by final
// gathering: one light sample with its shadow ray (direct light, as the path tracer's)
// and one cosine-distributed ray whose hit on a meshed surface gives that surface's
// radiosity (the light of every bounce the solution holds). Such a surface passes no light
// on to others, and its image has the noise of those two samples.
#pragma once
#include <memory>

#include "cameras/camera.h"
#include "integrators/common.h"
#include "integrators/radiosity_solve.h"
#include "lights/area_light.h"
#include "lights/environment.h"
#include "sampling/sampler.h"
#include "scene.h"

namespace rt {

struct RadiositySettings {
    Vec3 background_top{0, 0, 0}, background_bottom{0, 0, 0};
    Environment environment;
    int max_depth = 5;  // mirror / refraction bounces after the primary hit (as Whitted's)
    double min_throughput = 1e-3;
    int threads = 0;
    bool texture_filtering = true;
    // The gathering at surfaces the mesh does not carry: its sampler and seed, and the
    // scene's area lights (null: none).
    SamplerKind sampler = SamplerKind::Sobol;
    uint32_t seed = 0;
    std::shared_ptr<const std::vector<AreaLight>> area_lights;
    std::shared_ptr<const RadiositySolution> solution;  // null: every surface black but emitters
};

RayCounts render_radiosity(const Scene& scene, const Camera& camera, const SampleBatch& samples,
                           const RadiositySettings& settings, const SampleOutputs& out);

}  // namespace rt
