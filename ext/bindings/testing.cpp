// _core.testing: probes of the core's building blocks that only tests and benchmarks
// call (closed forms, distributions, the bare Embree yardstick).
#include "bindings/convert.h"

#include <atomic>
#include <chrono>

#include "film/film.h"
#include "integrators/photon_map.h"
#include "media/medium.h"
#include "media/tracking.h"
#include "media/vdb_file.h"
#include "parallel.h"
#include "shading/bsdf.h"
#include "shading/bump.h"
#include "shading/fresnel.h"
#include "shading/glossy.h"
#include "tracing.h"

namespace rt::bind {

namespace {

const float* film_pointer(const Array<float>& xy) {
    if (xy.ndim() != 2 || xy.shape(1) != 2) throw py::value_error("film samples must have shape (N, 2)");
    return xy.data();
}

}  // namespace

void bind_testing(py::module_& m) {
    m.def(
        "glossy_directions",
        [](std::vector<double> d, std::vector<double> n, double roughness, const Array<double>& u, bool transmit,
           double eta) {
            if (u.ndim() != 2 || u.shape(1) != 2) throw py::value_error("u must have shape (N, 2)");
            Vec3 dv = normalize(vec3(d, "d")), nv = normalize(vec3(n, "n"));
            Vec3 perfect;
            if (transmit && !refract(dv, nv, eta, perfect)) throw py::value_error("total internal reflection");
            py::array_t<double> out({(py::ssize_t)u.shape(0), (py::ssize_t)3});
            auto o = out.mutable_unchecked<2>();
            auto uu = u.unchecked<2>();
            double alpha = glossy_alpha(roughness);
            for (py::ssize_t i = 0; i < u.shape(0); ++i) {
                Vec3 r = transmit ? glossy_refract(dv, nv, nv, eta, alpha, uu(i, 0), uu(i, 1), perfect)
                                  : glossy_reflect(dv, nv, nv, alpha, uu(i, 0), uu(i, 1));
                o(i, 0) = r.x, o(i, 1) = r.y, o(i, 2) = r.z;
            }
            return out;
        },
        py::arg("d"), py::arg("n"), py::arg("roughness"), py::arg("u"), py::arg("transmit") = false,
        py::arg("eta") = 1.0,
        "The glossy lobe's directions (shading/glossy.h) for incident unit d off normal n, one per row of "
        "sampler values u (N, 2); transmit: the refracted lobe with eta = eta_i / eta_t (tests).");

    m.def(
        "sample_area_light",
        [](int kind, const Array<double>& matrix, std::vector<double> p, const Array<double>& u) {
            if (kind != (int)AreaShape::Sphere && kind != (int)AreaShape::Disc && kind != (int)AreaShape::Rectangle)
                throw py::value_error("only spheres, discs and rectangles are sampled this way");
            if (matrix.ndim() != 2 || matrix.shape(0) != 3 || matrix.shape(1) != 4)
                throw py::value_error("matrix must have shape (3, 4)");
            Affine m;
            for (int a = 0; a < 3; ++a)
                for (int b = 0; b < 4; ++b) m.m[a][b] = matrix.data()[4 * a + b];
            AreaLight al = make_area_light((AreaShape)kind, 0, m);
            Vec3 pv = vec3(p, "p");
            py::array_t<double> out({(py::ssize_t)u.shape(0), (py::ssize_t)5});
            auto o = out.mutable_unchecked<2>();
            auto uu = u.unchecked<2>();
            for (py::ssize_t i = 0; i < u.shape(0); ++i) {
                EmitterSample e{{0, 0, 0}, 0, 0};
                bool ok = sample_area_light(al, pv, uu(i, 0), uu(i, 1), e);
                o(i, 0) = e.dir.x, o(i, 1) = e.dir.y, o(i, 2) = e.dir.z, o(i, 3) = e.dist, o(i, 4) = ok ? e.weight : 0;
            }
            return out;
        },
        py::arg("kind"), py::arg("matrix"), py::arg("p"), py::arg("u"),
        "Samples of one area light (its shape kind and 3x4 world_from_object) seen from p: (N, 5) direction, distance, "
        "solid-angle weight (0 where the sample does not count) (tests).");

    // The physical reading of one material (shading/bsdf.h), for tests: a Bsdf built from
    // the fields as gr.material{} names them, with ng = n.
    // The physical reading of one material (shading/bsdf.h), with ng = n.
    auto bsdf_of = [](const Material& mat, const Vec3& n, const Vec3& wo, double eta_i, double eta_t, bool radiance) {
        return Bsdf(mat, mat.kd, n, n, wo, eta_i, eta_t, radiance);
    };
    m.def(
        "bsdf_eval",
        [bsdf_of](const Material& material, std::vector<double> n, std::vector<double> wo, const Array<double>& wi,
                  double eta_i, double eta_t, bool radiance) {
            Bsdf b = bsdf_of(material, normalize(vec3(n, "n")), normalize(vec3(wo, "wo")), eta_i, eta_t, radiance);
            if (wi.ndim() != 2 || wi.shape(1) != 3) throw py::value_error("wi must have shape (N, 3)");
            py::array_t<double> out({(py::ssize_t)wi.shape(0), (py::ssize_t)4});
            auto o = out.mutable_unchecked<2>();
            auto w = wi.unchecked<2>();
            for (py::ssize_t i = 0; i < wi.shape(0); ++i) {
                double pdf;
                Vec3 f = b.eval(Vec3(w(i, 0), w(i, 1), w(i, 2)), pdf);
                o(i, 0) = f.x, o(i, 1) = f.y, o(i, 2) = f.z, o(i, 3) = pdf;
            }
            return out;
        },
        py::arg("material"), py::arg("n"), py::arg("wo"), py::arg("wi"), py::arg("eta_i") = 1.0, py::arg("eta_t") = 1.5,
        py::arg("radiance") = true,
        "(N, 4): f |cos theta_i| (RGB) of the material's continuous lobes for each unit wi, and the density "
        "with which bsdf_sample draws wi through them (shading/bsdf.h; tests)");
    m.def(
        "bsdf_sample",
        [bsdf_of](const Material& material, std::vector<double> n, std::vector<double> wo, const Array<double>& u,
                  double eta_i, double eta_t, bool radiance) {
            Bsdf b = bsdf_of(material, normalize(vec3(n, "n")), normalize(vec3(wo, "wo")), eta_i, eta_t, radiance);
            if (u.ndim() != 2 || u.shape(1) != 3) throw py::value_error("u must have shape (N, 3): lobe, u1, u2");
            py::array_t<double> out({(py::ssize_t)u.shape(0), (py::ssize_t)10});
            auto o = out.mutable_unchecked<2>();
            auto uu = u.unchecked<2>();
            for (py::ssize_t i = 0; i < u.shape(0); ++i) {
                BsdfSample bs;
                bool ok = b.sample(uu(i, 0), uu(i, 1), uu(i, 2), bs);
                for (int k = 0; k < 10; ++k) o(i, k) = 0;
                if (!ok) continue;
                o(i, 0) = bs.wi.x, o(i, 1) = bs.wi.y, o(i, 2) = bs.wi.z;
                o(i, 3) = bs.weight.x, o(i, 4) = bs.weight.y, o(i, 5) = bs.weight.z;
                o(i, 6) = bs.pdf, o(i, 7) = bs.delta ? 1 : 0, o(i, 8) = bs.transmitted ? 1 : 0, o(i, 9) = 1;
            }
            return out;
        },
        py::arg("material"), py::arg("n"), py::arg("wo"), py::arg("u"), py::arg("eta_i") = 1.0, py::arg("eta_t") = 1.5,
        py::arg("radiance") = true,
        "(N, 10) per sampler triple (lobe, u1, u2): wi xyz, weight f|cos|/pdf RGB, pdf (0 for a delta lobe), "
        "delta, transmitted, ok (0: no sample, the rest zero) (shading/bsdf.h; tests)");
    m.def("power_heuristic", &power_heuristic, py::arg("a"), py::arg("b"),
          "The MIS weight of a strategy of density a against one of density b (lights/light_sampler.h)");

    m.def(
        "filter_weight",
        [](int kind, double radius, const Array<double>& x) {
            if (kind < 0 || kind >= kFilterKinds) throw py::value_error("unknown filter kind");
            Filter f = Filter::make((FilterKind)kind, radius);
            Array<double> w({x.size()});
            for (py::ssize_t i = 0; i < x.size(); ++i) w.mutable_data()[i] = f.weight(x.data()[i]);
            return w;
        },
        py::arg("kind"), py::arg("radius"), py::arg("x"), "The normalised 1-D filter profile at offsets x (pixels)");

    m.def(
        "sample_values",
        [](int kind, uint32_t seed, const Array<uint32_t>& pixels, const Array<uint32_t>& samples, uint32_t dim) {
            if (pixels.size() != samples.size()) throw py::value_error("pixels and samples differ in length");
            Array<float> u({pixels.size()});
            for (py::ssize_t i = 0; i < pixels.size(); ++i)
                u.mutable_data()[i] = sample_value((SamplerKind)kind, seed, pixels.data()[i], samples.data()[i], dim);
            return u;
        },
        py::arg("kind"), py::arg("seed"), py::arg("pixels"), py::arg("samples"), py::arg("dim"),
        "sampling/sampler.h's u(seed, pixel, sample, dim): 0 stratified's uniforms, 1 Owen-scrambled Sobol");

    m.def(
        "sobol_block_values",
        [](uint32_t seed, const Array<uint32_t>& pixels, const Array<uint32_t>& samples, uint32_t group) {
            if (pixels.size() != samples.size()) throw py::value_error("pixels and samples differ in length");
            const size_t n = (size_t)pixels.size();
            Array<float> u({(size_t)4, n});
            float* out = u.mutable_data();
            for (size_t b = 0; b < n; b += kSobolBlock)
                sobol_group_block(seed, pixels.data() + b, samples.data() + b, std::min(kSobolBlock, n - b), group,
                                  out + b, n);
            return u;
        },
        py::arg("seed"), py::arg("pixels"), py::arg("samples"), py::arg("group"),
        "Dimensions 4 group .. 4 group + 3 as the path tracer draws them, a block of samples at once "
        "(sobol_group_block): shape (4, N), for tests against sample_values");

    m.def(
        "camera_rays",
        [](py::dict camera, const Array<float>& film) {
            Camera cam = camera_from(camera);
            SampleBatch b = sample_batch(film);
            Array<double> o({(py::ssize_t)b.count, (py::ssize_t)3}), d({(py::ssize_t)b.count, (py::ssize_t)3});
            Array<bool> ok({(py::ssize_t)b.count});
            for (size_t i = 0; i < b.count; ++i) {
                const float* f = b.film + (size_t)b.stride * i;
                Ray r{};
                bool valid = cam.generate(f[0], f[1], b.stride >= 4 ? f[2] : 0.5, b.stride >= 4 ? f[3] : 0.5, r);
                ok.mutable_data()[i] = valid;
                double* po = o.mutable_data() + 3 * i;
                double* pd = d.mutable_data() + 3 * i;
                po[0] = r.o.x, po[1] = r.o.y, po[2] = r.o.z;
                pd[0] = r.d.x, pd[1] = r.d.y, pd[2] = r.d.z;
            }
            return py::make_tuple(o, d, ok);
        },
        py::arg("camera"), py::arg("film"), "The camera's rays for film samples: origins, directions, valid");

    m.def(
        "trace_primary_bare",
        [](Scene& scene, py::dict camera, const Array<float>& film_xy, int threads) {
            // The benchmark's yardstick: the same primary rays, closest hit only, no shading,
            // through the same packet stream the integrators use.
            Camera cam = camera_from(camera);
            const float* xy = film_pointer(film_xy);
            size_t n = (size_t)film_xy.shape(0);
            std::atomic<uint64_t> hit_count{0};
            double seconds;
            {
                py::gil_scoped_release nogil;
                scene.commit();
                auto t0 = std::chrono::steady_clock::now();
                const size_t chunk = 256;
                parallel_for((n + chunk - 1) / chunk, threads, [&](size_t c, int) {
                    size_t b = c * chunk, m = std::min(chunk, n - b);
                    Ray rays[chunk];
                    Hit hits[chunk];
                    Vec3 dir[chunk];
                    cam.directions(xy + 2 * b, 2, m, dir);  // as the integrators make them
                    for (size_t i = 0; i < m; ++i)          // field by field, as the driver does
                        rays[i].o = cam.eye, rays[i].d = dir[i], rays[i].tmax = INFINITY, rays[i].time = 0;
                    intersect_stream(scene.handle(), rays, m, hits, true);
                    uint64_t k = 0;
                    for (size_t i = 0; i < m; ++i) k += hits[i].hit();
                    hit_count += k;
                });
                seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            }
            return py::make_tuple((uint64_t)n, (uint64_t)hit_count, seconds);
        },
        py::arg("scene"), py::arg("camera"), py::arg("film_xy"), py::arg("threads") = 0,
        "Primary rays through Embree with no shading: (rays, hits, seconds)");

    // Heterogeneous media's estimators (media/tracking.h) along one ray through a grid.
    m.def(
        "track",
        [](Array<float> grid, const std::vector<double>& lo, const std::vector<double>& hi,
           const std::vector<double>& sigma_a, const std::vector<double>& sigma_s, const std::vector<double>& o,
           const std::vector<double>& d, double t1, int n, uint32_t seed) {
            if (grid.ndim() != 3) throw py::value_error("grid: (nz, ny, nx)");
            DensityGrid g;
            g.nz = (int)grid.shape(0), g.ny = (int)grid.shape(1), g.nx = (int)grid.shape(2);
            g.values.assign(grid.data(), grid.data() + grid.size());
            g.prepare();
            Medium med;
            med.sigma_a = vec3(sigma_a, "sigma_a"), med.sigma_s = vec3(sigma_s, "sigma_s");
            const Vec3 l = vec3(lo, "lo"), ray_o = vec3(o, "o"), ray_d = normalize(vec3(d, "d"));
            const PlacedGrid pg{&g, l, vec3(hi, "hi") - l};
            const Vec3 marched = transmittance(med.sigma_t(), march_optical(pg, ray_o, ray_d, 0.0, t1));
            Vec3 ratio{0, 0, 0}, passed{0, 0, 0}, scattered{0, 0, 0};
            for (int k = 0; k < n; ++k) {
                TrackRng rng(hash3(seed, (uint32_t)k, 17u));
                ratio += ratio_track(med, pg, ray_o, ray_d, 0.0, t1, rng);
                double t;
                Vec3 w;
                if (delta_track(med, pg, ray_o, ray_d, t1, {1, 1, 1}, rng, t, w))
                    scattered += w;
                else
                    passed += w;
            }
            auto tup = [](const Vec3& v) { return py::make_tuple(v.x, v.y, v.z); };
            return py::make_tuple(tup(marched), tup(ratio / n), tup(passed / n), tup(scattered / n));
        },
        py::arg("grid"), py::arg("lo"), py::arg("hi"), py::arg("sigma_a"), py::arg("sigma_s"), py::arg("o"),
        py::arg("d"), py::arg("t1"), py::arg("n"), py::arg("seed") = 0,
        "media/tracking.h along o + t d, t in [0, t1], through the density grid (nz, ny, nx) over the box lo, hi: "
        "(marched transmittance, ratio tracking's mean over n, delta tracking's mean weight of the walks that "
        "passed, and of those that scattered), each RGB");

    // The shading building blocks, for tests against closed forms.
    m.def("hg_sample_cos", py::vectorize([](double g, double u) { return hg_sample_cos(g, u); }), py::arg("g"),
          py::arg("u"), "media/medium.h: the cosine of a Henyey-Greenstein scattering angle drawn with u in [0, 1)");
    m.def("hg_phase", py::vectorize([](double g, double c) { return hg_phase(c, g); }), py::arg("g"),
          py::arg("cos_theta"), "media/medium.h: the Henyey-Greenstein phase function, per steradian");
    m.def("fresnel_dielectric", py::vectorize(fresnel_dielectric), py::arg("cos_i"), py::arg("eta_i"), py::arg("eta_t"),
          "Exact unpolarised Fresnel reflectance of a smooth dielectric interface");
    m.def(
        "refract",
        [](const std::vector<double>& d, const std::vector<double>& n, double eta) -> py::object {
            Vec3 out;
            if (!refract(normalize(vec3(d, "d")), normalize(vec3(n, "n")), eta, out)) return py::none();
            return py::make_tuple(out.x, out.y, out.z);
        },
        py::arg("d"), py::arg("n"), py::arg("eta"),
        "Snell refraction of direction d at normal n (facing d), eta = eta_i / eta_t; None on total internal "
        "reflection");
    m.def(
        "texture_lookup",
        [](const Texture& t, const Array<double>& uv, const Array<double>& p_obj, const Array<double>& footprint,
           const Array<double>& area) {
            size_t n = (size_t)uv.shape(0);
            if (uv.ndim() != 2 || uv.shape(1) != 2 || p_obj.ndim() != 2 || p_obj.shape(1) != 3 ||
                (size_t)p_obj.shape(0) != n || (size_t)footprint.size() != n || (size_t)area.size() != n)
                throw py::value_error("uv (N, 2), p_obj (N, 3), footprint (N,), area (N,) expected");
            Array<double> colour({(py::ssize_t)n, (py::ssize_t)3}), lod({(py::ssize_t)n});
            for (size_t i = 0; i < n; ++i) {
                // Solid textures in world space read the same point: the test frame is the world.
                TextureQuery q{uv.data()[2 * i], uv.data()[2 * i + 1], row3(p_obj, i),
                               row3(p_obj, i),   footprint.data()[i],  area.data()[i]};
                Vec3 c = evaluate(t, q);
                double* o = colour.mutable_data() + 3 * i;
                o[0] = c.x;
                o[1] = c.y;
                o[2] = c.z;
                lod.mutable_data()[i] = mip_level(t, q);
            }
            return py::make_tuple(colour, lod);
        },
        py::arg("texture"), py::arg("uv"), py::arg("p_obj"), py::arg("footprint"), py::arg("area"),
        "Evaluate a texture at N points as the integrator does: (colour (N, 3), mip level (N,))");
    m.def(
        "bump_normal",
        [](const Texture& t, double strength, const std::vector<double>& n, const std::vector<double>& dpdu,
           const std::vector<double>& dpdv, double u, double v, double lod) {
            Vec3 r =
                bump_normal(t, strength, normalize(vec3(n, "n")), vec3(dpdu, "dpdu"), vec3(dpdv, "dpdv"), u, v, lod);
            return py::make_tuple(r.x, r.y, r.z);
        },
        py::arg("texture"), py::arg("strength"), py::arg("n"), py::arg("dpdu"), py::arg("dpdv"), py::arg("u"),
        py::arg("v"), py::arg("lod") = 0.0, "The bumped shading normal the integrator uses");

    // --- Environment importance sampling and the photon map (tests) ---
    auto dirs_of = [](const Array<double>& d, const char* what) {
        if (d.ndim() != 2 || d.shape(1) != 3) throw py::value_error(std::string(what) + " must have shape (N, 3)");
        return (size_t)d.shape(0);
    };
    m.def(
        "environment_sample",
        [](const Array<float>& env, const Array<double>& u) {
            if (u.ndim() != 2 || u.shape(1) != 2) throw py::value_error("u must have shape (N, 2)");
            Environment e = environment_view(env);
            size_t n = (size_t)u.shape(0);
            Array<double> out({(py::ssize_t)n, (py::ssize_t)4});
            double* o = out.mutable_data();
            const double* uu = u.data();
            {
                py::gil_scoped_release nogil;
                EnvironmentSampler s;
                s.build(e);
                for (size_t i = 0; i < n; ++i) {
                    double pdf;
                    Vec3 d = s.sample(uu[2 * i], uu[2 * i + 1], pdf);
                    o[4 * i] = d.x, o[4 * i + 1] = d.y, o[4 * i + 2] = d.z, o[4 * i + 3] = pdf;
                }
            }
            return out;
        },
        py::arg("env"), py::arg("u"),
        "Importance-sample an (H, W, 3) float32 environment (lights/environment_sampling.h) with sampler "
        "values u (N, 2) in [0, 1): (N, 4) direction x, y, z and its solid-angle pdf (tests).");
    m.def(
        "environment_pdf",
        [dirs_of](const Array<float>& env, const Array<double>& dirs) {
            Environment e = environment_view(env);
            size_t n = dirs_of(dirs, "dirs");
            Array<double> out({(py::ssize_t)n});
            double* o = out.mutable_data();
            {
                py::gil_scoped_release nogil;
                EnvironmentSampler s;
                s.build(e);
                for (size_t i = 0; i < n; ++i) o[i] = s.pdf(row3(dirs, i));
            }
            return out;
        },
        py::arg("env"), py::arg("dirs"),
        "Solid-angle pdf of environment_sample producing each unit direction (tests).");
    m.def(
        "environment_mean_luminance",
        [](const Array<float>& env) {
            Environment e = environment_view(env);
            EnvironmentSampler s;
            {
                py::gil_scoped_release nogil;
                s.build(e);
            }
            return s.mean_luminance();
        },
        py::arg("env"), "Solid-angle mean over the sphere of the lookup's luminance (tests).");
    m.def(
        "environment_lookup",
        [dirs_of](const Array<float>& env, const Array<double>& dirs) {
            Environment e = environment_view(env);
            size_t n = dirs_of(dirs, "dirs");
            Array<double> out({(py::ssize_t)n, (py::ssize_t)3});
            double* o = out.mutable_data();
            {
                py::gil_scoped_release nogil;
                for (size_t i = 0; i < n; ++i) {
                    Vec3 c = e.lookup(row3(dirs, i));
                    o[3 * i] = c.x, o[3 * i + 1] = c.y, o[3 * i + 2] = c.z;
                }
            }
            return out;
        },
        py::arg("env"), py::arg("dirs"), "Environment::lookup (bilinear) for each direction: (N, 3) (tests).");

    m.def(
        "photon_knn",
        [dirs_of](const Array<double>& points, const Array<double>& queries, int k, double max_radius, int threads,
                  bool with_r2) {
            size_t n = dirs_of(points, "points"), m = dirs_of(queries, "queries");
            if (k < 1) throw py::value_error("k must be at least 1, got " + std::to_string(k));
            if (!(max_radius >= 0)) throw py::value_error("max_radius must be >= 0");
            Array<int64_t> idx({(py::ssize_t)m, (py::ssize_t)k});
            Array<double> d2({(py::ssize_t)m, (py::ssize_t)k});
            int64_t* oi = idx.mutable_data();
            double* od = d2.mutable_data();
            Array<double> radius2({(py::ssize_t)m});
            double* orr = radius2.mutable_data();
            {
                py::gil_scoped_release nogil;
                // The photon's power carries its row in `points` through build()'s reordering.
                std::vector<Photon> ph(n);
                for (size_t i = 0; i < n; ++i) ph[i] = {row3(points, i), {(double)i, 0, 0}, {0, 0, 1}};
                PhotonMap map;
                map.build(std::move(ph));
                double max_r2 = max_radius * max_radius;
                threads = resolve_threads(threads);
                std::vector<std::vector<uint32_t>> scratch(threads);
                for (auto& s : scratch) s.reserve(k);
                const size_t chunk = 256;
                parallel_for((m + chunk - 1) / chunk, threads, [&](size_t c, int worker) {
                    std::vector<uint32_t>& out = scratch[worker];
                    for (size_t q = c * chunk; q < std::min(m, (c + 1) * chunk); ++q) {
                        double r2;
                        Vec3 x = row3(queries, q);
                        map.knn(x, k, max_r2, out, r2);
                        orr[q] = r2;
                        for (int j = 0; j < k; ++j) {
                            bool have = (size_t)j < out.size();
                            const Photon* p = have ? &map.photons()[out[j]] : nullptr;
                            oi[q * k + j] = have ? (int64_t)p->power.x : -1;
                            od[q * k + j] = have ? dot(p->p - x, p->p - x) : INFINITY;
                        }
                    }
                });
            }
            if (with_r2) return py::tuple(py::make_tuple(idx, d2, radius2));
            return py::tuple(py::make_tuple(idx, d2));
        },
        py::arg("points"), py::arg("queries"), py::arg("k"), py::arg("max_radius") = INFINITY, py::arg("threads") = 0,
        py::arg("with_r2") = false,
        "k nearest of points (N, 3) to each query (M, 3) within max_radius through PhotonMap "
        "(integrators/photon_map.h): (indices int64 (M, k) into points, -1 padded; squared distances "
        "float64 (M, k), inf padded), nearest first; with_r2: also knn's r2 (M,) (tests).");

    // OpenVDB's sparse fill (media/vdb_file.h): a huge grid in a small file.
    m.def(
        "write_vdb_box",
        [](const std::string& path, const std::string& name, std::array<int32_t, 3> lo, std::array<int32_t, 3> hi,
           float value) {
            try {
                write_vdb_box(path, name, lo, hi, value);
            } catch (const VdbError& e) {
                throw py::value_error(e.what());
            }
        },
        py::arg("path"), py::arg("name"), py::arg("lo"), py::arg("hi"), py::arg("value"),
        "An OpenVDB file of one float grid active at `value` over the index box lo..hi (inclusive), "
        "sparse-filled (tiles): a huge grid in a small file (tests).");
}

}  // namespace rt::bind
