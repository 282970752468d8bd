#include "integrators/radiosity_solve.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "integrators/common.h"
#include "integrators/radiosity_formfactor.h"
#include "parallel.h"
#include "tracing.h"

namespace rt {

namespace {

uint64_t mix(uint64_t x) {  // splitmix64's finaliser
    x += 0x9e3779b97f4a7c15ull;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
}
double unit(uint64_t h) { return (double)(h >> 11) * (1.0 / 9007199254740992.0); }

struct EmitterPatch {
    RadPatch q;
    uint32_t face;
    double s0, s1, t0, t1;
    int k;  // k x k visibility rays
};

// Rays toward a patch from one receiver: its projected solid angle (times the radiance it
// weighs) spread over the rays cast.
struct Group {
    uint32_t to, first, count;
    double omega;  // the patch's projected solid angle
};
// When a batch of visibility rays looks: at shutter open when either end is on a moving
// solid (its patches are where it is then), else at times spread over the shutter (ray k's
// from `salt`), so that a moving solid's shadow on still surfaces is its blur. Rays meet
// still geometry the same at any time: a scene without motion solves to the same bits.
struct When {
    double open = 0, span = 0;
    uint64_t salt = 0;
    float at(uint32_t k) const { return span > 0 ? (float)(open + span * unit(mix(salt + k))) : (float)open; }
};

struct Sample {
    Vec3 y, L;  // a point on a patch and the radiance it sends
    Vec3 n;     // a cluster's: the normal there
};

// A worker's buffers: one receiver's (or one block's) rays, their radiance, the groups.
struct Scratch {
    std::vector<Sample> at;
    std::vector<Ray> rays;
    std::vector<Vec3> radiance;
    std::vector<Group> groups;
    std::vector<char> blocked;
};

struct Solver {
    const Scene& scene;
    RadiosityParams params;
    RadiosityMesh& mesh;
    RadiosityStats& stats;
    std::vector<EmitterPatch> emitters;
    std::vector<uint64_t> rays_by_worker;
    double threshold = 0;  // of subdivision: sqrt(tolerance) of the mean reflected radiance

    Solver(const Scene& s, const RadiosityParams& p, RadiosityMesh& m, RadiosityStats& st)
        : scene(s), params(p), mesh(m), stats(st), rays_by_worker(resolve_threads(p.threads), 0) {}

    uint64_t key(const RadVertex& v) const { return ((uint64_t)v.face << 40) ^ ((uint64_t)v.i << 20) ^ v.j; }

    void find_emitters() {
        for (uint32_t fi = 0; fi < mesh.faces.size(); ++fi) {
            const RadFace& f = mesh.faces[fi];
            if (max_component(f.emission) <= 0) continue;
            const int k = std::max(1, (int)std::lround(params.light_samples / std::sqrt((double)f.nu * f.nv)));
            for (uint32_t b = 0; b < f.nv; ++b)
                for (uint32_t a = 0; a < f.nu; ++a) {
                    const RadNode& nd = mesh.nodes[f.first + b * f.nu + a];
                    EmitterPatch e;
                    e.face = fi, e.k = k;
                    e.s0 = (double)a / f.nu, e.s1 = (double)(a + 1) / f.nu;
                    e.t0 = (double)b / f.nv, e.t1 = (double)(b + 1) / f.nv;
                    e.q = mesh.patch(f, e.s0, e.s1, e.t0, e.t1, nd.area);
                    emitters.push_back(e);
                    stats.emitted += nd.area * (f.emission.x + f.emission.y + f.emission.z);
                }
        }
    }

    // k x k stratified points of face f's [s0, s1] x [t0, t1], jittered by `salt`, each
    // with the radiance it sends: `L`, or (L null) the unshot radiance of its element.
    void points(const RadFace& f, uint32_t face, double s0, double s1, double t0, double t1, int k, uint64_t salt,
                const Vec3* L, std::vector<Sample>& out) const {
        out.clear();
        const double ds = (s1 - s0) / k, dt = (t1 - t0) / k;
        for (int b = 0; b < k; ++b)
            for (int a = 0; a < k; ++a) {
                uint64_t h = mix(salt ^ mix((uint64_t)(b * k + a) + 0x51ed27ull));
                double s = s0 + (a + unit(h)) * ds, t = t0 + (b + unit(mix(h))) * dt, u, v;
                out.push_back({mesh.point(f, s, t), L ? *L : mesh.nodes[mesh.leaf(face, s, t, u, v)].unshot,
                               f.kind == RadFaceKind::Cluster ? mesh.normal(f, s, t) : Vec3()});
            }
    }

