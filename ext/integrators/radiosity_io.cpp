// Saving a radiosity solution and reading it back (radiosity_solve.h): the scene's
// fingerprint, the element tree and each vertex's (face, i, j) and irradiance; the faces
// themselves are made again from the scene, so a file only fits the scene it was solved for.
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "integrators/radiosity_solve.h"

namespace rt {

namespace {
constexpr char kMagic[8] = {'R', 'T', 'R', 'A', 'D', '0', '0', '1'};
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
    for (const RadVertex& v : sol.mesh.vertices) put(o, v.face), put(o, v.i), put(o, v.j), put(o, v.E);
    if (!o) throw std::runtime_error("cannot write " + path);
}

std::shared_ptr<RadiositySolution> load_radiosity(const Scene& scene, const RadiosityParams& params,
                                                  const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error("cannot read " + path);
    char magic[8];
    in.read(magic, 8);
    if (!in || std::memcmp(magic, kMagic, 8) != 0) throw std::runtime_error(path + " is not a radiosity solution");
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
        Vec3 E;
        get(in, f), get(in, i), get(in, j), get(in, E);
        if (f >= m.faces.size()) throw std::runtime_error("bad radiosity solution");
        m.vertices[m.vertex(f, i, j)].E = E;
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
