#include "scene.h"

#include "lights/scene_lights.h"

#include <algorithm>
#include <cstdlib>
#include <mutex>
#include <stdexcept>
#include <string>

namespace rt {

RTCDevice embree_device() {
    static RTCDevice device = [] {
        // Embree picks its kernels by the CPU it runs on, and its AVX2 and AVX-512 kernels
        // round hits differently from its SSE ones: pinned to SSE4.2 (x86-64-v2, the core's
        // own baseline), a hit's t is the same bits on every machine. RT_EMBREE_ISA names
        // another (avx2, avx512, or "native" for Embree's own choice) for speed over bits.
        const char* isa = std::getenv("RT_EMBREE_ISA");
        std::string config =
            isa && std::string(isa) == "native" ? "" : "isa=" + std::string(isa && *isa ? isa : "sse4.2");
        RTCDevice d = rtcNewDevice(config.empty() ? nullptr : config.c_str());
        if (!d) throw std::runtime_error("Embree could not create a device");
        return d;
    }();
    return device;
}

MeshShape::MeshShape(Mesh m) : mesh_(std::move(m)) { order_normals_by_use(mesh_); }

MeshShape::~MeshShape() {
    if (bvh_) rtcReleaseScene(bvh_);
}

RTCScene MeshShape::bvh() {
    static std::mutex build_mutex;
    std::lock_guard<std::mutex> lock(build_mutex);
    if (bvh_) return bvh_;
    RTCDevice dev = embree_device();
    RTCScene s = rtcNewScene(dev);
    // Robust mode keeps the triangle test watertight: no background speckles along edges.
    rtcSetSceneFlags(s, RTC_SCENE_FLAG_ROBUST);
    RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
    if (mesh_.quick_bvh) {
        rtcSetSceneBuildQuality(s, RTC_BUILD_QUALITY_LOW);
        rtcSetGeometryBuildQuality(g, RTC_BUILD_QUALITY_LOW);
    }
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, mesh_.positions.data(), 0,
                               3 * sizeof(float), mesh_.vertex_count());
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, mesh_.triangles.data(), 0,
                               3 * sizeof(uint32_t), mesh_.triangle_count());
    rtcCommitGeometry(g);
    rtcAttachGeometry(s, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(s);
    bvh_ = s;
    return bvh_;
}

Scene::Scene() { scene_ = rtcNewScene(embree_device()); }

Scene::~Scene() {
    if (scene_) rtcReleaseScene(scene_);
}

// A Motion for a primitive that moves; -1 (and nothing stored) for one that does not, so
// static scenes carry no motion data at all.
int32_t Scene::add_motion(std::vector<Motion>& to, const Affine& w, const Affine* later, size_t count,
                          const Vec3& pivot) {
    if (!later || count == 0) return -1;
    bool same = true;
    for (size_t k = 0; k < count; ++k)
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 4; ++j) same = same && w.m[i][j] == later[k].m[i][j];
    if (same) return -1;
    if (count == 1) {
        to.emplace_back(w, *later, pivot);
    } else {
        std::vector<Affine> all{w};
        all.insert(all.end(), later, later + count);
        to.emplace_back(all.data(), all.size(), pivot);
    }
    return (int32_t)to.size() - 1;
}

void Scene::add_analytic(ShapeKind kind, const Affine& w, int32_t material, const double* params,
                         const Affine* at_close, size_t count) {
    if (committed_) throw std::logic_error("scene already committed");
    forget_area_lights();
    AnalyticPrim p{kind, material, w, w.inverse(), (uint32_t)analytic_.params.size()};
    if (shape_param_count(kind) > 0) {
        if (!params) throw std::invalid_argument("shape kind " + std::to_string((int)kind) + " needs parameters");
        analytic_.params.insert(analytic_.params.end(), params, params + shape_params_length(kind, params));
    }
    analytic_.prims.push_back(p);
    AnalyticPrim& added = analytic_.prims.back();  // its params are in: its centre is known
    added.motion = add_motion(analytic_.motions, w, at_close, count, object_centre(analytic_, added));
}