    // When the visibility rays between faces `receiver` and `shooter` look (When).
    When when(uint32_t receiver, uint32_t shooter, uint64_t salt) const {
        const double span = params.shutter_close - params.shutter_open;
        if (mesh.faces[receiver].moves || mesh.faces[shooter].moves) return {params.shutter_open, 0, 0};
        return {params.shutter_open, span, mix(salt ^ 0x2545f4914f6cdd1dull)};
    }

    // Queues the visibility rays from (p, n) to the samples above p's horizon; their count.
    // A cluster's samples (cluster_area > 0: it has no contour to take the projected solid
    // angle of) must face p too, and each weighs its radiance by its share of the cluster's
    // area as seen from p (the point form at the sample, with its own normal, and r^2 kept
    // above that share so that a receiver beside the cluster gets a bounded share); the
    // group's "solid angle" is then its count: resolve's mean becomes the sum.
    static uint32_t aim(const Vec3& p, const Vec3& n, const std::vector<Sample>& at, std::vector<Ray>& rays,
                        std::vector<Vec3>& radiance, const When& when, double cluster_area = 0) {
        const double eps = surface_epsilon(p, 0);
        const Vec3 o = p + n * eps;
        uint32_t cast = 0;
        for (const Sample& q : at) {
            Vec3 d = q.y - o;
            double r = length(d);
            if (!(r > 0) || dot(n, d) <= 0) continue;
            double tmax = r - 2.0 * surface_epsilon(q.y, r);
            if (!(tmax > 0)) continue;
            Vec3 L = q.L;
            if (cluster_area > 0) {
                const double a = cluster_area / (double)at.size(), cs = -dot(q.n, d) / r;
                if (cs <= 0) continue;
                L = q.L * (a * (dot(n, d) / r) * cs / std::max(r * r, a));
            }
            rays.push_back({o, d / r, tmax, when.at((uint32_t)rays.size())});
            radiance.push_back(L);
            ++cast;
        }
        return cast;
    }

    // Sums each group's projected solid angle times the mean radiance of its rays (a
    // blocked one counts 0).
    template <class Add>
    void resolve(std::vector<Ray>& rays, const std::vector<Vec3>& radiance, const std::vector<Group>& groups,
                 std::vector<char>& blocked, int worker, Add add) {
        if (rays.empty()) return;
        blocked.resize(rays.size());
        occluded_stream(scene.handle(), rays.data(), rays.size(), reinterpret_cast<bool*>(blocked.data()));
        rays_by_worker[worker] += rays.size();
        for (const Group& g : groups) {
            Vec3 sum(0, 0, 0);
            bool any = false;
            for (uint32_t k = g.first; k < g.first + g.count; ++k)
                if (!blocked[k]) sum += radiance[k], any = true;
            if (any) add(g.to, sum * (g.omega / g.count));
        }
    }

