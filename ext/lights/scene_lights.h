// The area lights of a scene, found by the core from the primitives and materials it holds
// (gr-api.md, "Emission"): what each kind's trait says (shapes/shape.h, emitters): every
// emissive sphere, disc and rectangle one light, every emissive box six (its faces, as
// rectangles); every emissive mesh instance one (over all its triangles). CSG solids and
// the other shapes glow where rays hit them but light nothing.
#pragma once
#include <vector>

#include "lights/area_light.h"

namespace rt {

class Scene;

// The lights in the order light picking has always seen them (images depend on it): the
// single-light primitives in primitive order, then the boxes' faces, then the mesh
// instances. Each knows its primitive (AreaLight::solid), and one on a moving analytic
// primitive moves with it.
std::vector<AreaLight> find_area_lights(const Scene& scene);

}  // namespace rt
