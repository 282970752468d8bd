// Sampling: the camera dimensions of a batch of samples.
#include "bindings/convert.h"

namespace rt::bind {

void bind_sampling(py::module_& m) {
    py::native_enum<SamplerKind>(m, "SamplerKind", "enum.IntEnum", "The samplers (sampling/sampler.h)")
        .value("stratified", SamplerKind::Stratified)
        .value("sobol", SamplerKind::Sobol)
        .finalize();

    m.def(
        "camera_samples",
        [](int kind, uint32_t seed, int width, uint32_t spp, const Array<uint32_t>& pixels, uint32_t first,
           uint32_t per_pixel, py::object film_obj, py::object ids_obj, int threads, int dims) {
            if (kind != (int)SamplerKind::Stratified && kind != (int)SamplerKind::Sobol)
                throw py::value_error("unknown sampler kind");
            if (dims != 2 && dims != 4 && dims != 5) throw py::value_error("dims must be 2, 4 or 5");
            if (width < 1 || spp < 1 || per_pixel < 1) throw py::value_error("width, spp and per_pixel must be >= 1");
            size_t n = (size_t)pixels.size() * per_pixel;
            auto film = output_array<float>(film_obj, n, 5, "film");
            auto ids = output_array<uint32_t>(ids_obj, n, 2, "ids");
            CameraSampleRequest req;
            req.kind = (SamplerKind)kind;
            req.seed = seed;
            req.width = width;
            req.spp = spp;
            req.pixels = pixels.data();
            req.pixel_count = (size_t)pixels.size();
            req.first = first;
            req.per_pixel = per_pixel;
            req.threads = threads;
            req.dims = dims;
            float* f = film.mutable_data();
            uint32_t* d = ids.mutable_data();
            {
                py::gil_scoped_release nogil;
                camera_samples(req, f, d);
            }
            return py::make_tuple(film, ids);
        },
        py::arg("kind"), py::arg("seed"), py::arg("width"), py::arg("spp"), py::arg("pixels"), py::arg("first"),
        py::arg("per_pixel"), py::arg("film") = py::none(), py::arg("ids") = py::none(), py::arg("threads") = 0,
        py::arg("dims") = 5,
        "Camera dimensions of samples first..first+per_pixel-1 of each pixel (sampling/camera_samples.h): "
        "film (N,5) float32 x, y, lens u, v, time u; ids (N,2) uint32 pixel, sample");
}

}  // namespace rt::bind