    // Direct irradiance at (p, n) on face `own`: every emissive patch and point light, the
    // point lights' part also in Ep. `salt` names the receiver (its jitter). Scratch
    // buffers are the caller's.
    Vec3 direct(const Vec3& p, const Vec3& n, uint32_t own, uint64_t salt, Scratch& w, int worker, Vec3& Ep) {
        w.rays.clear(), w.radiance.clear(), w.groups.clear();
        for (uint32_t i = 0; i < emitters.size(); ++i) {
            const EmitterPatch& e = emitters[i];
            if (e.face == own) continue;
            double omega = patch_solid_angle(e.q, p, n);
            if (!(omega > 0)) continue;
            const RadFace& f = mesh.faces[e.face];
            points(f, e.face, e.s0, e.s1, e.t0, e.t1, e.k, mix(salt ^ mix(i + 0x9ddfull) ^ params.seed), &f.emission,
                   w.at);
            uint32_t first = (uint32_t)w.rays.size();
            uint32_t cast = aim(p, n, w.at, w.rays, w.radiance, when(own, e.face, salt ^ i));
            if (cast) w.groups.push_back({0, first, cast, omega});
        }
        for (const PointLight& l : scene.lights) {
            Vec3 d = l.position - p;
            double r = length(d);
            if (!(r > 0)) continue;
            Vec3 dir = d / r;
            double c = dot(n, dir);
            if (c <= 0) continue;
            double eps = surface_epsilon(p, 0);
            w.groups.push_back({1, (uint32_t)w.rays.size(), 1, M_PI * l.attenuation(r) * c});  // 1: a point light
            w.rays.push_back(
                {p + n * eps, dir, r * (1.0 - 1e-7) - eps, when(own, own, salt).at((uint32_t)w.rays.size())});
            w.radiance.push_back(l.colour);
        }
        Vec3 E(0, 0, 0);
        Ep = {0, 0, 0};
        resolve(w.rays, w.radiance, w.groups, w.blocked, worker, [&](uint32_t to, const Vec3& x) {
            E += x;
            if (to == 1) Ep += x;
        });
        return E;
    }

    // Direct light at the vertices `ids`, in parallel.
    void direct_at(const std::vector<uint32_t>& ids) {
        const size_t block = 16;
        parallel_for((ids.size() + block - 1) / block, params.threads, [&](size_t b, int worker) {
            Scratch w;
            for (size_t k = b * block; k < std::min(ids.size(), (b + 1) * block); ++k) {
                RadVertex& v = mesh.vertices[ids[k]];
                v.E = v.Ed = direct(v.p, v.n, v.face, key(v), w, worker, v.Ep);
            }
        });
    }

    Vec3 reflected(uint32_t face, const Vec3& E) const { return mesh.faces[face].kd * E / M_PI; }

    // Splits elements where the direct light is not bilinear, level after level.
    void subdivide() {
        double sum = 0, area = 0;
        for (uint32_t n : mesh.leaves()) {
            const RadNode& nd = mesh.nodes[n];
            if (max_component(mesh.faces[nd.face].emission) > 0) continue;
            Vec3 E = (mesh.vertices[nd.v[0]].E + mesh.vertices[nd.v[1]].E + mesh.vertices[nd.v[2]].E +
                      mesh.vertices[nd.v[3]].E) *
                     0.25;
            sum += nd.area * max_component(reflected(nd.face, E));
            area += nd.area;
        }
        threshold = std::sqrt(params.tolerance) * (area > 0 ? sum / area : 0.0);
        if (!(threshold > 0)) return;
        const size_t budget = (size_t)(0.6 * (double)params.max_patches);
        for (int level = 0; level < kRadLevels; ++level) {
            std::vector<uint32_t> cand;
            for (uint32_t n : mesh.leaves())
                if (mesh.splits(mesh.nodes[n])) cand.push_back(n);
            size_t leaves = mesh.leaves().size();
            if (cand.empty() || leaves + 3 > budget) return;
            // The direct light at each candidate's 5 new points: edge midpoints and centre.
            std::vector<Vec3> got(5 * cand.size()), points(5 * cand.size());
            std::vector<double> err(cand.size());
            parallel_for((cand.size() + 7) / 8, params.threads, [&](size_t b, int worker) {
                Scratch w;
                for (size_t c = b * 8; c < std::min(cand.size(), (b + 1) * 8); ++c) {
                    const RadNode& nd = mesh.nodes[cand[c]];
                    Vec3 E[4];
                    for (int k = 0; k < 4; ++k) E[k] = mesh.vertices[nd.v[k]].E;
                    double e = 0;
                    for (int k = 0; k < 5; ++k) {
                        uint32_t i, j;
                        mesh.split_point(nd, k, i, j);
                        RadVertex v;
                        v.face = nd.face, v.i = i, v.j = j;
                        Vec3 p, n;
                        mesh.place(nd.face, i, j, p, n);
                        got[5 * c + k] = direct(p, n, nd.face, key(v), w, worker, points[5 * c + k]);
                        double a = 0.5 * kSplitPoints[k][0], bb = 0.5 * kSplitPoints[k][1];
                        Vec3 guess = (E[0] * (1 - a) + E[1] * a) * (1 - bb) + (E[2] * (1 - a) + E[3] * a) * bb;
                        e = std::max(e, max_abs(reflected(nd.face, got[5 * c + k] - guess)));
                    }
                    err[c] = e;
                }
            });
            std::vector<size_t> order(cand.size());
            std::iota(order.begin(), order.end(), 0);
            std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return err[a] > err[b]; });
            size_t split = 0;
            for (size_t c : order) {
                if (!(err[c] > threshold) || leaves + 3 > budget) break;
                mesh.split_with(cand[c], &got[5 * c], nullptr, &points[5 * c]);
                leaves += 3, ++split;
            }
            if (!split) return;
        }
    }

