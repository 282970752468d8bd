// The _core module: one bind_<concept> a file (ext/bindings/), the test and benchmark
// probes in the submodule _core.testing. Numpy arrays in, numpy arrays out, the GIL
// released around every long call (mesh parsing, BVH builds, rendering).
#include "bindings/convert.h"

PYBIND11_MODULE(_core, m) {
    using namespace rt::bind;
    m.doc() = "rt's compiled core: Embree scene, analytic shapes, meshes, integrators";
    // Classes before the functions whose signatures name them.
    bind_scene(m);
    bind_materials(m);
    bind_lights(m);
    py::module_ testing =
        m.def_submodule("testing", "Probes of the core's building blocks, for tests and benchmarks only");
    bind_film(m, testing);
    bind_sampling(m, testing);
    bind_integrator_options(m);
    bind_recorder(m);
    bind_npr(m);
    bind_integrators(m, testing);
    bind_testing(testing);
    bind_lua_interrupt(m);
    bind_lua_store(m);
    bind_settings(m);
}
