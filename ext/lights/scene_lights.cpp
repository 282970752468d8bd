#include "lights/scene_lights.h"

#include "scene.h"

namespace rt {

namespace {

// The rectangle (x, z in [-1, 1] at y = 0, normal +y) onto each face of the unit box
// [0, 1]^3, its normal outward: top, bottom, +x, -x, +z, -z (rows of a 4x4, the last row
// 0 0 0 1 left out).
constexpr double kBoxFaces[6][3][4] = {
    {{0.5, 0, 0, 0.5}, {0, 1, 0, 1}, {0, 0, 0.5, 0.5}},  {{0.5, 0, 0, 0.5}, {0, -1, 0, 0}, {0, 0, -0.5, 0.5}},
    {{0, 1, 0, 1}, {-0.5, 0, 0, 0.5}, {0, 0, 0.5, 0.5}}, {{0, -1, 0, 0}, {0.5, 0, 0, 0.5}, {0, 0, 0.5, 0.5}},
    {{0.5, 0, 0, 0.5}, {0, 0, -0.5, 0.5}, {0, 1, 0, 1}}, {{0.5, 0, 0, 0.5}, {0, 0, 0.5, 0.5}, {0, -1, 0, 0}},
};

// world_from_object after face f as 4x4 products summed from the first term on, starting
// at 0 (the way the lights were always made, so each face's matrix keeps its bits).
Affine box_face(const Affine& w, int f) {
    Affine r;
    for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 4; ++k) {
            double x = 0;
            for (int j = 0; j < 3; ++j) x += w.m[i][j] * kBoxFaces[f][j][k];
            x += w.m[i][3] * (k == 3 ? 1.0 : 0.0);
            r.m[i][k] = x;
        }
    return r;
}

}  // namespace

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
    for (size_t i = 0; i < prims.size(); ++i) {
        const AnalyticPrim& p = prims[i];
        if (!emits(p.material)) continue;
        if (p.kind == ShapeKind::Sphere) add(AreaShape::Sphere, p, p.world_from_object, i);
        if (p.kind == ShapeKind::Disc) add(AreaShape::Disc, p, p.world_from_object, i);
        if (p.kind == ShapeKind::Rectangle) add(AreaShape::Rectangle, p, p.world_from_object, i);
    }
    for (size_t i = 0; i < prims.size(); ++i)
        if (prims[i].kind == ShapeKind::Box && emits(prims[i].material))
            for (int f = 0; f < 6; ++f) add(AreaShape::Rectangle, prims[i], box_face(prims[i].world_from_object, f), i);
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
