// The flattened scene the core traces: one Embree scene over every primitive. Analytic
// shapes live in one user geometry; each distinct mesh is one Embree triangle scene,
// placed by single-level instances (the DAG is flattened in Python before it gets here).
#pragma once
#include <embree3/rtcore.h>

#include <memory>
#include <mutex>
#include <vector>

#include "csg/csg.h"  // CSG trees, and MeshShape (shapes/mesh_shape.h)
#include "lights/area_light.h"
#include "math.h"
#include "media/medium.h"
#include "shading/material.h"
#include "shapes/analytic.h"
#include "shapes/mesh.h"
#include "textures/texture.h"
#include "tracing.h"

namespace rt {

struct MeshInstance {
    std::shared_ptr<MeshShape> shape;
    int32_t material;
    Affine world_from_object, object_from_world;  // at shutter open
    int32_t motion = -1;                          // index in Scene's instance motions, or -1: static
};

// What a ray hit, in world space, ready for shading.
struct SurfaceHit {
    Vec3 p;   // hit point
    Vec3 ng;  // geometric normal, unit, facing the incoming ray
    Vec3 ns;  // shading normal, unit, same side as ng
    int32_t material;
    // Which solid was hit (one per top-level primitive or mesh instance; a CSG solid is one
    // solid whatever leaf was hit): refraction tracks the media a ray is inside by solid.
    int32_t solid = -1;
    bool front = true;  // the ray arrived from the outside (against the outward normal)
    // Surface parameterisation for textures and bumps: (u, v) texture coordinates and the
    // world-space derivatives of the hit point along them (not normalised; zero if unknown).
    double u = 0, v = 0;
    Vec3 dpdu, dpdv;
    Vec3 p_obj;  // hit point in the primitive's object frame (solid textures)
};

class Scene {
  public:
    Scene();
    ~Scene();
    Scene(const Scene&) = delete;
    Scene& operator=(const Scene&) = delete;

    // params: shape_param_count(kind) doubles (torus radius, quadric coefficients), or null.
    // at_close: the transform at shutter close for a moving primitive (motion/motion.h), or
    // null; one equal to world_from_object is static too. With count > 1, at_close points at
    // the transforms at `count` evenly spaced steps after open, the last at close (keyframes).
    void add_analytic(ShapeKind kind, const Affine& world_from_object, int32_t material, const double* params = nullptr,
                      const Affine* at_close = nullptr, size_t count = 1);
    // Room for n more analytic primitives: a scene of 10^6 boxes then holds them once,
    // not up to twice over while the vector grows.
    void reserve_analytic(size_t n) { analytic_.prims.reserve(analytic_.prims.size() + n); }
    // A CSG solid, placed by add_csg_instance (as often as the DAG reaches it); returns its id.
    uint32_t add_csg(std::unique_ptr<CsgTree> tree);
    void add_csg_instance(uint32_t tree, const Affine& world_from_object, const Affine* at_close = nullptr,
                          size_t count = 1);
    void add_mesh_instance(std::shared_ptr<MeshShape> shape, const Affine& world_from_object, int32_t material,
                           const Affine* at_close = nullptr, size_t count = 1);
    void commit();
    // Replaces the materials (and forgets the area lights found with the old ones). Their
    // media index the scene's media, so set_media comes first.
    void set_materials(std::vector<Material> m);
    // The participating media (media/medium.h) the materials' insides index, and the one
    // filling the space outside every solid (fog: an index, or -1 for none).
    void set_media(std::vector<Medium> m, int32_t fog);

