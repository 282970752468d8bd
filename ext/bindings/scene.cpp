// The scene and its shapes: meshes, analytic shapes, CSG solids, motion, and the ray
// queries the tests use to look at surfaces.
#include "bindings/convert.h"
#include "shapes/subdivision.h"

namespace rt::bind {

namespace {

PyObject* g_obj_error = nullptr;

// A flat vector of 3-tuples as an (N, 3) array (a copy).
template <class T>
Array<T> rows_of_3(const std::vector<T>& v) {
    Array<T> a({(py::ssize_t)(v.size() / 3), (py::ssize_t)3});
    std::copy(v.begin(), v.begin() + 3 * (v.size() / 3), a.mutable_data());
    return a;
}

// Rays (directions normalised, unbounded, time 0) from the (N, 3) arrays of the query bindings.
std::vector<Ray> rays_from(const Array<double>& origins, const Array<double>& directions) {
    if (origins.ndim() != 2 || origins.shape(1) != 3 || directions.ndim() != 2 || directions.shape(1) != 3 ||
        origins.shape(0) != directions.shape(0))
        throw py::value_error("origins and directions must both have shape (N, 3)");
    size_t n = (size_t)origins.shape(0);
    std::vector<Ray> rays(n);
    for (size_t i = 0; i < n; ++i) {
        const double* o = origins.data() + 3 * i;
        const double* d = directions.data() + 3 * i;
        rays[i] = {{o[0], o[1], o[2]}, normalize(Vec3(d[0], d[1], d[2])), INFINITY};
    }
    return rays;
}

SubdivisionScheme subdivision_scheme(const std::string& name) {
    for (const SubdivisionSchemeInfo& info : subdivision_schemes())
        if (name == info.name) return info.scheme;
    throw py::value_error("unknown subdivision scheme '" + name + "'");
}

}  // namespace

void bind_scene(py::module_& m) {
    // The kinds and what each is, from the registry (shapes/registry.h).
    py::native_enum<ShapeKind> kinds(m, "ShapeKind", "enum.IntEnum",
                                     "Every kind of primitive (shapes/registry.h): mesh, the analytic shapes, csg");
    for (const ShapeInfo& info : shape_registry()) kinds.value(info.name, info.kind);
    kinds.finalize();
    bind_enum<CsgOp>(m, "CsgOp", "A CSG node's operation (csg/csg.h)",
                     {{"leaf", CsgOp::Leaf},
                      {"union", CsgOp::Union},
                      {"intersection", CsgOp::Intersection},
                      {"difference", CsgOp::Difference}});
    py::class_<ShapeInfo>(m, "ShapeInfo", "What a kind of primitive is (shapes/shape.h)")
        .def_readonly("name", &ShapeInfo::name)
        .def_readonly("kind", &ShapeInfo::kind)
        .def_property_readonly(
            "params",
            [](const ShapeInfo& s) {
                py::tuple names(s.param_count);
                for (int i = 0; i < s.param_count; ++i) names[i] = s.params[i];
                return names;
            },
            "names of the numbers each primitive carries (a row of add_shapes' params, in this order)")
        .def_readonly("solid", &ShapeInfo::solid, "bounds a volume: a CSG operand")
        .def_readonly("area_light", &ShapeInfo::area_light, "sampled as a light when emissive")
        .def_readonly("analytic", &ShapeInfo::analytic, "solved by the core's own test (Scene.add_shapes)")
        .def_readonly("flat", &ShapeInfo::flat, "a surface with no inside (disc, rectangle)")
        .def_readonly("tail", &ShapeInfo::tail, "the variable run after params (a blob's balls), or None")
        .def_readonly("tail_fields", &ShapeInfo::tail_fields, "numbers an entry of the tail")
        .def("__repr__", [](const ShapeInfo& s) { return std::string("<ShapeInfo ") + s.name + ">"; });
    py::dict shapes;
    for (const ShapeInfo& info : shape_registry()) shapes[info.name] = info;
    m.attr("shapes") = shapes;

    g_obj_error = PyErr_NewException("raytracer._core.ObjError", PyExc_ValueError, nullptr);
    m.attr("ObjError") = py::handle(g_obj_error);
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const ObjError& e) {
            py::tuple args = py::make_tuple(e.path, e.line, std::string(e.what()));
            PyErr_SetObject(g_obj_error, args.ptr());
        }
    });

    py::dict schemes;
    for (const SubdivisionSchemeInfo& info : subdivision_schemes()) schemes[info.name] = info.doc;
    m.attr("subdivision_schemes") = schemes;
    m.attr("subdivision_levels") = py::make_tuple(kMinSubdivisionLevel, kMaxSubdivisionLevel);

    py::class_<MeshShape, std::shared_ptr<MeshShape>>(m, "Mesh", "A triangle mesh with its own BVH")
        .def_static(
            "load",
            [](const std::string& path, bool polygons) {
                py::gil_scoped_release nogil;
                return std::make_shared<MeshShape>(load_obj(path, polygons));
            },
            py::arg("path"), py::arg("polygons") = false,
            "Parse a Wavefront OBJ file; raises ObjError(path, line, message). polygons: keep the faces as "
            "polygons too (for subdivided)")
        .def_static(
            "parse",
            [](const std::string& text, const std::string& name, bool polygons) {
                return std::make_shared<MeshShape>(parse_obj(text, name, polygons));
            },
            py::arg("text"), py::arg("name") = "<text>", py::arg("polygons") = false, "Parse OBJ text held in memory")
        .def_static(
            "from_arrays",
            [](const Array<double>& positions, const Array<int64_t>& triangles, const std::string& name) {
                if (positions.ndim() != 2 || positions.shape(1) != 3 || triangles.ndim() != 2 ||
                    triangles.shape(1) != 3)
                    throw py::value_error("positions and triangles must have shape (N, 3) and (T, 3)");
                return std::make_shared<MeshShape>(mesh_from_arrays(
                    positions.data(), (size_t)positions.shape(0), triangles.data(), (size_t)triangles.shape(0), name));
            },
            py::arg("positions"), py::arg("triangles"), py::arg("name") = "<arrays>",
            "A flat-shaded mesh from (N, 3) positions and (T, 3) 0-based vertex indices")
        .def_property_readonly("path", [](const MeshShape& m) { return m.mesh().path; })
        .def_property_readonly("vertex_count", [](const MeshShape& m) { return m.mesh().vertex_count(); })
        .def_property_readonly("triangle_count", [](const MeshShape& m) { return m.mesh().triangle_count(); })
        .def_property_readonly("has_normals", [](const MeshShape& m) { return m.mesh().has_normals(); })
        .def_property_readonly("bounds",
                               [](const MeshShape& m) {
                                   const Bounds3& b = m.mesh().bounds;
                                   return py::make_tuple(py::make_tuple(b.lo.x, b.lo.y, b.lo.z),
                                                         py::make_tuple(b.hi.x, b.hi.y, b.hi.z));
                               })
        .def("positions",
             [](const MeshShape& m) {
                 size_t n = m.mesh().vertex_count();
                 Array<float> a({(py::ssize_t)n, (py::ssize_t)3});
                 std::copy(m.mesh().positions.begin(), m.mesh().positions.begin() + 3 * n, a.mutable_data());
                 return a;
             })
        .def("triangles",
             [](const MeshShape& m) {
                 size_t n = m.mesh().triangle_count();
                 Array<uint32_t> a({(py::ssize_t)n, (py::ssize_t)3});
                 std::copy(m.mesh().triangles.begin(), m.mesh().triangles.end(), a.mutable_data());
                 return a;
             })
        .def(
            "with_smooth_normals",
            [](const MeshShape& m) {
                Mesh copy = m.mesh();
                {
                    py::gil_scoped_release nogil;
                    generate_smooth_normals(copy);
                }
                return std::make_shared<MeshShape>(std::move(copy));
            },
            "A copy whose faces without vn get angle-weighted vertex normals")
        .def_property_readonly(
            "polygon_count", [](const MeshShape& m) { return m.mesh().polygon_sizes.size(); },
            "faces as the file gave them (0 unless parsed with polygons)")
        .def(
            "subdivided_triangle_count",
            [](const MeshShape& m, const std::string& scheme, int level) {
                return subdivided_triangle_count(m.mesh(), subdivision_scheme(scheme), level);
            },
            py::arg("scheme"), py::arg("level"), "Triangles subdivided(scheme, level) would make")
        .def(
            "subdivided",
            [](const MeshShape& m, const std::string& scheme, int level) {
                SubdivisionScheme s = subdivision_scheme(scheme);
                py::gil_scoped_release nogil;
                return std::make_shared<MeshShape>(subdivide(m.mesh(), s, level));
            },
            py::arg("scheme"), py::arg("level"),
            "The limit surface of this mesh (parsed with polygons) refined `level` times (shapes/subdivision.h); "
            "raises ObjError for a mesh it cannot subdivide")
        .def(
            "normals", [](const MeshShape& m) { return rows_of_3(m.mesh().normals); },
            "(K, 3) float32: the vn of the file and any generated ones, in the order the triangles first use them")
        .def(
            "normal_index", [](const MeshShape& m) { return rows_of_3(m.mesh().normal_index); },
            "(T, 3) uint32 normal of each triangle corner (0xffffffff: none); empty when no face has one")
        .def(
            "build",
            [](MeshShape& m) {
                py::gil_scoped_release nogil;
                m.bvh();
            },
            "Build the mesh's BVH now (otherwise on first use)");

    py::class_<Scene>(m, "Scene", "Flattened scene: every primitive in one Embree BVH")
        .def(py::init<>())
        .def(
            "add_shapes",
            [](Scene& s, const Array<int32_t>& kinds, const Array<double>& matrices, const Array<int32_t>& mats,
               py::object params_obj, py::object end_matrices, py::object start_obj, py::object steps_obj) {
                auto xf = affine_rows(matrices);
                auto xf_end = end_affines(end_matrices, xf.size());
                auto steps = step_affines(steps_obj, xf.size());
                if ((size_t)kinds.size() != xf.size() || (size_t)mats.size() != xf.size())
                    throw py::value_error("kinds, matrices and materials differ in length");
                // Either rows, (N, P), or one flat run with each primitive's start in it
                // (param_start): shapes with a variable tail (a blob's balls) and primitives
                // that share their params (instances) need no padding then.
                Array<double> params;
                Array<int64_t> start;
                size_t width = 0, total = 0;
                if (!params_obj.is_none()) {
                    params = py::cast<Array<double>>(params_obj);
                    total = (size_t)params.size();
                    if (!start_obj.is_none()) {
                        start = py::cast<Array<int64_t>>(start_obj);
                        if (params.ndim() != 1 || (size_t)start.size() != xf.size())
                            throw py::value_error("with param_start, params is flat and param_start has one per shape");
                    } else {
                        if (params.ndim() != 2 || (size_t)params.shape(0) != xf.size())
                            throw py::value_error("params must have shape (N, P)");
                        width = (size_t)params.shape(1);
                    }
                }
                s.reserve_analytic(xf.size());
                for (size_t i = 0; i < xf.size(); ++i) {
                    int k = kinds.data()[i];
                    const ShapeInfo* info = shape_info(k);
                    if (!info || !info->analytic) throw py::value_error("unknown shape kind " + std::to_string(k));
                    const double* q = nullptr;
                    size_t room = 0;  // doubles readable at q
                    if (start.size()) {
                        int64_t at = start.data()[i];
                        if (at < 0 || (size_t)at > total) throw py::value_error("param_start out of range");
                        q = params.data() + at;
                        room = total - (size_t)at;
                    } else if (width) {
                        q = params.data() + i * width;
                        room = width;
                    }
                    bool fits = (size_t)info->param_count <= room &&
                                (info->param_count == 0 || (size_t)shape_params_length((ShapeKind)k, q) <= room);
                    if (!fits)
                        throw py::value_error(std::string(info->name) + " needs " + std::to_string(info->param_count) +
                                              (info->tail ? std::string(" params and its ") + info->tail : " params") +
                                              " a row");
                    if (const Affine* st = steps.of(i))
                        s.add_analytic((ShapeKind)k, xf[i], mats.data()[i], info->param_count ? q : nullptr, st,
                                       steps.count);
                    else
                        s.add_analytic((ShapeKind)k, xf[i], mats.data()[i], info->param_count ? q : nullptr,
                                       xf_end.empty() ? nullptr : &xf_end[i]);
                }
            },
            py::arg("kinds"), py::arg("matrices"), py::arg("materials"), py::arg("params") = py::none(),
            py::arg("end_matrices") = py::none(), py::arg("param_start") = py::none(), py::arg("steps") = py::none(),
            "Analytic shapes (kinds: ShapeKind values); params (N, P) float64 carries each kind's "
            "_core.shapes[name].params in that order (zeros after them), or a flat float64 run with param_start "
            "(N,) int64 each shape's first number in it (then a kind's tail follows its params); end_matrices, if "
            "given, are the world "
            "matrices at "
            "shutter close (motion blur; a row equal to its matrix is static); steps, if given, (rows (M,) int64, "
            "(M, S, 3, 4)): those rows' matrices at S evenly spaced steps after open, the last at close (keyframes)")
        .def(
            "add_csg",
            [](Scene& s, const Array<int32_t>& nodes, int root, const Array<int32_t>& leaf_kinds,
               const Array<double>& leaf_matrices, const Array<int32_t>& leaf_materials,
               const Array<double>& leaf_params, py::list leaf_meshes, const Array<double>& matrices,
               py::object end_matrices, py::object steps_obj) {
                auto tree = std::make_unique<CsgTree>();
                if (nodes.ndim() != 2 || nodes.shape(1) != 3) throw py::value_error("nodes must have shape (K, 3)");
                for (py::ssize_t i = 0; i < nodes.shape(0); ++i) {
                    const int32_t* r = nodes.data() + 3 * i;
                    tree->nodes.push_back({r[0], r[1], r[2]});
                }
                tree->root = root;
                auto lx = affines(leaf_matrices);
                size_t nl = lx.size();
                if ((size_t)leaf_kinds.size() != nl || (size_t)leaf_materials.size() != nl ||
                    (size_t)py::len(leaf_meshes) != nl || leaf_params.ndim() != 2 || (size_t)leaf_params.shape(0) != nl)
                    throw py::value_error("leaf arrays differ in length");
                size_t width = (size_t)leaf_params.shape(1);
                for (size_t i = 0; i < nl; ++i) {
                    CsgLeaf leaf;
                    int k = leaf_kinds.data()[i];
                    const ShapeInfo* info = shape_info(k);
                    if (!info || !(info->analytic || info->kind == ShapeKind::Mesh))
                        throw py::value_error("unknown leaf kind " + std::to_string(k));
                    if (info->kind == ShapeKind::Mesh) {
                        leaf.mesh = leaf_meshes[i].cast<std::shared_ptr<MeshShape>>();
                    } else {
                        leaf.kind = (ShapeKind)k;
                        leaf.params.assign(leaf_params.data() + i * width, leaf_params.data() + (i + 1) * width);
                    }
                    leaf.material = leaf_materials.data()[i];
                    leaf.csg_from_leaf = lx[i];
                    tree->leaves.push_back(std::move(leaf));
                }
                auto xf = affines(matrices);
                auto xf_end = end_affines(end_matrices, xf.size());
                auto steps = step_affines(steps_obj, xf.size());
                uint32_t id;
                {
                    py::gil_scoped_release nogil;  // builds the leaves' mesh BVHs
                    id = s.add_csg(std::move(tree));
                }
                for (size_t i = 0; i < xf.size(); ++i) {
                    if (const Affine* st = steps.of(i))
                        s.add_csg_instance(id, xf[i], st, steps.count);
                    else
                        s.add_csg_instance(id, xf[i], xf_end.empty() ? nullptr : &xf_end[i]);
                }
            },
            py::arg("nodes"), py::arg("root"), py::arg("leaf_kinds"), py::arg("leaf_matrices"),
            py::arg("leaf_materials"), py::arg("leaf_params"), py::arg("leaf_meshes"), py::arg("matrices"),
            py::arg("end_matrices") = py::none(), py::arg("steps") = py::none(),
            "One CSG solid placed at each of `matrices`. nodes rows are (op, a, b), op a CsgOp: a leaf "
            "(a = leaf index), or the union, intersection or difference of nodes a and b. Leaf kind ShapeKind.mesh is "
            "a mesh (from "
            "leaf_meshes); leaf_matrices take each leaf into the solid's frame")
        .def(
            "add_mesh_instances",
            [](Scene& s, std::shared_ptr<MeshShape> mesh, const Array<double>& matrices, const Array<int32_t>& mats,
               py::object end_matrices, py::object steps_obj) {
                auto xf = affines(matrices);
                auto xf_end = end_affines(end_matrices, xf.size());
                auto steps = step_affines(steps_obj, xf.size());
                if ((size_t)mats.size() != xf.size()) throw py::value_error("matrices and materials differ in length");
                for (size_t i = 0; i < xf.size(); ++i) {
                    if (const Affine* st = steps.of(i))
                        s.add_mesh_instance(mesh, xf[i], mats.data()[i], st, steps.count);
                    else
                        s.add_mesh_instance(mesh, xf[i], mats.data()[i], xf_end.empty() ? nullptr : &xf_end[i]);
                }
            },
            py::arg("mesh"), py::arg("matrices"), py::arg("materials"), py::arg("end_matrices") = py::none(),
            py::arg("steps") = py::none(),
            "Instances of a mesh; end_matrices and steps as in add_shapes (motion-blurred Embree instances)")
        .def(
            "commit",
            [](Scene& s) {
                py::gil_scoped_release nogil;
                s.commit();
            },
            "Build the BVH over everything added")
        .def_property_readonly("analytic_count", &Scene::analytic_count)
        .def_property_readonly("instance_count", &Scene::instance_count)
        .def_property_readonly("moving_count", &Scene::moving_count)
        .def(
            "intersect",
            [](Scene& s, const Array<double>& origins, const Array<double>& directions) {
                std::vector<Ray> rays = rays_from(origins, directions);
                size_t n = rays.size();
                std::vector<Hit> hits(n);
                Array<double> t({(py::ssize_t)n}), normal({(py::ssize_t)n, (py::ssize_t)3});
                Array<int32_t> material({(py::ssize_t)n});
                {
                    py::gil_scoped_release nogil;
                    intersect_stream(s.handle(), rays.data(), n, hits.data(), false);
                }
                for (size_t i = 0; i < n; ++i) {
                    double* nrm = normal.mutable_data() + 3 * i;
                    if (!hits[i].hit()) {
                        t.mutable_data()[i] = INFINITY;
                        nrm[0] = nrm[1] = nrm[2] = 0;
                        material.mutable_data()[i] = -1;
                        continue;
                    }
                    SurfaceHit sh = s.surface(rays[i], hits[i]);
                    t.mutable_data()[i] = hits[i].t;
                    nrm[0] = sh.ng.x;
                    nrm[1] = sh.ng.y;
                    nrm[2] = sh.ng.z;
                    material.mutable_data()[i] = sh.material;
                }
                return py::make_tuple(t, normal, material);
            },
            py::arg("origins"), py::arg("directions"),
            "Closest hits along rays (directions are normalised): t, geometric normal facing the ray, "
            "material index; t = inf and material -1 where nothing is hit")
        .def(
            "surface_info",
            [](Scene& s, const Array<double>& origins, const Array<double>& directions, py::object time) {
                std::vector<Ray> rays = rays_from(origins, directions);
                size_t n = rays.size();
                // One time for every ray, or one each: the shutter fraction in [0, 1].
                Array<float> times = py::cast<Array<float>>(time);
                if (times.ndim() > 1 || (times.ndim() == 1 && (size_t)times.size() != n))
                    throw py::value_error("time must be a number or have shape (N,)");
                for (size_t i = 0; i < n; ++i) {
                    float tm = times.data()[times.ndim() == 1 ? i : 0];
                    if (!(tm >= 0 && tm <= 1)) throw py::value_error("time must be within [0, 1]");
                    rays[i].time = tm;
                }
                std::vector<Hit> hits(n);
                {
                    py::gil_scoped_release nogil;
                    s.commit();
                    intersect_stream(s.handle(), rays.data(), n, hits.data(), false);
                }
                auto vecs = [n]() { return Array<double>({(py::ssize_t)n, (py::ssize_t)3}); };
                Array<double> t({(py::ssize_t)n}), uv({(py::ssize_t)n, (py::ssize_t)2});
                Array<double> p = vecs(), ng = vecs(), ns = vecs(), dpdu = vecs(), dpdv = vecs(), pobj = vecs();
                Array<int32_t> material({(py::ssize_t)n});
                Array<bool> front({(py::ssize_t)n});
                auto put = [](Array<double>& a, size_t i, const Vec3& v) {
                    double* q = a.mutable_data() + 3 * i;
                    q[0] = v.x;
                    q[1] = v.y;
                    q[2] = v.z;
                };
                for (size_t i = 0; i < n; ++i) {
                    SurfaceHit sh;
                    bool hit = hits[i].hit();
                    if (hit)
                        sh = s.surface(rays[i], hits[i]);
                    else
                        sh.p = sh.ng = sh.ns = sh.p_obj = Vec3(NAN, NAN, NAN), sh.material = -1, sh.u = sh.v = NAN;
                    t.mutable_data()[i] = hit ? hits[i].t : INFINITY;
                    put(p, i, sh.p);
                    put(ng, i, sh.ng);
                    put(ns, i, sh.ns);
                    put(dpdu, i, sh.dpdu);
                    put(dpdv, i, sh.dpdv);
                    put(pobj, i, sh.p_obj);
                    uv.mutable_data()[2 * i] = sh.u;
                    uv.mutable_data()[2 * i + 1] = sh.v;
                    material.mutable_data()[i] = sh.material;
                    front.mutable_data()[i] = hit && sh.front;
                }
                py::dict d;
                d["t"] = t;
                d["p"] = p;
                d["ng"] = ng;
                d["ns"] = ns;
                d["uv"] = uv;
                d["dpdu"] = dpdu;
                d["dpdv"] = dpdv;
                d["p_obj"] = pobj;
                d["material"] = material;
                d["front"] = front;
                return d;
            },
            py::arg("origins"), py::arg("directions"), py::arg("time") = 0.0,
            "Everything shading sees at the closest hit along each ray at shutter fraction `time` (a number "
            "or one a ray, in [0, 1]), as a dict of arrays: t, p, "
            "ng (facing the ray), ns, uv, dpdu, dpdv, p_obj, material, front (arrived from outside); "
            "t = inf, material -1 and NaNs where nothing is hit");
}

}  // namespace rt::bind
