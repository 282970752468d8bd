// The film: _core.Film holds a render's float64 sums (film/film.h), which Python reads
// through numpy views; _core.testing.film_add splats into sums the caller holds.
#include "bindings/convert.h"

#include "film/film.h"

#include <memory>

namespace rt::bind {

namespace {

void check_filter(int kind, double radius) {
    if (kind < 0 || kind >= kFilterKinds) throw py::value_error("unknown filter kind");
    if (!(radius > 0) || radius > kMaxFilterRadius)
        throw py::value_error("filter radius must be in (0, " + std::to_string(kMaxFilterRadius) + "]");
}

// Film sums as a (rows, width, channels) numpy view that keeps the film alive; None when
// the film does not keep them.
py::object view(py::handle owner, std::vector<double>& v, const Film& f, int channels) {
    if (v.empty()) return py::none();
    return py::array_t<double>({(py::ssize_t)(f.y_end - f.y_begin), (py::ssize_t)f.width, (py::ssize_t)channels},
                               v.data(), owner);
}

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

void bind_film(py::module_& m, py::module_& testing) {
    py::native_enum<FilterKind> kinds(m, "FilterKind", "enum.IntEnum", "The reconstruction filters (film/filter.h)");
    py::dict radii;
    for (const FilterInfo& f : kFilters) {
        kinds.value(f.name, f.kind);
        radii[f.name] = f.default_radius;
    }
    kinds.finalize();
    m.attr("filter_radius") = radii;  // each filter's default radius in pixels
    m.attr("MAX_FILTER_RADIUS") = kMaxFilterRadius;

    py::class_<Film, std::shared_ptr<Film>>(
        m, "Film",
        "A render's film held by the core (film/film.h): float64 sums of image rows y_begin..y_end, "
        "splatted into by Integrator.render; numpy views of them, live and at the last snapshot()")
        .def(py::init(
                 [](int width, int y_begin, int y_end, int kind, double radius, bool stats, bool aovs, bool beauty) {
                     check_filter(kind, radius);
                     if (width < 1 || y_end <= y_begin || y_begin < 0) throw py::value_error("empty film rows");
                     return std::make_shared<Film>(width, y_begin, y_end, Filter::make((FilterKind)kind, radius), stats,
                                                   aovs, beauty);
                 }),
             py::arg("width"), py::arg("y_begin"), py::arg("y_end"), py::arg("filter_kind"), py::arg("filter_radius"),
             py::arg("stats") = true, py::arg("aovs") = false, py::arg("beauty") = false)
        .def_readonly("width", &Film::width)
        .def_readonly("y_begin", &Film::y_begin)
        .def_readonly("y_end", &Film::y_end)
        .def_property_readonly(
            "accum",
            [](py::object self) {
                Film& f = self.cast<Film&>();
                return view(self, f.accum, f, 4);
            },
            "(rows, width, 4): sum w R, w G, w B, sum w")
        .def_property_readonly(
            "stats",
            [](py::object self) {
                Film& f = self.cast<Film&>();
                return view(self, f.stats, f, 3);
            },
            "(rows, width, 3): n, sum Y, sum Y^2 of each pixel's own samples, or None")
        .def_property_readonly(
            "aov",
            [](py::object self) {
                Film& f = self.cast<Film&>();
                return view(self, f.aov, f, 8);
            },
            "(rows, width, 8): albedo, normal, depth sums and hit count of the primary hits, or None")
        .def_property_readonly(
            "beauty",
            [](py::object self) {
                Film& f = self.cast<Film&>();
                return view(self, f.beauty, f, 4);
            },
            "(rows, width, 4): sum R, G, B and count of each pixel's own samples (a box-filtered beauty), or None")
        .def_property_readonly("snapshot_beauty",
                               [](py::object self) {
                                   Film& f = self.cast<Film&>();
                                   return view(self, f.snap_beauty, f, 4);
                               })
        .def_property_readonly("snapshot_accum",
                               [](py::object self) {
                                   Film& f = self.cast<Film&>();
                                   return view(self, f.snap_accum, f, 4);
                               })
        .def_property_readonly("snapshot_stats",
                               [](py::object self) {
                                   Film& f = self.cast<Film&>();
                                   return view(self, f.snap_stats, f, 3);
                               })
        .def_property_readonly("snapshot_aov",
                               [](py::object self) {
                                   Film& f = self.cast<Film&>();
                                   return view(self, f.snap_aov, f, 8);
                               })
        .def_property_readonly("snapshot_splat",
                               [](py::object self) {
                                   Film& f = self.cast<Film&>();
                                   return view(self, f.snap_light_splat, f, 3);
                               })
        .def_readonly("snapshot_light_paths", &Film::snap_light_paths,
                      "light subpaths traced by the snapshot's samples (BDPT): its splats are divided by it")
        .def("snapshot", &Film::snapshot, "Keep the sums as they are now (the end of a pass)");

    testing.def(
        "film_add",
        [](int kind, double radius, const Array<float>& film, const Array<float>& radiance, py::object aov_obj,
           int width, int y_begin, int y_end, py::object accum, py::object stats, py::object aov_accum) {
            check_filter(kind, radius);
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