uint32_t Scene::add_csg(std::unique_ptr<CsgTree> tree) {
    if (committed_) throw std::logic_error("scene already committed");
    forget_area_lights();
    csg_prepare(*tree);
    analytic_.csg.push_back(std::move(tree));
    return (uint32_t)analytic_.csg.size() - 1;
}

void Scene::add_csg_instance(uint32_t tree, const Affine& w, const Affine* at_close, size_t count) {
    if (committed_) throw std::logic_error("scene already committed");
    forget_area_lights();
    if (tree >= analytic_.csg.size()) throw std::invalid_argument("no such CSG tree");
    analytic_.prims.push_back({ShapeKind::Csg, 0, w, w.inverse(), tree});
    AnalyticPrim& added = analytic_.prims.back();
    added.motion = add_motion(analytic_.motions, w, at_close, count, object_centre(analytic_, added));
}

void Scene::add_mesh_instance(std::shared_ptr<MeshShape> shape, const Affine& w, int32_t material,
                              const Affine* at_close, size_t count) {
    if (committed_) throw std::logic_error("scene already committed");
    forget_area_lights();
    instances_.push_back({std::move(shape), material, w, w.inverse()});
    const Bounds3& b = instances_.back().shape->mesh().bounds;
    instances_.back().motion = add_motion(instance_motions_, w, at_close, count, (b.lo + b.hi) * 0.5);
}

void Scene::set_materials(std::vector<Material> m) {
    materials = std::move(m);
    null_boundaries_ =
        std::any_of(materials.begin(), materials.end(), [](const Material& x) { return x.null_boundary(); });
    forget_area_lights();
}

void Scene::set_media(std::vector<Medium> m, int32_t f) {
    media = std::move(m);
    fog = f;
    if (committed_) find_solid_boxes();
}

void Scene::find_solid_boxes() {
    solid_boxes_.clear();
    if (std::none_of(media.begin(), media.end(), [](const Medium& x) { return (bool)x.density; })) return;
    for (const AnalyticPrim& p : analytic_.prims) solid_boxes_.push_back(prim_world_bounds(analytic_, p));
    for (const MeshInstance& inst : instances_) {
        const Bounds3& b = inst.shape->mesh().bounds;
        solid_boxes_.push_back(transform_bounds(inst.world_from_object, b.lo, b.hi));
    }
}

void Scene::forget_area_lights() {
    std::lock_guard<std::mutex> lock(area_lights_mutex_);
    area_lights_.reset();
}

std::shared_ptr<const std::vector<AreaLight>> Scene::area_lights() const {
    std::lock_guard<std::mutex> lock(area_lights_mutex_);
    if (!area_lights_) area_lights_ = std::make_shared<const std::vector<AreaLight>>(find_area_lights(*this));
    return area_lights_;
}

