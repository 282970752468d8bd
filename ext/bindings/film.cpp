// The film: splatting samples into the float64 sums Python keeps.
#include "bindings/convert.h"

#include "film/film.h"

namespace rt::bind {

namespace {

// A writable C-contiguous float64 array of exactly `size` values, or null for None.
double* double_buffer(py::object given, size_t size, const char* what) {
    if (given.is_none()) return nullptr;
    auto a = py::array_t<double>::ensure(given);
    if (!a || (size_t)a.size() != size || !(a.flags() & py::array::c_style) || !a.writeable())
        throw py::value_error(std::string(what) + ": a writable C-contiguous float64 array of " + std::to_string(size) +
                              " values expected");
    return a.mutable_data();
}

}  // namespace

void bind_film(py::module_& m) {
    py::native_enum<FilterKind> kinds(m, "FilterKind", "enum.IntEnum", "The reconstruction filters (film/filter.h)");
    py::dict radii;
    for (const FilterInfo& f : kFilters) {
        kinds.value(f.name, f.kind);
        radii[f.name] = f.default_radius;
    }
    kinds.finalize();
    m.attr("filter_radius") = radii;  // each filter's default radius in pixels
    m.attr("MAX_FILTER_RADIUS") = kMaxFilterRadius;

    m.def(
        "film_add",
        [](int kind, double radius, const Array<float>& film, const Array<float>& radiance, py::object aov_obj,
           int width, int y_begin, int y_end, py::object accum, py::object stats, py::object aov_accum) {
            if (kind < 0 || kind >= kFilterKinds) throw py::value_error("unknown filter kind");
            if (!(radius > 0) || radius > kMaxFilterRadius)
                throw py::value_error("filter radius must be in (0, " + std::to_string(kMaxFilterRadius) + "]");
            SampleBatch b = sample_batch(film);
            if (radiance.ndim() != 2 || radiance.shape(1) != 3 || (size_t)radiance.shape(0) != b.count)
                throw py::value_error("radiance must have shape (N, 3)");
            Array<float> aov;
            if (!aov_obj.is_none()) {
                aov = aov_obj.cast<Array<float>>();
                if (aov.ndim() != 2 || aov.shape(1) != kAovFloats || (size_t)aov.shape(0) != b.count)
                    throw py::value_error("aov must have shape (N, 7)");
            }
            if (width < 1 || y_end <= y_begin) throw py::value_error("empty film rows");
            size_t pixels = (size_t)width * (size_t)(y_end - y_begin);
            FilmRows rows;
            rows.width = width;
            rows.y_begin = y_begin;
            rows.y_end = y_end;
            rows.accum = double_buffer(accum, 4 * pixels, "accum");
            if (!rows.accum) throw py::value_error("accum is required");
            rows.stats = double_buffer(stats, 3 * pixels, "stats");
            rows.aov = double_buffer(aov_accum, 8 * pixels, "aov_accum");
            Filter f = Filter::make((FilterKind)kind, radius);
            py::gil_scoped_release nogil;
            film_add(f, b.film, b.stride, radiance.data(), aov_obj.is_none() ? nullptr : aov.data(), b.count, rows);
        },
        py::arg("kind"), py::arg("radius"), py::arg("film"), py::arg("radiance"), py::arg("aov"), py::arg("width"),
        py::arg("y_begin"), py::arg("y_end"), py::arg("accum"), py::arg("stats") = py::none(),
        py::arg("aov_accum") = py::none(),
        "Splat samples into film rows y_begin..y_end (film/film.h); the sums are float64 buffers "
        "updated in place, samples taken in order");
}

}  // namespace rt::bind