    // Irradiance at (p, n) from the solution: direct light plus a ray to each patch, whose
    // point sends the radiance of the element it falls in (a final gather).
    std::vector<Vec3> radiance;  // by node: a leaf's reflected radiance
    std::vector<uint32_t> patches;
    std::vector<RadPatch> shapes;
    Vec3 gather(const Vec3& p, const Vec3& n, uint32_t own, uint64_t salt, Scratch& w, int worker, Vec3& Ed, Vec3& Ep) {
        Vec3 E = Ed = direct(p, n, own, salt, w, worker, Ep);
        w.rays.clear(), w.radiance.clear(), w.groups.clear();
        for (size_t k = 0; k < patches.size(); ++k) {
            const RadNode& P = mesh.nodes[patches[k]];
            const RadFace& f = mesh.faces[P.face];
            const bool cluster = f.kind == RadFaceKind::Cluster;
            double omega = P.face == own ? 0.0 : cluster ? 1.0 : patch_solid_angle(shapes[k], p, n);
            if (!(omega > 0)) continue;
            uint64_t h = mix(salt ^ mix(k + 0x3c6ef372ull));
            double s = (P.i0 + unit(h) * P.size) / f.width(), t = (P.j0 + unit(mix(h)) * P.size) / f.height(), a, b;
            w.at.assign(1, {mesh.point(f, s, t), radiance[mesh.leaf(P.face, s, t, a, b)],
                            cluster ? mesh.normal(f, s, t) : Vec3()});
            uint32_t first = (uint32_t)w.rays.size();
            if (aim(p, n, w.at, w.rays, w.radiance, when(own, P.face, h), cluster ? shapes[k].area : 0))
                w.groups.push_back({0, first, 1, omega});
        }
        resolve(w.rays, w.radiance, w.groups, w.blocked, worker, [&](uint32_t, const Vec3& x) { E += x; });
        return E;
    }