void Scene::commit() {
    if (committed_) return;
    RTCDevice dev = embree_device();
    for (size_t i = 0; i < analytic_.prims.size(); ++i)
        if (analytic_.prims[i].kind == ShapeKind::Volume) volumes_.push_back((uint32_t)i);
    if (!analytic_.prims.empty()) {
        RTCGeometry g = make_analytic_geometry(dev, analytic_);
        analytic_geom_id_ = rtcAttachGeometry(scene_, g);
        rtcReleaseGeometry(g);
    }
    for (size_t i = 0; i < instances_.size(); ++i) {
        const MeshInstance& inst = instances_[i];
        RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_INSTANCE);
        rtcSetGeometryInstancedScene(g, inst.shape->bvh());
        if (inst.motion >= 0) {
            // A motion-blurred instance: a time step at shutter open, close and every step
            // between, which Embree interpolates as motion/motion.h does for analytic shapes.
            const Motion& mo = instance_motions_[inst.motion];
            rtcSetGeometryTimeStepCount(g, (unsigned)mo.steps.size());
            for (size_t k = 0; k < mo.steps.size(); ++k) {
                RTCQuaternionDecomposition q = to_embree(mo.steps[k]);
                rtcSetGeometryTransformQuaternion(g, (unsigned)k, &q);
            }
        } else {
            float xf[12];  // row-major 3x4
            for (int r = 0; r < 3; ++r)
                for (int c = 0; c < 4; ++c) xf[r * 4 + c] = (float)inst.world_from_object.m[r][c];
            // Embree's FLOAT3X4_ROW_MAJOR wants the 3x4 matrix row by row.
            rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT3X4_ROW_MAJOR, xf);
        }
        rtcCommitGeometry(g);
        unsigned id = rtcAttachGeometry(scene_, g);
        rtcReleaseGeometry(g);
        if (instance_of_geom_.size() <= id) instance_of_geom_.resize(id + 1, -1);
        instance_of_geom_[id] = (int32_t)i;
    }
    rtcCommitScene(scene_);
    committed_ = true;
    find_solid_boxes();
}

namespace {

// Texture coordinates of a mesh hit from its `vt` (or the barycentrics where the face has
// none), and object-space dp/du, dp/dv from the triangle's edges and uv differences.
void mesh_uv(const Mesh& m, uint32_t tri, double b1, double b2, double& u, double& v, Vec3& dpdu, Vec3& dpdv) {
    const uint32_t* vi = &m.triangles[3 * (size_t)tri];
    auto pos = [&](uint32_t k) { return Vec3(m.positions[3 * k], m.positions[3 * k + 1], m.positions[3 * k + 2]); };
    Vec3 p0 = pos(vi[0]), p1 = pos(vi[1]), p2 = pos(vi[2]);
    double uv[3][2] = {{0, 0}, {1, 0}, {0, 1}};
    if (!m.texcoord_index.empty() && m.texcoord_index[3 * (size_t)tri] != kNoIndex) {
        const uint32_t* ti = &m.texcoord_index[3 * (size_t)tri];
        for (int c = 0; c < 3; ++c) {
            uv[c][0] = m.texcoords[2 * ti[c]];
            uv[c][1] = m.texcoords[2 * ti[c] + 1];
        }
    }
    double b0 = 1.0 - b1 - b2;
    u = b0 * uv[0][0] + b1 * uv[1][0] + b2 * uv[2][0];
    v = b0 * uv[0][1] + b1 * uv[1][1] + b2 * uv[2][1];
    double du1 = uv[1][0] - uv[0][0], dv1 = uv[1][1] - uv[0][1];
    double du2 = uv[2][0] - uv[0][0], dv2 = uv[2][1] - uv[0][1];
    Vec3 e1 = p1 - p0, e2 = p2 - p0;
    double det = du1 * dv2 - dv1 * du2;
    if (std::fabs(det) < 1e-20) {
        // Degenerate uv: any frame in the triangle's plane.
        dpdu = e1;
        dpdv = e2;
        return;
    }
    double inv = 1.0 / det;
    dpdu = (e1 * dv2 - e2 * dv1) * inv;
    dpdv = (e2 * du1 - e1 * du2) * inv;
}

// Everything of a mesh hit on triangle `tri` at barycentrics (b1, b2) except the
// geometric normal: material-independent surface data in world space.
// params false: an untextured, unbumped hit, which reads no (u, v), derivatives or object
// point; they are left unset, as for the analytic shapes (fetching the triangle's corners
// for them was a cache miss a hit on a large mesh, an eighth of its render).
void mesh_surface(const Mesh& m, uint32_t tri, double b1, double b2, const Affine& world_from_object,
                  const Affine& object_from_world, SurfaceHit& s, bool params = true) {
    if (params) {
        s.p_obj = object_from_world.point(s.p);
        mesh_uv(m, tri, b1, b2, s.u, s.v, s.dpdu, s.dpdv);
        s.dpdu = world_from_object.vector(s.dpdu);
        s.dpdv = world_from_object.vector(s.dpdv);
    }
    if (!m.normal_index.empty()) {
        const uint32_t* ni = &m.normal_index[3 * (size_t)tri];
        if (ni[0] != kNoIndex) {
            auto nrm = [&](uint32_t k) { return Vec3(m.normals[3 * k], m.normals[3 * k + 1], m.normals[3 * k + 2]); };
            double w = 1.0 - b1 - b2;
            Vec3 n = nrm(ni[0]) * w + nrm(ni[1]) * b1 + nrm(ni[2]) * b2;
            Vec3 nw = normalize(object_from_world.transposed_vector(n));
            if (dot(nw, nw) > 0.5) s.ns = nw;  // a zero vn falls back to the face normal
        }
    }
}

// Barycentrics (b1, b2) of point p in triangle tri (p in its plane), for a mesh hit that
// came through CSG, where Embree's own are not kept.
void barycentrics(const Mesh& m, uint32_t tri, const Vec3& p, double& b1, double& b2) {
    const uint32_t* vi = &m.triangles[3 * (size_t)tri];
    auto pos = [&](uint32_t k) { return Vec3(m.positions[3 * k], m.positions[3 * k + 1], m.positions[3 * k + 2]); };
    Vec3 p0 = pos(vi[0]), e1 = pos(vi[1]) - p0, e2 = pos(vi[2]) - p0, q = p - p0;
    double d11 = dot(e1, e1), d12 = dot(e1, e2), d22 = dot(e2, e2), q1 = dot(q, e1), q2 = dot(q, e2);
    double det = d11 * d22 - d12 * d12;
    if (!(std::fabs(det) > 0)) {
        b1 = b2 = 0;
        return;
    }
    b1 = (d22 * q1 - d12 * q2) / det;
    b2 = (d11 * q2 - d12 * q1) / det;
}

}  // namespace

