// The geometry buffer of non-photorealistic rendering's image-space passes
// (raytracer/npr/lines.py): for each film position the camera's ray through the lens centre
// and its closest hit, so the outlines see every camera model as it renders.
#include "bindings/convert.h"
#include "parallel.h"
#include "tracing.h"

namespace rt::bind {

void bind_npr(py::module_& m) {
    m.def(
        "primary_hits",
        [](Scene& scene, py::dict camera, const Array<float>& film_xy, float time, int threads) {
            if (film_xy.ndim() != 2 || film_xy.shape(1) != 2) throw py::value_error("film_xy must have shape (N, 2)");
            if (!(time >= 0 && time <= 1)) throw py::value_error("time must be within [0, 1]");
            const Camera cam = camera_from(camera);
            const size_t n = (size_t)film_xy.shape(0);
            const float* xy = film_xy.data();
            const auto count = (py::ssize_t)n;
            Array<float> t({count}), p({count, (py::ssize_t)3}), ns({count, (py::ssize_t)3}),
                d({count, (py::ssize_t)3});
            Array<int32_t> solid({count});
            float *pt = t.mutable_data(), *pp = p.mutable_data(), *pn = ns.mutable_data(), *pd = d.mutable_data();
            int32_t* ps = solid.mutable_data();
            {
                py::gil_scoped_release nogil;
                scene.commit();
                constexpr size_t kChunk = 256;
                parallel_for((n + kChunk - 1) / kChunk, threads, [&](size_t c, int) {
                    const size_t b = c * kChunk, k = std::min(kChunk, n - b);
                    Ray rays[kChunk];
                    Hit hits[kChunk];
                    for (size_t i = 0; i < k; ++i) {
                        Ray& r = rays[i];
                        if (!cam.generate(xy[2 * (b + i)], xy[2 * (b + i) + 1], 0.5, 0.5, r))
                            r.o = Vec3(NAN, NAN, NAN);  // outside a fisheye's circle: an inactive ray, a miss
                        r.time = time;
                    }
                    intersect_stream(scene.handle(), rays, k, hits, true);
                    for (size_t i = 0; i < k; ++i) {
                        const size_t j = b + i;
                        const Vec3& dir = rays[i].d;
                        pd[3 * j] = (float)dir.x, pd[3 * j + 1] = (float)dir.y, pd[3 * j + 2] = (float)dir.z;
                        if (!hits[i].hit()) {
                            pt[j] = INFINITY;
                            ps[j] = -1;
                            for (int a = 0; a < 3; ++a) pp[3 * j + a] = pn[3 * j + a] = 0.0f;
                            continue;
                        }
                        const SurfaceHit s = scene.surface(rays[i], hits[i]);
                        pt[j] = hits[i].t;
                        ps[j] = s.solid;
                        pp[3 * j] = (float)s.p.x, pp[3 * j + 1] = (float)s.p.y, pp[3 * j + 2] = (float)s.p.z;
                        pn[3 * j] = (float)s.ns.x, pn[3 * j + 1] = (float)s.ns.y, pn[3 * j + 2] = (float)s.ns.z;
                    }
                });
            }
            py::dict out;
            out["t"] = t;
            out["p"] = p;
            out["normal"] = ns;
            out["direction"] = d;
            out["solid"] = solid;
            return out;
        },
        py::arg("scene"), py::arg("camera"), py::arg("film_xy"), py::arg("time") = 0.0f, py::arg("threads") = 0,
        "The closest hit of the camera ray through each film position (N, 2) and the lens centre, at shutter "
        "fraction `time`: a dict of float32 t (inf: a miss), p (N, 3), normal (the shading normal, facing the "
        "ray), direction (the ray's, unit) and int32 solid (Scene.surface's numbering: one a primitive, CSG "
        "solid or mesh instance; -1 a miss)");
}

}  // namespace rt::bind
