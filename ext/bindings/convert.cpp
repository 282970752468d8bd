// The conversions of convert.h.
#include "bindings/convert.h"

namespace rt::bind {

Vec3 vec3(const std::vector<double>& v, const char* what) {
    if (v.size() != 3) throw py::value_error(std::string(what) + " needs 3 components");
    return {v[0], v[1], v[2]};
}

Affine AffineRows::operator[](size_t i) const {
    Affine out;
    const double* p = m.data() + i * rows * 4;
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 4; ++b) out.m[a][b] = p[a * 4 + b];
    return out;
}

// Rows of an (N, 3, 4) or (N, 4, 4) float64 array as affine maps, each checked.
AffineRows affine_rows(const Array<double>& m) {
    if (m.ndim() != 3 || (m.shape(1) != 3 && m.shape(1) != 4) || m.shape(2) != 4)
        throw py::value_error("matrices must have shape (N, 3, 4) or (N, 4, 4)");
    AffineRows out{m, (size_t)m.shape(0), (size_t)m.shape(1)};
    for (size_t i = 0; i < out.n; ++i)
        if (!(std::fabs(out[i].determinant()) > 0))
            throw py::value_error("matrix " + std::to_string(i) + " is singular (a scale of 0?)");
    return out;
}

std::vector<Affine> affines(const Array<double>& m) {
    AffineRows rows = affine_rows(m);
    std::vector<Affine> out(rows.size());
    for (size_t i = 0; i < rows.size(); ++i) out[i] = rows[i];
    return out;
}

// Optional matrices at shutter close, one per matrix at open (None: nothing moves).
std::vector<Affine> end_affines(py::object m, size_t n) {
    if (m.is_none()) return {};
    auto out = affines(py::cast<Array<double>>(m));
    if (out.size() != n) throw py::value_error("end_matrices and matrices differ in length");
    return out;
}

StepAffines step_affines(py::object steps, size_t n) {
    StepAffines out;
    if (steps.is_none()) return out;
    auto t = py::cast<py::tuple>(steps);
    if (t.size() != 2) throw py::value_error("steps must be (rows, matrices)");
    auto rows = py::cast<Array<int64_t>>(t[0]);
    auto m = py::cast<Array<double>>(t[1]);
    if (m.ndim() != 4 || m.shape(0) != rows.size() || m.shape(1) < 1 || m.shape(1) > 127 || m.shape(2) != 3 ||
        m.shape(3) != 4)
        throw py::value_error("steps' matrices must have shape (M, S, 3, 4), S from 1 to 127, one a row");
    out.count = (size_t)m.shape(1);
    out.first.assign(n, -1);
    out.all.resize((size_t)rows.size() * out.count);
    for (py::ssize_t r = 0; r < rows.size(); ++r) {
        int64_t i = rows.data()[r];
        if (i < 0 || (size_t)i >= n) throw py::value_error("steps' row out of range");
        out.first[(size_t)i] = (int64_t)(r * out.count);
        for (size_t k = 0; k < out.count; ++k) {
            const double* p = m.data() + (r * out.count + k) * 12;
            Affine& a = out.all[r * out.count + k];
            for (int u = 0; u < 3; ++u)
                for (int v = 0; v < 4; ++v) a.m[u][v] = p[u * 4 + v];
            if (!(std::fabs(a.determinant()) > 0)) throw py::value_error("a steps' matrix is singular");
        }
    }
    return out;
}

Vec3 row3(const Array<double>& a, size_t i) {
    const double* p = a.data() + 3 * i;
    return {p[0], p[1], p[2]};
}

Environment environment_view(const Array<float>& env) {
    if (env.ndim() != 3 || env.shape(2) != 3 || env.shape(0) < 1 || env.shape(1) < 1)
        throw py::value_error("environment must have shape (H, W, 3)");
    return {env.data(), (int)env.shape(1), (int)env.shape(0)};
}

Camera camera_from(py::dict c) {
    Camera cam = Camera::look(vec3(c["eye"].cast<std::vector<double>>(), "eye"),
                              vec3(c["view"].cast<std::vector<double>>(), "view"),
                              vec3(c["up"].cast<std::vector<double>>(), "up"), c["fovy"].cast<double>(),
                              c["width"].cast<int>(), c["height"].cast<int>());
    // The lens fields (raytracer/scene/job.py); a dict without them is the classic pinhole.
    if (c.contains("lens")) {
        int t = c["lens"].cast<int>();
        if (t < (int)LensType::Pinhole || t > (int)LensType::Panorama)
            throw py::value_error("unknown lens type " + std::to_string(t));
        cam.type = (LensType)t;
    }
    if (c.contains("aperture")) cam.lens_radius = 0.5 * c["aperture"].cast<double>();
    if (c.contains("focal_distance")) cam.focal_distance = c["focal_distance"].cast<double>();
    if (c.contains("fov")) cam.half_fov = 0.5 * c["fov"].cast<double>() * M_PI / 180.0;
    // A moving camera (gr.camera_path): rows of eye, view, up at evenly spaced shutter times.
    if (c.contains("path") && !c["path"].is_none()) {
        for (const auto& row : c["path"].cast<std::vector<std::vector<double>>>()) {
            if (row.size() != 9) throw py::value_error("a camera path step is eye, view, up: 9 numbers");
            const CameraModel m =
                Camera::look({row[0], row[1], row[2]}, {row[3], row[4], row[5]}, {row[6], row[7], row[8]}, 90, 1, 1);
            cam.path.push_back({m.eye, m.forward, m.right, m.up});
        }
        if (cam.path.size() == 1) throw py::value_error("a camera path has at least two steps");
    }
    return cam;
}

SampleBatch sample_batch(const Array<float>& film) {
    if (film.ndim() != 2 || (film.shape(1) != 2 && film.shape(1) != 5))
        throw py::value_error("film samples must have shape (N, 2) or (N, 5)");
    SampleBatch b;
    b.film = film.data();
    b.stride = (int)film.shape(1);
    b.count = (size_t)film.shape(0);
    return b;
}

}  // namespace rt::bind