    std::vector<Material> materials;  // set through set_materials
    std::vector<Medium> media;        // set through set_media
    int32_t fog = -1;
    // The medium a ray travels in when the innermost solid it entered has material
    // `inside` (-1: it is outside all of them), or null for none.
    const Medium* medium_in(int32_t inside) const {
        const int32_t k = inside >= 0 ? materials[inside].medium : fog;
        return k >= 0 ? &media[k] : nullptr;
    }
    // Whether rays can meet media or index-matched boundaries (Material::null_boundary):
    // the path tracer then samples media and sends shadow rays through such boundaries.
    bool volumetric() const { return !media.empty() || null_boundaries_; }
    // Where medium m's density grid lies when it fills solid `solid` (SurfaceHit::solid):
    // the solid's world box at shutter open. False for a homogeneous medium (or a solid
    // with an empty box).
    bool placed_grid(const Medium& m, int32_t solid, PlacedGrid& g) const {
        if (!m.density || solid < 0 || (size_t)solid >= solid_boxes_.size()) return false;
        const Bounds3& b = solid_boxes_[solid];
        const Vec3 size = b.hi - b.lo;
        if (!(size.x > 0 && size.y > 0 && size.z > 0)) return false;
        g = {m.density.get(), b.lo, size};
        return true;
    }
    std::vector<PointLight> lights;
    std::vector<Texture> textures;  // indexed by Material::texture and Material::bump

    RTCScene handle() const { return scene_; }
    size_t analytic_count() const { return analytic_.prims.size(); }
    size_t instance_count() const { return instances_.size(); }
    size_t moving_count() const { return analytic_.motions.size() + instance_motions_.size(); }
    const AnalyticSet& analytic() const { return analytic_; }
    const std::vector<MeshInstance>& instances() const { return instances_; }
    // The analytic primitives that are volumes (gr.volume: media/volume.h), found at commit.
    const std::vector<uint32_t>& volumes() const { return volumes_; }
    // The scene's emissive primitives as lights (lights/scene_lights.h), found once from its
    // primitives and materials and kept until either changes; never null.
    std::shared_ptr<const std::vector<AreaLight>> area_lights() const;
    // The motion of analytic primitive `solid` (SurfaceHit::solid), or null if it is not
    // an analytic primitive or does not move; object_from_world gets its frame at open.
    const Motion* analytic_motion(int32_t solid, Affine& object_from_world) const {
        if (solid < 0 || (size_t)solid >= analytic_.prims.size()) return nullptr;
        const AnalyticPrim& p = analytic_.prims[solid];
        if (p.motion < 0) return nullptr;
        object_from_world = p.object_from_world;
        return &analytic_.motions[p.motion];
    }
    // Whether solid (SurfaceHit::solid) moves while the shutter is open; and a point p and
    // normal n on it at shutter fraction `time` moved to where they are at shutter open
    // (unchanged for a solid that does not move).
    bool moves(int32_t solid) const;
    void at_shutter_open(int32_t solid, float time, Vec3& p, Vec3& n) const;
    // Turns an Embree hit of ray r into a world-space surface point (moving primitives
    // where they are at r.time). With all_params false, an analytic shape's (u, v) and
    // dp/du, dp/dv are left zero unless its material has a texture or a bump that reads
    // them (the integrators' hot path skips the work).
    SurfaceHit surface(const Ray& r, const Hit& h, bool all_params = true) const;

  private:
    void forget_area_lights();
    void find_solid_boxes();            // solid_boxes_, once committed, if a medium has a density grid
    std::vector<Bounds3> solid_boxes_;  // each solid's world box (SurfaceHit::solid numbers them)
    void csg_surface(const AnalyticPrim& prim, const PrimFrame& f, const Hit& h, SurfaceHit& s) const;
    int32_t add_motion(std::vector<Motion>& to, const Affine& at_open, const Affine* later, size_t count,
                       const Vec3& pivot);
    RTCScene scene_ = nullptr;
    AnalyticSet analytic_;
    std::vector<MeshInstance> instances_;
    std::vector<Motion> instance_motions_;
    unsigned analytic_geom_id_ = RTC_INVALID_GEOMETRY_ID;
    std::vector<uint32_t> volumes_;
    std::vector<int32_t> instance_of_geom_;  // top-level geomID -> index in instances_, or -1
    bool committed_ = false;
    bool null_boundaries_ = false;
    mutable std::mutex area_lights_mutex_;
    mutable std::shared_ptr<const std::vector<AreaLight>> area_lights_;
};

}  // namespace rt
