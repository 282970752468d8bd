#include "scene.h"

#include <mutex>
#include <stdexcept>
#include <string>

namespace rt {

RTCDevice embree_device() {
    static RTCDevice device = [] {
        RTCDevice d = rtcNewDevice(nullptr);
        if (!d) throw std::runtime_error("Embree could not create a device");
        return d;
    }();
    return device;
}

MeshShape::MeshShape(Mesh m) : mesh_(std::move(m)) {}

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

void Scene::add_analytic(ShapeKind kind, const Affine& w, int32_t material) {
    if (committed_) throw std::logic_error("scene already committed");
    prims_.push_back({kind, material, w, w.inverse()});
}

void Scene::add_mesh_instance(std::shared_ptr<MeshShape> shape, const Affine& w, int32_t material) {
    if (committed_) throw std::logic_error("scene already committed");
    instances_.push_back({std::move(shape), material, w, w.inverse()});
}

void Scene::commit() {
    if (committed_) return;
    RTCDevice dev = embree_device();
    if (!prims_.empty()) {
        RTCGeometry g = make_analytic_geometry(dev, prims_);
        analytic_geom_id_ = rtcAttachGeometry(scene_, g);
        rtcReleaseGeometry(g);
    }
    for (size_t i = 0; i < instances_.size(); ++i) {
        const MeshInstance& inst = instances_[i];
        RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_INSTANCE);
        rtcSetGeometryInstancedScene(g, inst.shape->bvh());
        float xf[12];  // row-major 3x4
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c) xf[r * 4 + c] = (float)inst.world_from_object.m[r][c];
        // Embree's FLOAT3X4_ROW_MAJOR wants the 3x4 matrix row by row.
        rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT3X4_ROW_MAJOR, xf);
        rtcCommitGeometry(g);
        unsigned id = rtcAttachGeometry(scene_, g);
        rtcReleaseGeometry(g);
        if (instance_of_geom_.size() <= id) instance_of_geom_.resize(id + 1, -1);
        instance_of_geom_[id] = (int32_t)i;
    }
    rtcCommitScene(scene_);
    committed_ = true;
}

namespace {

// Texture coordinates of a mesh hit from its `vt` (or the barycentrics where the face has
// none), and object-space dp/du, dp/dv from the triangle's edges and uv differences.
void mesh_uv(const Mesh& m, const Hit& h, double& u, double& v, Vec3& dpdu, Vec3& dpdv) {
    const uint32_t* vi = &m.triangles[3 * (size_t)h.prim_id];
    auto pos = [&](uint32_t k) { return Vec3(m.positions[3 * k], m.positions[3 * k + 1], m.positions[3 * k + 2]); };
    Vec3 p0 = pos(vi[0]), p1 = pos(vi[1]), p2 = pos(vi[2]);
    double uv[3][2] = {{0, 0}, {1, 0}, {0, 1}};
    if (!m.texcoord_index.empty() && m.texcoord_index[3 * (size_t)h.prim_id] != kNoIndex) {
        const uint32_t* ti = &m.texcoord_index[3 * (size_t)h.prim_id];
        for (int c = 0; c < 3; ++c) {
            uv[c][0] = m.texcoords[2 * ti[c]];
            uv[c][1] = m.texcoords[2 * ti[c] + 1];
        }
    }
    double b1 = h.u, b2 = h.v, b0 = 1.0 - b1 - b2;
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

}  // namespace

SurfaceHit Scene::surface(const Ray& r, const Hit& h) const {
    SurfaceHit s;
    s.p = r.o + r.d * (double)h.t;
    if (h.inst_id != RTC_INVALID_GEOMETRY_ID) {
        const MeshInstance& inst = instances_[instance_of_geom_[h.inst_id]];
        const Mesh& m = inst.shape->mesh();
        s.material = inst.material;
        s.ng = normalize(inst.object_from_world.transposed_vector(h.ng));
        s.ns = s.ng;
        s.p_obj = inst.object_from_world.point(s.p);
        mesh_uv(m, h, s.u, s.v, s.dpdu, s.dpdv);
        s.dpdu = inst.world_from_object.vector(s.dpdu);
        s.dpdv = inst.world_from_object.vector(s.dpdv);
        if (!m.normal_index.empty()) {
            const uint32_t* ni = &m.normal_index[3 * (size_t)h.prim_id];
            if (ni[0] != kNoIndex) {
                auto nrm = [&](uint32_t k) {
                    return Vec3(m.normals[3 * k], m.normals[3 * k + 1], m.normals[3 * k + 2]);
                };
                double w = 1.0 - h.u - h.v;
                Vec3 n = nrm(ni[0]) * w + nrm(ni[1]) * (double)h.u + nrm(ni[2]) * (double)h.v;
                Vec3 nw = normalize(inst.object_from_world.transposed_vector(n));
                if (dot(nw, nw) > 0.5) s.ns = nw;  // a zero vn falls back to the face normal
            }
        }
    } else {
        const AnalyticPrim& prim = prims_[h.prim_id];
        s.material = prim.material;
        s.ng = normalize(h.ng);
        s.ns = s.ng;
        s.p_obj = prim.object_from_world.point(s.p);
        Vec3 n_obj = prim.world_from_object.transposed_vector(s.ng);
        surface_params(prim.kind, s.p_obj, n_obj, s.u, s.v, s.dpdu, s.dpdv);
        s.dpdu = prim.world_from_object.vector(s.dpdu);
        s.dpdv = prim.world_from_object.vector(s.dpdv);
    }
    // Face the viewer: classic shading uses the side the ray arrives on. Shapes report
    // outward normals, so the flip also says which side the ray came from.
    s.front = dot(s.ng, r.d) <= 0;
    if (dot(s.ng, r.d) > 0) s.ng = -s.ng;
    if (dot(s.ns, s.ng) < 0) s.ns = -s.ns;
    return s;
}

}  // namespace rt
