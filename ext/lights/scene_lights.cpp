#include "lights/scene_lights.h"

#include "scene.h"

namespace rt {

std::vector<AreaLight> find_area_lights(const Scene& scene) {
    const std::vector<Material>& materials = scene.materials;
    auto emits = [&](int32_t m) { return m >= 0 && (size_t)m < materials.size() && materials[m].emissive(); };
    const std::vector<AnalyticPrim>& prims = scene.analytic().prims;
    std::vector<AreaLight> out;
    auto add = [&](AreaShape shape, const AnalyticPrim& p, const Affine& m, size_t solid) {
        AreaLight a = make_area_light(shape, p.material, m);
        a.solid = (int32_t)solid;
        Affine prim_from_world;
        if (const Motion* mo = scene.analytic_motion(a.solid, prim_from_world))
            a.motion = std::make_shared<AreaLightMotion>(AreaLightMotion{*mo, compose(prim_from_world, m)});
        out.push_back(std::move(a));
    };
    // A kind's trait says what its emissive primitives become (shapes/shape.h, emitters):
    // the one-light kinds first, in primitive order, then the kinds of several lights.
    for (bool several : {false, true})
        for (size_t i = 0; i < prims.size(); ++i) {
            const AnalyticPrim& p = prims[i];
            if (!emits(p.material)) continue;
            with_shape(
                p.kind,
                [&](auto s) {
                    using S = decltype(s);
                    if constexpr (S::emitters > 0) {
                        constexpr ShapeKind k = kind_of<typename S::Emitter>();
                        static_assert(k == ShapeKind::Sphere || k == ShapeKind::Disc || k == ShapeKind::Rectangle,
                                      "lights/area_light.h samples spheres, discs and rectangles");
                        if ((S::emitters > 1) != several) return;
                        for (int f = 0; f < S::emitters; ++f) add(k, p, S::emitter(p.world_from_object, f), i);
                    }
                },
                [] {});
        }
    const std::vector<MeshInstance>& instances = scene.instances();
    for (size_t i = 0; i < instances.size(); ++i) {
        const MeshInstance& inst = instances[i];
        if (!emits(inst.material)) continue;
        const Mesh& m = inst.shape->mesh();
        AreaLight a = make_mesh_light(m.positions.data(), m.triangles.data(), m.triangle_count(), inst.material,
                                      inst.world_from_object);
        a.solid = (int32_t)(prims.size() + i);  // Scene::surface's numbering: analytic primitives, then instances
        out.push_back(std::move(a));
    }
    return out;
}

}  // namespace rt
