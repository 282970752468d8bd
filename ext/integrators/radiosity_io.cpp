// What a radiosity solution and its file share (radiosity_solve.h): the mesh at the params'
// patch size and the fingerprint of the scene and params; and saving a solution and reading
// it back: the fingerprint, the element tree and each vertex's (face, i, j) and irradiance.
// The faces themselves are made again from the scene, so a file only fits the scene it was
// solved for.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "integrators/radiosity_solve.h"

namespace rt {

namespace {
// The format's version is the last three characters: a file of another version is stale
// (solved again and rewritten), as one of another scene is.
constexpr char kMagic[8] = {'R', 'T', 'R', 'A', 'D', '0', '0', '3'};
template <class T>
void put(std::ofstream& o, const T& x) {
    o.write(reinterpret_cast<const char*>(&x), sizeof x);
}
template <class T>
void get(std::ifstream& in, T& x) {
    in.read(reinterpret_cast<char*>(&x), sizeof x);
    if (!in) throw std::runtime_error("truncated radiosity solution");
}
}  // namespace

// The mesh at the params' patch size (the default from the scene's size).
void build_radiosity_mesh(const Scene& scene, RadiosityParams& p, RadiosityMesh& mesh) {
    if (!(p.patch_size > 0)) {
        mesh.build(scene, INFINITY);
        const Bounds3 b = mesh.extent();
        double d = mesh.faces.empty() ? 1.0 : length(b.hi - b.lo);
        p.patch_size = d > 0 && std::isfinite(d) ? d / 12 : 1.0;
    }
    // Half the elements for the patches themselves, the rest for their refinement.
    mesh.build(scene, p.patch_size, (size_t)std::max<int64_t>(1, p.max_patches / 2));
}

// The solution's fingerprint: every carried face, cluster triangle and light, and the params.
uint64_t radiosity_fingerprint(const Scene& scene, const RadiosityParams& p, const RadiosityMesh& mesh) {
    uint64_t h = 0x6a09e667f3bcc908ull;
    auto eat = [&](const void* data, size_t n) {
        const unsigned char* c = static_cast<const unsigned char*>(data);
        for (size_t i = 0; i < n; ++i) h = (h ^ c[i]) * 0x100000001b3ull;
    };
    for (const RadFace& f : mesh.faces) {
        eat(&f.kind, 1), eat(&f.back, 1), eat(&f.solid, 4), eat(f.m.m, sizeof f.m.m), eat(f.c, sizeof f.c);
        eat(&f.r0, 8), eat(&f.r1, 8), eat(&f.tri0, 4), eat(&f.tris, 4);
        eat(&f.kd, sizeof f.kd), eat(&f.emission, sizeof f.emission), eat(&f.nu, 4), eat(&f.nv, 4);
    }
    for (const RadClusterTri& t : mesh.cluster_tris) eat(t.c, sizeof t.c);
    for (const PointLight& l : scene.lights) eat(&l, sizeof l);
    eat(&p.patch_size, 8), eat(&p.tolerance, 8), eat(&p.max_patches, 8), eat(&p.seed, 4);
    eat(&p.light_samples, 4), eat(&p.shoot_samples, 4), eat(&p.shutter_open, 8), eat(&p.shutter_close, 8);
    return h;
}

void save_radiosity(const RadiositySolution& sol, const std::string& path) {
    std::ofstream o(path, std::ios::binary | std::ios::trunc);
    if (!o) throw std::runtime_error("cannot write " + path);
    o.write(kMagic, sizeof kMagic);
    put(o, sol.fingerprint);
    put(o, sol.stats);
    put(o, (uint64_t)sol.mesh.nodes.size());
    for (const RadNode& n : sol.mesh.nodes) {
        put(o, n.face), put(o, n.i0), put(o, n.j0), put(o, n.size), put(o, n.child), put(o, n.patch);
    }
    put(o, (uint64_t)sol.mesh.vertices.size());
    for (const RadVertex& v : sol.mesh.vertices)
        put(o, v.face), put(o, v.i), put(o, v.j), put(o, v.E), put(o, v.Ed), put(o, v.Ep);
    if (!o) throw std::runtime_error("cannot write " + path);
}

std::shared_ptr<RadiositySolution> load_radiosity(const Scene& scene, const RadiosityParams& params,
                                                  const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error("cannot read " + path);
    char magic[8];
    in.read(magic, 8);
    if (!in || std::memcmp(magic, kMagic, 5) != 0) throw std::runtime_error(path + " is not a radiosity solution");
    if (std::memcmp(magic, kMagic, 8) != 0) return nullptr;
    auto sol = std::make_shared<RadiositySolution>();
    sol->params = params;
    build_radiosity_mesh(scene, sol->params, sol->mesh);
    sol->fingerprint = radiosity_fingerprint(scene, sol->params, sol->mesh);
    uint64_t fp, count_nodes, count_vertices;
    get(in, fp);
    if (fp != sol->fingerprint) return nullptr;
    get(in, sol->stats);
    RadiosityMesh& m = sol->mesh;
    get(in, count_nodes);
    if (count_nodes < m.nodes.size() || count_nodes > (1ull << 32)) throw std::runtime_error("bad radiosity solution");
    m.nodes.resize(count_nodes);
    for (RadNode& n : m.nodes)
        get(in, n.face), get(in, n.i0), get(in, n.j0), get(in, n.size), get(in, n.child), get(in, n.patch);
    get(in, count_vertices);
    if (count_vertices > (1ull << 32)) throw std::runtime_error("bad radiosity solution");
    m.vertices.clear(), m.vertex_of.clear();
    for (uint64_t k = 0; k < count_vertices; ++k) {
        uint32_t f, i, j;
        Vec3 E, Ed, Ep;
        get(in, f), get(in, i), get(in, j), get(in, E), get(in, Ed), get(in, Ep);
        if (f >= m.faces.size()) throw std::runtime_error("bad radiosity solution");
        RadVertex& v = m.vertices[m.vertex(f, i, j)];
        v.E = E, v.Ed = Ed, v.Ep = Ep;
    }
    for (RadNode& n : m.nodes) {
        const uint32_t s = n.size;
        n.v[0] = m.vertex(n.face, n.i0, n.j0), n.v[1] = m.vertex(n.face, n.i0 + s, n.j0);
        n.v[2] = m.vertex(n.face, n.i0, n.j0 + s), n.v[3] = m.vertex(n.face, n.i0 + s, n.j0 + s);
        m.set_area(n);
    }
    return sol;
}

}  // namespace rt