// A CSG hit: the leaf's material and parameterisation, the result's outward normal
// (h.ng, already flipped on subtracted surfaces) as the geometric normal.
void Scene::csg_surface(const AnalyticPrim& prim, const PrimFrame& f, const Hit& h, SurfaceHit& s) const {
    const CsgTree& tree = *analytic_.csg[prim.data];
    uint32_t code = (uint32_t)h.u;
    const CsgLeaf& leaf = tree.leaves[code / 2];
    bool flipped = code & 1;
    Affine world_from_leaf = compose(f.world_from_object, leaf.csg_from_leaf);
    Affine leaf_from_world = compose(leaf.leaf_from_csg, f.object_from_world);
    s.material = leaf.material;
    s.ng = normalize(h.ng);
    Vec3 outward_leaf = flipped ? -s.ng : s.ng;  // the leaf's own outward side
    s.ns = s.ng;
    if (leaf.mesh) {
        const Mesh& m = leaf.mesh->mesh();
        uint32_t tri = (uint32_t)h.v;
        double b1, b2;
        Vec3 p_leaf = leaf_from_world.point(s.p);
        barycentrics(m, tri, p_leaf, b1, b2);
        mesh_surface(m, tri, b1, b2, world_from_leaf, leaf_from_world, s);
        // An interpolated normal follows the leaf's side; the result's side is s.ng's.
        if (flipped) s.ns = -s.ns;
        return;
    }
    s.p_obj = leaf_from_world.point(s.p);
    Vec3 n_leaf = world_from_leaf.transposed_vector(outward_leaf);
    surface_params(leaf.kind, leaf.params.data(), s.p_obj, n_leaf, s.u, s.v, s.dpdu, s.dpdv);
    s.dpdu = world_from_leaf.vector(s.dpdu);
    s.dpdv = world_from_leaf.vector(s.dpdv);
}