    // After shooting, where the light changes fast for a reason the direct light did not
    // show (the indirect shadow of a lamp hung under the ceiling, a box standing on the
    // floor): elements whose corners' indirect light differs by more than `threshold` in
    // reflected radiance split, their new corners gathered, level after level.
    void refine(double threshold) {
        for (const RadFace& f : mesh.faces)
            for (uint32_t k = 0; k < f.nu * f.nv; ++k) {
                const RadNode& P = mesh.nodes[f.first + k];
                double area = 0;
                for (uint32_t n : mesh.leaves_of(f.first + k)) area += mesh.nodes[n].area;
                patches.push_back(f.first + k);
                shapes.push_back(mesh.patch(f, (double)P.i0 / f.width(), (double)(P.i0 + P.size) / f.width(),
                                            (double)P.j0 / f.height(), (double)(P.j0 + P.size) / f.height(), area));
            }
        for (int level = 0; level < kRadLevels && threshold > 0; ++level) {
            std::vector<uint32_t> leaves = mesh.leaves(), cand;
            std::vector<double> range;
            radiance.assign(mesh.nodes.size(), Vec3(0, 0, 0));
            for (uint32_t n : leaves) {
                const RadNode& nd = mesh.nodes[n];
                Vec3 lo(INFINITY, INFINITY, INFINITY), hi = -lo, sum(0, 0, 0);
                for (uint32_t v : nd.v) {
                    const Vec3& E = mesh.vertices[v].E;
                    const Vec3 I = E - mesh.vertices[v].Ed;
                    sum += E * 0.25;
                    lo = {std::min(lo.x, I.x), std::min(lo.y, I.y), std::min(lo.z, I.z)};
                    hi = {std::max(hi.x, I.x), std::max(hi.y, I.y), std::max(hi.z, I.z)};
                }
                radiance[n] = reflected(nd.face, sum);
                double r = max_component(reflected(nd.face, hi - lo));
                if (mesh.splits(nd) && r > threshold) cand.push_back(n), range.push_back(r);
            }
            std::vector<size_t> order(cand.size());
            std::iota(order.begin(), order.end(), 0);
            std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return range[a] > range[b]; });
            const size_t room =
                leaves.size() < (size_t)params.max_patches ? (params.max_patches - leaves.size()) / 3 : 0;
            order.resize(std::min(order.size(), room));
            if (order.empty()) return;
            std::vector<Vec3> got(5 * order.size()), direct_got(5 * order.size()), points(5 * order.size());
            parallel_for((order.size() + 7) / 8, params.threads, [&](size_t b, int worker) {
                Scratch w;
                for (size_t c = b * 8; c < std::min(order.size(), (b + 1) * 8); ++c) {
                    const RadNode& nd = mesh.nodes[cand[order[c]]];
                    for (int k = 0; k < 5; ++k) {
                        RadVertex v;
                        v.face = nd.face;
                        mesh.split_point(nd, k, v.i, v.j);
                        Vec3 p, n;
                        mesh.place(nd.face, v.i, v.j, p, n);
                        got[5 * c + k] = gather(p, n, nd.face, key(v) ^ 0x2545f491ull, w, worker, direct_got[5 * c + k],
                                                points[5 * c + k]);
                    }
                }
            });
            for (size_t c = 0; c < order.size(); ++c)
                mesh.split_with(cand[order[c]], &got[5 * c], &direct_got[5 * c], &points[5 * c]);
        }
    }

    void shoot() {
        std::vector<uint32_t> leaves = mesh.leaves();
        std::vector<Vec3> power(mesh.nodes.size(), Vec3(0, 0, 0));  // by patch root: area x unshot radiance
        for (uint32_t n : leaves) {
            RadNode& nd = mesh.nodes[n];
            const RadVertex* v[4] = {&mesh.vertices[nd.v[0]], &mesh.vertices[nd.v[1]], &mesh.vertices[nd.v[2]],
                                     &mesh.vertices[nd.v[3]]};
            nd.unshot = reflected(nd.face, (v[0]->E + v[1]->E + v[2]->E + v[3]->E) * 0.25);
            power[nd.patch] += nd.unshot * nd.area;
        }
        std::vector<uint32_t> patches;
        for (const RadFace& f : mesh.faces)
            for (uint32_t k = 0; k < f.nu * f.nv; ++k) patches.push_back(f.first + k);
        std::vector<std::vector<uint32_t>> patch_leaves(mesh.nodes.size());
        std::vector<double> area(mesh.nodes.size(), 0.0);
        for (uint32_t n : leaves)
            patch_leaves[mesh.nodes[n].patch].push_back(n), area[mesh.nodes[n].patch] += mesh.nodes[n].area;
        auto total = [&]() {
            double t = 0;
            for (uint32_t p : patches) t += power[p].x + power[p].y + power[p].z;
            return t;
        };
        const double goal = params.tolerance * stats.emitted;
        const size_t max_shots = 200 * patches.size() + 1000;
        std::vector<Vec3> delta(mesh.vertices.size());
        std::vector<char> receives(mesh.vertices.size());
        for (size_t v = 0; v < mesh.vertices.size(); ++v)
            receives[v] = max_component(mesh.faces[mesh.vertices[v].face].kd) > 0;
        const size_t block = 256, nv = mesh.vertices.size();
        std::vector<Scratch> scratch(rays_by_worker.size());
        std::vector<Sample> at;
        double left = total();
        while (left > goal) {
            if (stats.shots >= max_shots) {
                stats.converged = false;
                break;
            }
            uint32_t best = patches[0];
            double most = -1;
            for (uint32_t p : patches) {
                double x = power[p].x + power[p].y + power[p].z;
                if (x > most) most = x, best = p;
            }
            const RadNode& P = mesh.nodes[best];
            const RadFace& f = mesh.faces[P.face];
            const double s0 = (double)P.i0 / f.width(), t0 = (double)P.j0 / f.height();
            const double s1 = (double)(P.i0 + P.size) / f.width(), t1 = (double)(P.j0 + P.size) / f.height();
            const RadPatch q = mesh.patch(f, s0, s1, t0, t1, area[best]);
            const bool cluster = f.kind == RadFaceKind::Cluster;
            const uint64_t salt = mix(stats.shots ^ mix(params.seed + 0x7f4aull));
            // A cluster smaller than a patch (a small mesh) shoots from fewer points: the
            // rays to it are most of a scene of many small meshes' solve.
            const int k =
                cluster ? std::clamp((int)std::lround(params.shoot_samples * std::sqrt(q.area) / params.patch_size), 1,
                                     params.shoot_samples)
                        : params.shoot_samples;
            points(f, P.face, s0, s1, t0, t1, k, salt, nullptr, at);
            parallel_for((nv + block - 1) / block, params.threads, [&](size_t b, int worker) {
                Scratch& w = scratch[worker];
                w.rays.clear(), w.radiance.clear(), w.groups.clear();
                const size_t end = std::min(nv, (b + 1) * block);
                for (size_t v = b * block; v < end; ++v) {
                    delta[v] = {0, 0, 0};
                    const RadVertex& x = mesh.vertices[v];
                    if (!receives[v] || x.face == P.face) continue;
                    double omega = cluster ? 1.0 : patch_solid_angle(q, x.p, x.n);
                    if (!(omega > 0)) continue;
                    uint32_t first = (uint32_t)w.rays.size();
                    uint32_t cast =
                        aim(x.p, x.n, at, w.rays, w.radiance, when(x.face, P.face, salt ^ v), cluster ? q.area : 0);
                    if (cast) w.groups.push_back({(uint32_t)v, first, cast, cluster ? (double)cast : omega});
                }
                resolve(w.rays, w.radiance, w.groups, w.blocked, worker,
                        [&](uint32_t v, const Vec3& e) { delta[v] += e; });
            });
            for (uint32_t n : patch_leaves[best]) mesh.nodes[n].unshot = {0, 0, 0};
            power[best] = {0, 0, 0};
            for (size_t v = 0; v < nv; ++v) mesh.vertices[v].E += delta[v];
            for (uint32_t n : leaves) {
                RadNode& nd = mesh.nodes[n];
                Vec3 d = delta[nd.v[0]] + delta[nd.v[1]] + delta[nd.v[2]] + delta[nd.v[3]];
                if (d.x == 0 && d.y == 0 && d.z == 0) continue;
                Vec3 u = reflected(nd.face, d * 0.25);
                nd.unshot += u;
                power[nd.patch] += u * nd.area;
            }
            ++stats.shots;
            left = total();
        }
        stats.unshot = stats.emitted > 0 ? left / stats.emitted : 0.0;
    }
};

