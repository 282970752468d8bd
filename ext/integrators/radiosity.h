// The radiosity integrator (integrators/radiosity_solve.h solves, once a render; this is
// the camera pass that reads the solution). Where a camera ray meets a meshed surface it
// takes the surface's emission (its front) and kd / pi times the irradiance of the solution
// interpolated bilinearly inside the element (kd after the texture); mirrors and glass are
// followed as the Whitted integrator does (reflect, and the Fresnel split of transmit;
// roughness ignored). The solution is view-independent: another camera reuses it.
#pragma once
#include <memory>

#include "cameras/camera.h"
#include "integrators/common.h"
#include "integrators/radiosity_solve.h"
#include "lights/environment.h"
#include "scene.h"

namespace rt {

struct RadiositySettings {
    Vec3 background_top{0, 0, 0}, background_bottom{0, 0, 0};
    Environment environment;
    int max_depth = 5;  // mirror / refraction bounces after the primary hit (as Whitted's)
    double min_throughput = 1e-3;
    int threads = 0;
    bool texture_filtering = true;
    std::shared_ptr<const RadiositySolution> solution;  // null: every surface black but emitters
};

RayCounts render_radiosity(const Scene& scene, const Camera& camera, const SampleBatch& samples,
                           const RadiositySettings& settings, const SampleOutputs& out);

}  // namespace rt
