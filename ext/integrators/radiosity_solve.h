// Progressive-refinement radiosity (Cohen, Chen, Wallace and Greenberg 1988) on the patch
// mesh of radiosity_mesh.h, solved once a render before the camera pass (radiosity.h).
//
// 1. Direct light: at every vertex, the irradiance from each emissive face (each of its
//    patches' projected solid angle (radiosity_formfactor.h) times the share of
//    light_samples^2 stratified visibility rays to it that get through) and from each
//    point light (pi colour falloff cos, a visibility ray).
// 2. Adaptive subdivision: an element is split in four where the direct light at its edge
//    midpoints and centre differs from the bilinear guess from its corners by more than
//    sqrt(tolerance) of the mean reflected radiance, worst first, up to kRadLevels levels
//    and 60% of max_patches elements (shadow edges and the bright spot under a light are
//    meshed finely, smooth walls stay coarse). Point lights' shadows count too, though the
//    camera traces their light again (radiosity.cpp): the elements they add are where the
//    light passed on changes.
// 3. Shooting: the patch with the most unshot power (area x radiance received and not yet
//    passed on) shoots it to every vertex in front of it (its projected solid angle times
//    the mean over shoot_samples^2 stratified visibility rays of the unshot radiance of
//    the element each ray ends on: form factors by ray casting with visibility); an
//    element's new unshot radiance is kd / pi times its corners' mean new irradiance. Until the unshot
//    power is below `tolerance` of the power the lights emitted.
// 4. Refinement: where an element's corners still differ by more than twice that
//    threshold (an indirect shadow, a contact), it splits and its new corners gather the
//    solution (direct light plus a ray to each patch), up to max_patches elements.
//
// Every random number is a hash of the seed and what it samples, and each step is joined
// in a fixed order, so the solution is the same at any thread count.
#pragma once
#include <cstdint>
#include <memory>
#include <string>

#include "integrators/radiosity_mesh.h"
#include "scene.h"

namespace rt {

struct RadiosityParams {
    double patch_size = 0;        // 0: the scene's bounding-box diagonal / 12
    double tolerance = 0.001;     // unshot power left, over the power emitted
    int64_t max_patches = 10000;  // elements
    uint32_t seed = 0;
    int threads = 0;
    int light_samples = 8;  // per side: light_samples^2 points on each emissive face for each vertex
    int shoot_samples = 2;  // per side: points on a shooting patch
    // The shutter, as the camera's rays' times (raytracer/driver.py core_shutter): the
    // visibility rays between still surfaces look at times spread over it, so that a moving
    // solid's shadow on them is its blur (radiosity_solve.cpp When).
    double shutter_open = 0, shutter_close = 0;
};

struct RadiosityStats {
    size_t patches = 0, elements = 0, vertices = 0, shots = 0;
    double unshot = 0;   // the unshot power left over the power emitted
    double emitted = 0;  // the lights' power (sum over RGB of area x radiance; a point light 4 pi colour)
    uint64_t rays = 0;
    double patch_size = 0;
    bool converged = true;
};

struct RadiositySolution {
    RadiosityMesh mesh;
    RadiosityParams params;
    RadiosityStats stats;
    uint64_t fingerprint = 0;  // of the scene's carried geometry, materials, lights and the params
};

// Meshes and solves `scene` (committed). GIL-free; uses params.threads workers.
std::shared_ptr<RadiositySolution> solve_radiosity(const Scene& scene, const RadiosityParams& params);

// What the solver and its file (radiosity_io.cpp) share: the faces at the params' patch
// size (its default resolved into params), and the fingerprint of the scene and params.
void build_radiosity_mesh(const Scene& scene, RadiosityParams& params, RadiosityMesh& mesh);
uint64_t radiosity_fingerprint(const Scene& scene, const RadiosityParams& params, const RadiosityMesh& mesh);

// The solution to a file, and back: null if the file is not a solution of this scene with
// these params (its fingerprint differs) or of another version of the format; throws
// std::runtime_error if it cannot be read.
void save_radiosity(const RadiositySolution& solution, const std::string& path);
std::shared_ptr<RadiositySolution> load_radiosity(const Scene& scene, const RadiosityParams& params,
                                                  const std::string& path);

}  // namespace rt
