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
