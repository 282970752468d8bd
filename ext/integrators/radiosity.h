// The radiosity integrator (integrators/radiosity_solve.h solves, once a render; this is
// the camera pass that reads the solution). Where a camera ray meets a meshed surface it
// takes the surface's emission (its front) and kd / pi times the irradiance of the solution
// interpolated bilinearly inside the element (kd after the texture); mirrors and glass are
// followed as the Whitted integrator does (reflect, and the Fresnel split of transmit;
// roughness ignored). The solution is view-independent: another camera reuses it.
//
// Point lights' direct light is traced again at a meshed surface (a shadow ray a light;
// the solution's point-light part left out there), so their shadows are sharp.
//
// A diffuse surface the mesh does not carry (a CSG solid, an implicit surface, a moving
// primitive: RadiosityMesh::skipped), and a fine mesh's clusters, are lit where the camera
// sees them by final gathering: the point lights traced, emitter samples with their shadow
// rays (direct light, as the path tracer's) and cosine-distributed rays whose hit on a
// meshed surface gives that surface's radiosity (the light of every bounce the solution
// holds), `gathers` of each a camera sample. An unmeshed surface passes no light on to others (a cluster does), and
// its image has the noise of those samples.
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
    // Light samples and gather rays a camera sample takes at a surface it gathers: enough
    // that a pixel has 16 (the driver's choice: 16 / spp, at least 1).
    int gathers = 1;
};

RayCounts render_radiosity(const Scene& scene, const Camera& camera, const SampleBatch& samples,
                           const RadiositySettings& settings, const SampleOutputs& out);

}  // namespace rt
