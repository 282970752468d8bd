// BDPT's kernel (integrators/bdpt_kernel.h) at a vertex: what it adds (s = 0), the joins it
// asks for as shadow rays (s = 1, s and t >= 2, t = 1), and how its subpath goes on.
#include <algorithm>
#include <cmath>

#include "integrators/bdpt_kernel.h"

namespace rt {

namespace bdpt_detail {

void BdptKernel::hit(Lane<BdptKernel>& ln, const Vertex<State>& v) {
    if (volumetric && v.mat.null_boundary()) return cross_boundary(ln, v);  // no vertex
    double eta_i = 1.0, eta_t = 1.0;
    const bool crossing = v.mat.transparent();
    MediumStack after;
    if (crossing) after = cross_interface(scene, v.st.media, v.s, v.mat, eta_i, eta_t);
    if (v.st.light)
        light_vertex(ln, v, after, crossing, eta_i, eta_t);
    else
        camera_vertex(ln, v, after, crossing, eta_i, eta_t);
}

// Camera vertex t - 1 (a path of t - 1 segments to here).
void BdptKernel::camera_vertex(Lane<BdptKernel>& ln, const Vertex<State>& v, const MediumStack& after, bool crossing,
                               double eta_i, double eta_t) {
    const uint32_t i = v.st.sample;
    std::vector<PathVertex>& cam = ln.scratch.cam[i];
    const int t = (int)cam.size() + 1;
    const Bsdf bsdf(v.mat, v.kd, v.ns, v.s.ng, -v.ray.d, eta_i, eta_t, true);
    push_surface_vertex(cam, v, v.tp, eta_i, eta_t, bsdf, true);
    push_media(ln, i, false, v.st.media, crossing ? after : v.st.media);
    const double time = v.ray.time;
    if (v.s.front && v.mat.emissive() && runs(ln, i, 0, t)) {  // s = 0
        Vec3 c = v.tp * v.mat.emission * settings.strategy_weight(0, t, emitter_weight(ln, i, time, v.s));
        if (std::isfinite(c.x + c.y + c.z)) ln.cam.L[i] += c;
    }
    if (t > settings.max_depth) return;  // every join adds a segment
    const uint32_t b = kStart.count + layout.count * (uint32_t)v.depth;
    if (cam.back().connectible) {
        if (runs(ln, i, 1, t))
            light_sample(ln, i, time, value(ln, i, b + layout.pick), value(ln, i, b + layout.light),
                         value(ln, i, b + layout.light + 1));
        const int lit = (int)ln.scratch.lit[i].size();
        for (int s = 2; s <= lit && s + t - 1 <= settings.max_depth; ++s)
            if (runs(ln, i, s, t)) join(ln, i, t, s, time);
    }
    if (!goes_on(ln, i, false, t)) return;
    extend(ln, v, v.tp, cam, bsdf, after, crossing, b + layout.bsdf, b + layout.lobe, b + layout.roulette, true);
}

// Light vertex s - 1 (s - 1 segments from the light).
void BdptKernel::light_vertex(Lane<BdptKernel>& ln, const Vertex<State>& v, const MediumStack& after, bool crossing,
                              double eta_i, double eta_t) {
    const uint32_t i = v.st.sample;
    std::vector<PathVertex>& lit = ln.scratch.lit[i];
    const int s = (int)lit.size() + 1;
    Vec3 tp = v.tp;
    // (Past index-matched boundaries the first ray is no longer the one from the light.)
    if (s == 2 && lit[0].kind == VertexKind::PointLight)
        tp = tp * point_falloff(lit[0], v.depth == 0 ? (double)v.hit.t : length(v.s.p - lit[0].p));
    const Bsdf bsdf(v.mat, v.kd, v.ns, v.s.ng, -v.ray.d, eta_i, eta_t, false);
    push_surface_vertex(lit, v, tp, eta_i, eta_t, bsdf, false);
    push_media(ln, i, true, v.st.media, crossing ? after : v.st.media);
    const double time = v.ray.time;
    if (lit.back().connectible) {
        if (pinhole && runs(ln, i, s, 1)) splat_to_camera(ln, i, time);
        const int cam = (int)ln.scratch.cam[i].size();
        for (int t = 2; t <= cam && s + t - 1 <= settings.max_depth; ++t)
            if (runs(ln, i, s, t)) join(ln, i, t, s, time);
    }
    if (s + 1 > settings.max_depth) return;  // the next light vertex would join nothing
    if (!goes_on(ln, i, true, s)) return;
    const uint32_t b = kStart.count + layout.count * (uint32_t)v.depth;
    extend(ln, v, tp, lit, bsdf, after, crossing, b + layout.light_bsdf, b + layout.light_lobe,
           b + layout.light_roulette, false);
}

// The subpath goes on by a BSDF sample (its pair, lobe pick and roulette at the dimensions
// given), with Russian roulette (none for a fixed strategy: its subpaths have their length).
void BdptKernel::extend(Lane<BdptKernel>& ln, const Vertex<State>& v, const Vec3& tp, std::vector<PathVertex>& path,
                        const Bsdf& bsdf, const MediumStack& after, bool crossing, uint32_t bsdf_dim, uint32_t lobe_dim,
                        uint32_t rr_dim, bool radiance) {
    const uint32_t i = v.st.sample;
    BsdfSample bs;
    const float lobe = lobe_values ? value(ln, i, lobe_dim) : 0.0f;
    if (!bsdf.sample(lobe, value(ln, i, bsdf_dim), value(ln, i, bsdf_dim + 1), bs)) return;
    Vec3 next = tp * bs.weight;
    double eta_scale = v.st.eta_scale;
    if (radiance && bs.transmitted) eta_scale /= bsdf.radiance_scale();
    if (roulette(ln, i) &&
        (int)path.size() - 1 >= settings.rr_depth) {  // segments so far (v.depth + 1 but past boundaries)
        double q = std::min(0.95, max_component(next) * v.st.rr_scale * eta_scale);
        if (!(value(ln, i, rr_dim) < q)) return;
        next = next / q;
    }
    if (!(max_component(next) > 0)) return;
    PathVertex& pv = path.back();
    PathVertex& prev = path[path.size() - 2];
    if (bs.delta) {
        pv.delta = true;
        prev.pdf_rev = 0;
    } else {
        prev.pdf_rev = to_area(scatter_pdf(pv, v.mat, bs.wi, pv.wo), pv, prev);
    }
    const double eps = surface_epsilon(v.s.p, v.hit.t);
    Ray& nr = ln.next_rays.push();
    nr.o = v.s.p + v.s.ng * (bs.transmitted ? -eps : eps), nr.d = bs.wi, nr.tmax = INFINITY, nr.time = v.ray.time;
    State& nx = ln.next_state.push();
    nx.throughput = next;
    nx.media = crossing && bs.transmitted ? after : v.st.media;
    nx.cone_width = v.cone;
    nx.pdf_dir = bs.delta ? 0.0 : bs.pdf;
    nx.rr_scale = v.st.rr_scale;
    nx.eta_scale = eta_scale;
    nx.sample = i;
    nx.light = v.st.light;
    nx.crossed = 0;
}

// s = 0: the weight of the emitter the camera subpath's last vertex found.
double BdptKernel::emitter_weight(Lane<BdptKernel>& ln, uint32_t i, double time, const SurfaceHit& s) const {
    const std::vector<PathVertex>& cam = ln.scratch.cam[i];
    const int t = (int)cam.size();
    const int32_t e = lights.entry_of_solid(s.solid);
    if (e < 0) return 1.0;  // not a light subpaths start from: found only so
    const PathVertex& pt = cam.back();
    AreaLight m;
    const AreaLight& a = area_at(e, time, m);
    JoinDensities j;
    j.pt_rev = start_pick(e) * area_light_position_pdf(a, pt.p);
    j.pt_minus_rev = to_area(std::max(0.0, dot(pt.ng, pt.wo)) / M_PI, pt, cam[t - 2]);
    return mis_weight(cam, t, ln.scratch.lit[i], 0, j, pinhole);
}

// s = 1: a light sample at the camera subpath's last vertex.
void BdptKernel::light_sample(Lane<BdptKernel>& ln, uint32_t i, double time, float pick, float u1, float u2) {
    const std::vector<PathVertex>& cam = ln.scratch.cam[i];
    const int t = (int)cam.size();
    const PathVertex& pt = cam.back();
    LightSample ls;
    if (!lights.sample(pt.p, time, pick, u1, u2, ls)) return;
    double pdf_c;
    Vec3 f = vertex_f(pt, pt.wo, ls.dir, true, pdf_c);
    Vec3 c = pt.beta * f * ls.li;
    if (!(max_component(c) > 0)) return;
    if (lights.kind_of(ls.entry) == LightSampler::Sky) {
        // Against the camera subpath's own direction only, as in the path tracer.
        c = c * settings.strategy_weight(1, t, power_heuristic(ls.pdf, pdf_c));
        const double eps = surface_epsilon(pt.p, 0.0);
        set_ray(grow_push(ln.shadow_rays), pt.p + pt.ng * (dot(ls.dir, pt.ng) > 0 ? eps : -eps), ls.dir, INFINITY,
                (float)time);
        grow_push(ln.shadow) = {i, c, 0, 0, false};
        if (ln.media_shadows) grow_push(ln.shadow_media) = *media_toward(ln, i, false, t - 1, ls.dir);
        return;
    }
    PathVertex q;
    q.p = pt.p + ls.dir * ls.dist;
    JoinDensities j;
    double pdf_emit;
    if (lights.kind_of(ls.entry) == LightSampler::Point) {
        q.kind = VertexKind::PointLight;
        j.q0_delta_light = true;
        j.q0_fwd = start_pick(ls.entry);
        pdf_emit = 1.0 / (4.0 * M_PI);
    } else {
        q.kind = VertexKind::AreaLight;
        q.ng = q.ns = ls.n;
        AreaLight m;
        j.q0_fwd = start_pick(ls.entry) * area_light_position_pdf(area_at(ls.entry, time, m), q.p);
        pdf_emit = std::max(0.0, -dot(ls.n, ls.dir)) / M_PI;
    }
    j.pt_rev = to_area(pdf_emit, q, pt);
    j.pt_minus_rev = to_area(vertex_pdf(pt, ls.dir, pt.wo), pt, cam[t - 2]);
    j.qs_rev = to_area(pdf_c, pt, q);
    c = c * settings.strategy_weight(1, t, mis_weight(cam, t, ln.scratch.lit[i], 1, j, pinhole));
    if (!(max_component(c) > 0) || !std::isfinite(c.x + c.y + c.z)) return;
    shadow(ln, pt.p, pt.ng, q.p, q.ng, time, {i, c, 0, 0, false}, media_toward(ln, i, false, t - 1, ls.dir));
}

// s, t >= 2: camera vertex t - 1 and light vertex s - 1 joined by a shadow ray.
void BdptKernel::join(Lane<BdptKernel>& ln, uint32_t i, int t, int s, double time) {
    const std::vector<PathVertex>& cam = ln.scratch.cam[i];
    const std::vector<PathVertex>& lit = ln.scratch.lit[i];
    const PathVertex& pt = cam[t - 1];
    const PathVertex& qs = lit[s - 1];
    if (!pt.connectible || !qs.connectible) return;
    Vec3 d = qs.p - pt.p;
    double d2 = dot(d, d);
    if (!(d2 > 0)) return;
    Vec3 dir = d / std::sqrt(d2);
    double pdf_c, pdf_l;
    Vec3 fc = vertex_f(pt, pt.wo, dir, true, pdf_c);
    if (!(max_component(fc) > 0)) return;
    Vec3 fl = vertex_f(qs, qs.wo, -dir, false, pdf_l);
    Vec3 c = pt.beta * fc * fl * qs.beta / d2;
    if (!(max_component(c) > 0)) return;
    JoinDensities j;
    j.qs_rev = to_area(pdf_c, pt, qs);
    j.pt_rev = to_area(pdf_l, qs, pt);
    j.pt_minus_rev = to_area(vertex_pdf(pt, dir, pt.wo), pt, cam[t - 2]);
    j.qs_minus_rev = to_area(vertex_pdf(qs, -dir, qs.wo), qs, lit[s - 2]);
    c = c * settings.strategy_weight(s, t, mis_weight(cam, t, lit, s, j, pinhole));
    if (!(max_component(c) > 0) || !std::isfinite(c.x + c.y + c.z)) return;
    shadow(ln, pt.p, pt.ng, qs.p, qs.ng, time, {i, c, 0, 0, false}, media_toward(ln, i, false, t - 1, dir));
}

// t = 1: the light subpath's last vertex seen by the (pinhole) camera, splatted where it
// projects. The pixel's importance is its share of the image, W = P / (A cos^3) per solid
// angle (P pixels, A the image plane's area at distance 1); the film divides the splats
// by the number of light subpaths.
void BdptKernel::splat_to_camera(Lane<BdptKernel>& ln, uint32_t i, double time) {
    const std::vector<PathVertex>& lit = ln.scratch.lit[i];
    const int s = (int)lit.size();
    const PathVertex& qs = lit.back();
    double pdf_cam;
    float fx, fy;
    if (!camera_pdf(qs.p, pdf_cam, fx, fy)) return;
    Vec3 to_eye = camera.eye - qs.p;
    double d2 = dot(to_eye, to_eye);
    if (!(d2 > 0)) return;
    Vec3 dir = to_eye / std::sqrt(d2);
    double pdf_l;
    Vec3 f = vertex_f(qs, qs.wo, dir, false, pdf_l);
    Vec3 c = qs.beta * f * (pixels * pdf_cam / d2);
    if (!(max_component(c) > 0)) return;
    PathVertex eye;
    eye.kind = VertexKind::Camera;
    eye.p = camera.eye;
    JoinDensities j;
    j.qs_rev = to_area(pdf_cam, eye, qs);
    j.qs_minus_rev = to_area(vertex_pdf(qs, dir, qs.wo), qs, lit[s - 2]);
    c = c * settings.strategy_weight(s, 1, mis_weight(ln.scratch.cam[i], 1, lit, s, j, true));
    if (!(max_component(c) > 0) || !std::isfinite(c.x + c.y + c.z)) return;
    shadow(ln, qs.p, qs.ng, camera.eye, Vec3{0, 0, 0}, time, {i, c, fx, fy, true},
           media_toward(ln, i, true, s - 1, dir));
}

}  // namespace bdpt_detail

RayCounts render_bdpt(const Scene& scene, const Camera& camera, const SampleBatch& samples,
                      const BdptSettings& settings, const SampleOutputs& out,
                      std::vector<std::vector<FilmSplat>>* splats) {
    bdpt_detail::BdptKernel kernel(scene, camera, settings, splats);
    const size_t chunks = (samples.count + bdpt_detail::BdptKernel::kChunk - 1) / bdpt_detail::BdptKernel::kChunk;
    if (splats) {
        splats->resize(chunks);
        for (auto& c : *splats) c.clear();
    }
    return render_samples(scene, camera, samples, kernel, settings.threads, out);
}

}  // namespace rt