void count(RadiositySolution& sol) {
    RadiosityStats& st = sol.stats;
    st.patches = 0;
    for (const RadFace& f : sol.mesh.faces) st.patches += f.nu * f.nv;
    st.elements = sol.mesh.leaves().size();
    st.vertices = sol.mesh.vertices.size();
    st.patch_size = sol.params.patch_size;
}

}  // namespace

std::shared_ptr<RadiositySolution> solve_radiosity(const Scene& scene, const RadiosityParams& params_in) {
    const RadiosityParams& params = params_in;
    auto sol = std::make_shared<RadiositySolution>();
    sol->params = params;
    build_radiosity_mesh(scene, sol->params, sol->mesh);
    sol->fingerprint = radiosity_fingerprint(scene, sol->params, sol->mesh);
    Solver solver(scene, sol->params, sol->mesh, sol->stats);
    solver.find_emitters();
    for (const PointLight& l : scene.lights) sol->stats.emitted += 4 * M_PI * (l.colour.x + l.colour.y + l.colour.z);
    std::vector<uint32_t> all(sol->mesh.vertices.size());
    std::iota(all.begin(), all.end(), 0u);
    solver.direct_at(all);
    solver.subdivide();
    if (sol->stats.emitted > 0) {
        solver.shoot();
        solver.refine(solver.threshold * 2);
    }
    for (uint64_t r : solver.rays_by_worker) sol->stats.rays += r;
    count(*sol);
    return sol;
}

}  // namespace rt
