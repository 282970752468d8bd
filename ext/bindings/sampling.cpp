// Sampling: _core.CameraSampler, how a render's camera samples are made (the core makes
// them batch by batch, integrators/batch.h); the probe _core.testing.camera_samples makes
// a batch's camera dimensions for the caller.
#include "bindings/convert.h"

namespace rt::bind {

namespace {

void check_sampler(int kind, int width, uint32_t spp, int dims) {
    if (kind != (int)SamplerKind::Stratified && kind != (int)SamplerKind::Sobol)
        throw py::value_error("unknown sampler kind");
    if (dims != 2 && dims != 4 && dims != 5) throw py::value_error("dims must be 2, 4 or 5");
    if (width < 1 || spp < 1) throw py::value_error("width and spp must be >= 1");
}

}  // namespace

void bind_sampling(py::module_& m, py::module_& testing) {
    py::native_enum<SamplerKind>(m, "SamplerKind", "enum.IntEnum", "The samplers (sampling/sampler.h)")
        .value("stratified", SamplerKind::Stratified)
        .value("sobol", SamplerKind::Sobol)
        .finalize();

    py::class_<CameraSampling>(m, "CameraSampler",
                               "How a render's camera samples are made: sampler kind, seed, image width, spp (the "
                               "stratified sampler's strata), camera dimensions (2 film, 4 and lens, 5 and time) and "
                               "the shutter the time is mapped onto")
        .def(py::init([](int kind, uint32_t seed, int width, uint32_t spp, int dims, double open, double close) {
                 check_sampler(kind, width, spp, dims);
                 CameraSampling s;
                 s.request.kind = (SamplerKind)kind;
                 s.request.seed = seed;
                 s.request.width = width;
                 s.request.spp = spp;
                 s.request.dims = dims;
                 s.shutter_open = open;
                 s.shutter_close = close;
                 return s;
             }),
             py::arg("kind"), py::arg("seed"), py::arg("width"), py::arg("spp"), py::arg("dims") = 5,
             py::arg("shutter_open") = 0.0, py::arg("shutter_close") = 0.0);

    testing.def(
        "camera_samples",
        [](int kind, uint32_t seed, int width, uint32_t spp, const Array<uint32_t>& pixels, uint32_t first,
           uint32_t per_pixel, py::object film_obj, py::object ids_obj, int threads, int dims) {
            check_sampler(kind, width, spp, dims);
            if (per_pixel < 1) throw py::value_error("per_pixel must be >= 1");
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