bool Scene::moves(int32_t solid) const {
    if (solid < 0) return false;
    if ((size_t)solid < analytic_.prims.size()) return analytic_.prims[solid].motion >= 0;
    const size_t k = (size_t)solid - analytic_.prims.size();
    return k < instances_.size() && instances_[k].motion >= 0;
}

void Scene::at_shutter_open(int32_t solid, float time, Vec3& p, Vec3& n) const {
    if (!moves(solid)) return;
    Affine now, open, object_from_open;  // world_from_object at `time` and at open; open's inverse
    if (const Motion* m = analytic_motion(solid, object_from_open)) {
        now = m->at(time), open = analytic_.prims[solid].world_from_object;
    } else {
        const MeshInstance& inst = instances_[(size_t)solid - analytic_.prims.size()];
        now = instance_motions_[inst.motion].at(time), open = inst.world_from_object;
        object_from_open = inst.object_from_world;
    }
    p = open.point(now.inverse().point(p));
    // Normals by the inverse transpose: into the object by now's, out by open's inverse.
    n = normalize(object_from_open.transposed_vector(now.transposed_vector(n)));
}

SurfaceHit Scene::surface(const Ray& r, const Hit& h, bool all_params) const {
    SurfaceHit s;
    s.p = r.o + r.d * (double)h.t;
    if (h.inst_id != RTC_INVALID_GEOMETRY_ID) {
        const MeshInstance& inst = instances_[instance_of_geom_[h.inst_id]];
        s.material = inst.material;
        s.solid = (int32_t)(analytic_.prims.size() + (size_t)instance_of_geom_[h.inst_id]);
        PrimFrame f{inst.world_from_object, inst.object_from_world};
        if (inst.motion >= 0) {
            f.world_from_object = instance_motions_[inst.motion].at(r.time);
            f.object_from_world = f.world_from_object.inverse();
        }
        s.ng = normalize(f.object_from_world.transposed_vector(h.ng));
        s.ns = s.ng;
        const Material* m = (size_t)inst.material < materials.size() ? &materials[inst.material] : nullptr;
        const bool params = all_params || (m && (m->texture >= 0 || m->bump >= 0));
        mesh_surface(inst.shape->mesh(), h.prim_id, h.u, h.v, f.world_from_object, f.object_from_world, s, params);
    } else {
        const AnalyticPrim& prim = analytic_.prims[h.prim_id];
        s.solid = (int32_t)h.prim_id;
        // Where the primitive is at the ray's time, as its intersection callback saw it
        // (made only where it is used: an untextured hit, the common one, needs no frame).
        if (prim.kind == ShapeKind::Csg) {
            csg_surface(prim, frame_at(analytic_, prim, r.time), h, s);
        } else {
            s.material = prim.material;
            s.ng = normalize(h.ng);
            s.ns = s.ng;
            const Material* m = (size_t)prim.material < materials.size() ? &materials[prim.material] : nullptr;
            if (all_params || (m && (m->texture >= 0 || m->bump >= 0))) {
                PrimFrame f = frame_at(analytic_, prim, r.time);
                s.p_obj = f.object_from_world.point(s.p);
                Vec3 n_obj = f.world_from_object.transposed_vector(s.ng);
                surface_params(prim.kind, analytic_.params_of(prim), s.p_obj, n_obj, s.u, s.v, s.dpdu, s.dpdv);
                s.dpdu = f.world_from_object.vector(s.dpdu);
                s.dpdv = f.world_from_object.vector(s.dpdv);
            }
        }
    }
    // Face the viewer: classic shading uses the side the ray arrives on. Shapes report
    // outward normals, so the flip also says which side the ray came from.
    s.front = dot(s.ng, r.d) <= 0;
    if (dot(s.ng, r.d) > 0) s.ng = -s.ng;
    if (dot(s.ns, s.ng) < 0) s.ns = -s.ns;
    return s;
}

}  // namespace rt
