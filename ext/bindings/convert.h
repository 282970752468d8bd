// What every binding file shares: the numpy array alias, conversions from Python values
// to the core's types, and the handles that more than one concept's bindings pass around.
#pragma once

#include <pybind11/native_enum.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <initializer_list>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "cameras/camera.h"
#include "integrators/batch.h"
#include "integrators/common.h"
#include "integrators/photon.h"
#include "integrators/settings.h"
#include "lights/environment_sampling.h"
#include "lights/light_sampler.h"
#include "sampling/camera_samples.h"
#include "scene.h"
#include "textures/texture.h"

namespace rt::bind {

namespace py = pybind11;

template <class T>
using Array = py::array_t<T, py::array::c_style | py::array::forcecast>;

Vec3 vec3(const std::vector<double>& v, const char* what);

// Rows of an (N, 3, 4) or (N, 4, 4) float64 array as affine maps.
std::vector<Affine> affines(const Array<double>& m);

// The same rows read in place, one Affine at a time (no copy of them all: a scene of 10^6
// shapes would hold its matrices once more while it is built).
struct AffineRows {
    Array<double> m;
    size_t n, rows;
    size_t size() const { return n; }
    Affine operator[](size_t i) const;
};
AffineRows affine_rows(const Array<double>& m);

// Optional matrices at shutter close, one per matrix at open (None: nothing moves).
std::vector<Affine> end_affines(py::object m, size_t n);
// Keyframed primitives' transforms at the steps after shutter open (scene/keyframe_steps.py):
// (rows (M,) int64, matrices (M, S, 3, 4)) or None. of(i): primitive i's S transforms, or null.
struct StepAffines {
    size_t count = 0;
    std::vector<Affine> all;
    std::vector<int64_t> first;  // per primitive: its first in all, or -1
    const Affine* of(size_t i) const { return first.empty() || first[i] < 0 ? nullptr : &all[(size_t)first[i]]; }
};
StepAffines step_affines(py::object steps, size_t n);

// Row i of an (N, 3) float64 array.
Vec3 row3(const Array<double>& a, size_t i);

// A view of an (H, W, 3) float32 lat-long image (the array must outlive it).
Environment environment_view(const Array<float>& env);

// The camera of the dict raytracer/scene/job.py builds.
Camera camera_from(py::dict c);

// (N, 2) film positions or (N, 5) film x, y, lens u, v, time.
SampleBatch sample_batch(const Array<float>& film);

// A writable C-contiguous array of `dtype` with `count` rows of `cols`, or a fresh one.
template <class T>
py::array_t<T> output_array(py::object given, size_t count, int cols, const char* what) {
    if (given.is_none()) return Array<T>({(py::ssize_t)count, (py::ssize_t)cols});
    auto a = py::array_t<T>::ensure(given);
    if (!a || a.ndim() != 2 || a.shape(0) != (py::ssize_t)count || a.shape(1) != cols ||
        !(a.flags() & py::array::c_style) || !a.writeable())
        throw py::value_error(std::string(what) + " must be a writable C-contiguous array of shape (N, " +
                              std::to_string(cols) + ")");
    return a;
}

// An environment image's importance sampling, built once a render (lights/environment_sampling.h).
struct EnvironmentSampling {
    Array<float> image;  // what the sampler was built from, kept alive with it
    std::shared_ptr<EnvironmentSampler> sampler = std::make_shared<EnvironmentSampler>();
};

// The caustic photon map of a render (integrators/photon.h), built once and shared by its batches.
struct CausticPhotons {
    std::shared_ptr<const CausticMap> map;
};

// _core.IntegratorOptions: the core's typed options (integrators/settings.h) and, beside
// them, what is built once a render and held as Python objects until an integrator reads them.
struct BoundOptions : IntegratorOptions {
    py::object environment = py::none();          // an (H, W, 3) float32 lat-long image, or None
    py::object environment_sampler = py::none();  // its EnvironmentSampling (path, photon), or None
    py::object caustics = py::none();             // CausticPhotons (photon), or None
};

// What an integrator keeps alive while it renders: the environment image its settings
// view and its importance sampling.
struct Held {
    Array<float> environment;
    std::shared_ptr<EnvironmentSampler> environment_sampler;
};

// The settings of integrator `kind` from `options` (integrator_settings, integrators/settings.h).
IntegratorSettings settings_of(IntegratorKind kind, const BoundOptions& options, const Scene& scene,
                               const Camera& camera, Held& held);

// A C++ enum as a Python enum.IntEnum named `name` of the given members (name, value).
template <class E>
void bind_enum(py::module_& m, const char* name, const char* doc,
               std::initializer_list<std::pair<const char*, E>> values) {
    py::native_enum<E> e(m, name, "enum.IntEnum", doc);
    for (const auto& [n, v] : values) e.value(n, v);
    e.finalize();
}

// One function a concept, each defining its classes and functions on the module (module.cpp).
void bind_scene(py::module_& m);
void bind_materials(py::module_& m);
void bind_lights(py::module_& m);
// Those with probes for tests also define them on `testing` (_core.testing).
void bind_integrator_options(py::module_& m);  // before the integrators, whose signatures name it
void bind_integrators(py::module_& m, py::module_& testing);
void bind_film(py::module_& m, py::module_& testing);
void bind_sampling(py::module_& m, py::module_& testing);
void bind_testing(py::module_& m);
void bind_lua_interrupt(py::module_& m);
void bind_lua_store(py::module_& m);
void bind_recorder(py::module_& m);  // rt explain's ray tree (integrators/recorder.h)
void bind_npr(py::module_& m);       // the outlines' primary hits (raytracer/npr/)
void bind_settings(py::module_& m);  // last: the schema names every enum

}  // namespace rt::bind
