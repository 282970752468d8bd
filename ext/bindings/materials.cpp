// Materials, textures and media, set on a Scene: _core.Material and _core.Texture are the
// core's own structs (shading/material.h, textures/texture.h), their fields named once here;
// density grids, and the OpenVDB files they may come from (_core.read_vdb, write_vdb).
#include <algorithm>
#include <cmath>

#include "bindings/records.h"
#include "media/vdb_file.h"
#include "shading/glossy.h"

namespace rt::bind {

namespace {

// A density grid (media/grid.h) from a float32 array (nz, ny, nx), its majorants made.
std::shared_ptr<const DensityGrid> density_grid(py::handle h) {
    auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(h);
    if (!a || a.ndim() != 3 || a.size() == 0) throw py::value_error("a density grid must be a 3D array (nz, ny, nx)");
    auto g = std::make_shared<DensityGrid>();
    g->nz = (int)a.shape(0), g->ny = (int)a.shape(1), g->nx = (int)a.shape(2);
    g->values.assign(a.data(), a.data() + a.size());
    for (float v : g->values)
        if (!(v >= 0) || !std::isfinite(v)) throw py::value_error("a density grid's values must be finite and >= 0");
    g->prepare();
    return g;
}

// OpenVDB files (media/vdb_file.h): _core.read_vdb, which raytracer/scene/grids.py calls for a
// .vdb density or volume, and _core.write_vdb, for scripts (scenes/grids/) and tests.
py::dict vdb_read(const std::string& path, const std::string& grid, int64_t max_values) {
    py::object values = py::none();
    VdbGridInfo info;
    try {
        py::gil_scoped_release release;
        info = read_vdb(path, grid, max_values, [&](const VdbGridInfo& i) -> void* {
            py::gil_scoped_acquire acquire;
            const std::vector<py::ssize_t> shape{i.nz, i.ny, i.nx};
            if (i.is_double) {
                py::array_t<double> a(shape);
                values = a;
                return a.mutable_data();
            }
            py::array_t<float> a(shape);
            values = a;
            return a.mutable_data();
        });
    } catch (const VdbError& e) {
        throw py::value_error(e.what());
    }
    py::array_t<double> m({4, 4});
    std::copy(info.index_to_world.begin(), info.index_to_world.end(), m.mutable_data());
    py::dict d;
    d["values"] = values;
    d["name"] = info.name;
    d["type"] = info.is_double ? "double" : "float";
    d["first"] = py::make_tuple(info.first[0], info.first[1], info.first[2]);
    d["voxel_size"] = py::make_tuple(info.voxel_size[0], info.voxel_size[1], info.voxel_size[2]);
    d["index_to_world"] = m;
    d["background"] = info.background;
    return d;
}

// One grid of write_vdb's list: (name, values) or (name, values, background) or (name,
// values, background, inactive); its kind from the array's type and shape.
struct GridArg {
    VdbGridData data;
    py::array values;
    Array<uint8_t> inactive;
};

GridArg grid_arg(py::handle item) {
    auto t = py::reinterpret_borrow<py::sequence>(item);
    if (t.size() < 2 || t.size() > 4) throw py::value_error("a grid is (name, values[, background[, inactive]])");
    GridArg g;
    g.data.name = py::cast<std::string>(t[0]);
    py::array a = py::array::ensure(t[1]);
    if (!a) throw py::value_error("a grid's values must be an array");
    const bool vec = a.ndim() == 4 && a.shape(3) == 3 && a.dtype().is(py::dtype::of<float>());
    if (a.ndim() != 3 && !vec) throw py::value_error("a grid's values must have shape (nz, ny, nx) or (nz, ny, nx, 3)");
    if (vec)
        g.data.kind = "vec3s", g.values = Array<float>::ensure(a);
    else if (a.dtype().is(py::dtype::of<float>()))
        g.data.kind = "float", g.values = Array<float>::ensure(a);
    else if (a.dtype().is(py::dtype::of<double>()))
        g.data.kind = "double", g.values = Array<double>::ensure(a);
    else if (a.dtype().is(py::dtype::of<int32_t>()))
        g.data.kind = "int32", g.values = Array<int32_t>::ensure(a);
    else
        throw py::value_error("a grid's values must be float32, float64 or int32");
    g.data.nz = (int)a.shape(0), g.data.ny = (int)a.shape(1), g.data.nx = (int)a.shape(2);
    g.data.values = g.values.data();
    if (t.size() > 2) g.data.background = py::cast<double>(t[2]);
    if (t.size() > 3 && !t[3].is_none()) {
        g.inactive = Array<uint8_t>::ensure(t[3]);
        if (!g.inactive || g.inactive.ndim() != 3 || g.inactive.shape(0) != a.shape(0) ||
            g.inactive.shape(1) != a.shape(1) || g.inactive.shape(2) != a.shape(2))
            throw py::value_error("a grid's inactive mask must have its values' shape (nz, ny, nx)");
        g.data.inactive = g.inactive.data();
    }
    return g;
}

void vdb_write(const std::string& path, py::sequence grids, std::array<double, 3> voxel_size,
               std::array<int32_t, 3> first) {
    std::vector<GridArg> args;
    for (py::handle item : grids) args.push_back(grid_arg(item));
    std::vector<VdbGridData> data;
    for (const GridArg& g : args) data.push_back(g.data);
    try {
        py::gil_scoped_release release;
        write_vdb(path, data, voxel_size, first);
    } catch (const VdbError& e) {
        throw py::value_error(e.what());
    }
}

// In gr.material{}'s order (its error messages list them so), then what the node adds
// (set_texture, set_bump).
const Fields<Material>& material_fields() {
    static const Fields<Material> f = {
        {"kd", &Material::kd, "diffuse reflectance (multiplied by the texture, if any)"},
        {"ks", &Material::ks, "specular reflectance"},
        {"shininess", &Material::shininess, "Phong exponent"},
        {"reflect", &Material::reflect, "mirror reflectivity (gr.material's 4th argument)"},
        {"transmit", &Material::transmit, "weight of the smooth dielectric interface (Fresnel-split)"},
        {"ior", &Material::ior, "index of refraction of the solid's inside"},
        {"absorption", &Material::absorption, "Beer-Lambert coefficient inside the solid, per scene unit"},
        {"roughness", &Material::roughness, "> 0: glossy reflection and transmission (GGX, alpha = r^2)"},
        {"emission", &Material::emission, "radiance leaving the front side: an area light"},
        {"light_samples", &Material::light_samples, "shadow rays per lit point to each emitter of this material"},
        {"glossy_samples", &Material::glossy_samples, "glossy rays per first-bounce hit (deeper bounces: 1)"},
        {"texture", &Material::texture, "index into the scene's textures modulating kd, or -1"},
        {"bump", &Material::bump, "height map or normal map texture index, or -1"},
        {"bump_strength", &Material::bump_strength, "height map: bump height in scene units for texture value 1"},
        {"medium", &Material::medium, "index into the scene's media of the medium inside the solid, or -1"},
    };
    return f;
}

const Fields<Medium>& medium_fields() {
    static const Fields<Medium> f = {
        {"sigma_a", &Medium::sigma_a, "absorption coefficient per scene unit, linear RGB"},
        {"sigma_s", &Medium::sigma_s, "scattering coefficient per scene unit, linear RGB"},
        {"g", &Medium::g, "Henyey-Greenstein asymmetry in (-1, 1): > 0 scatters forward"},
    };
    return f;
}

const Fields<Texture>& texture_fields() {
    static const Fields<Texture> f = {
        {"scale", &Texture::scale, "applied before the lookup: uv * scale.xy, or p * scale for solid textures"},
        {"offset", &Texture::offset, "added after the scale"},
        {"a", &Texture::a, "procedural: the first colour"},
        {"b", &Texture::b, "procedural: the second colour"},
        {"octaves", &Texture::octaves, "noise octaves (turbulence)"},
        {"frequency", &Texture::frequency, "marble stripes / wood rings per unit"},
        {"turbulence", &Texture::turbulence, "how far noise displaces marble stripes and wood rings"},
        {"normal_map", &Texture::normal_map, "an image of tangent-space normals (for set_bump)"},
        {"world_space", &Texture::world_space, "solid textures: read at the world point, not the object's"},
    };
    return f;
}

// A texture's kind and mip levels, which are not plain fields.
bool set_texture_extra(Texture& t, const std::string& name, py::handle v) {
    if (name == "kind") {
        int k = v.cast<int>();
        if (k < (int)TextureKind::Image || k > (int)TextureKind::Wood)
            throw py::value_error("unknown texture kind " + std::to_string(k));
        t.kind = (TextureKind)k;
        return true;
    }
    if (name != "levels") return false;
    t.levels.clear();
    for (py::handle lv : v) {
        Array<float> a = lv.cast<Array<float>>();
        if (a.ndim() != 3 || a.shape(2) != 3 || a.shape(0) < 1 || a.shape(1) < 1)
            throw py::value_error("texture levels must have shape (H, W, 3)");
        MipLevel m;
        m.height = (int)a.shape(0);
        m.width = (int)a.shape(1);
        m.rgb.assign(a.data(), a.data() + a.size());
        t.levels.push_back(std::move(m));
    }
    return true;
}

}  // namespace

void bind_materials(py::module_& m) {
    bind_enum<TextureKind>(m, "TextureKind", "The textures (textures/texture.h)",
                           {{"image", TextureKind::Image},
                            {"checker", TextureKind::Checker},
                            {"noise", TextureKind::Noise},
                            {"marble", TextureKind::Marble},
                            {"wood", TextureKind::Wood}});
    m.attr("MAX_GLOSSY_SAMPLES") = kMaxGlossySamples;

    py::class_<Material> material(m, "Material", "A surface as the core shades it (shading/material.h)");
    def_fields(material, material_fields(), [](Material&, const std::string&, py::handle) { return false; });

    py::class_<Medium> medium(m, "Medium", "A homogeneous participating medium (media/medium.h)");
    def_fields(medium, medium_fields(), [](Medium&, const std::string&, py::handle) { return false; });

    py::class_<Texture> texture(m, "Texture", "A texture as the core reads it (textures/texture.h)");
    def_fields(texture, texture_fields(), set_texture_extra, {"kind", "levels"});
    texture.def_property(
        "kind", [](const Texture& t) { return t.kind; },
        [](Texture& t, py::handle v) { set_texture_extra(t, "kind", v); }, "a TextureKind");
    texture.def_property(
        "levels",
        [](const Texture& t) {
            py::list out;
            for (const MipLevel& l : t.levels) {
                Array<float> a({(py::ssize_t)l.height, (py::ssize_t)l.width, (py::ssize_t)3});
                std::copy(l.rgb.begin(), l.rgb.end(), a.mutable_data());
                out.append(a);
            }
            return out;
        },
        [](Texture& t, py::handle v) { set_texture_extra(t, "levels", v); },
        "images: the mip pyramid, float32 (H, W, 3) linear RGB each, level 0 full size (a copy)");

    m.def(
        "texture_density",
        [](const Texture& t, int n) {
            if (n < 2 || n > 512) throw py::value_error("n: 2 to 512 samples an axis");
            Array<float> a({(py::ssize_t)n, (py::ssize_t)n, (py::ssize_t)n});
            float* out = a.mutable_data();
            for (int k = 0; k < n; ++k)
                for (int j = 0; j < n; ++j)
                    for (int i = 0; i < n; ++i) {
                        TextureQuery q;
                        q.p_obj = q.p_world = Vec3(i, j, k) / (double)(n - 1);
                        const Vec3 c = evaluate(t, q);
                        out[i + (size_t)n * (j + (size_t)n * k)] = (float)std::max(0.0, (c.x + c.y + c.z) / 3.0);
                    }
            return a;
        },
        py::arg("texture"), py::arg("n"),
        "A procedural texture as a density grid (media/grid.h): the mean of its RGB at n^3 nodes over the "
        "unit cube (its object and world point both the node's box coordinates), float32 (n, n, n), x fastest");

    m.def("read_vdb", &vdb_read, py::arg("path"), py::arg("grid") = "", py::arg("max_values"),
          "One float or double grid of an OpenVDB file (media/vdb_file.h): grid by name, or '' for the one "
          "named 'density', else the first. A dict: values (nz, ny, nx) float32 or float64 over the active "
          "voxels' bounding box, x fastest; name, type ('float' or 'double'), first (index coordinates of "
          "values[0, 0, 0]), voxel_size, index_to_world (4x4), background. ValueError with a one-line "
          "message for a file that is no VDB, has no such grid, or a box of more than max_values voxels.");
    m.def("write_vdb", &vdb_write, py::arg("path"), py::arg("grids"),
          py::arg("voxel_size") = std::array<double, 3>{1, 1, 1}, py::arg("first") = std::array<int32_t, 3>{0, 0, 0},
          "Writes an OpenVDB file of grids, each (name, values[, background[, inactive]]): values (nz, ny, "
          "nx) float32, float64 or int32, or (nz, ny, nx, 3) float32 (a vec3s grid), x fastest; inactive a "
          "mask of that shape, nonzero where a voxel is left inactive at the background. Voxel (i, j, k) at "
          "index coordinates first + (i, j, k), all grids with the linear transform of voxel_size.");

    auto scene = py::reinterpret_borrow<py::class_<Scene>>(m.attr("Scene"));
    scene
        .def(
            "set_materials",
            [](Scene& s, py::handle records) {
                std::vector<Material> materials = records_from(records, material_fields());
                for (size_t i = 0; i < materials.size(); ++i) {
                    Material& mat = materials[i];
                    mat.roughness = std::clamp(mat.roughness, 0.0, 1.0);
                    mat.light_samples = std::max(1, mat.light_samples);
                    mat.glossy_samples = std::clamp(mat.glossy_samples, 1, kMaxGlossySamples);
                    if (!(mat.ior > 0)) throw py::value_error("material " + std::to_string(i) + ": ior must be > 0");
                    if (mat.medium < -1 || mat.medium >= (int)s.media.size())
                        throw py::value_error("material " + std::to_string(i) + ": medium " +
                                              std::to_string(mat.medium) + " is not one of the scene's media");
                }
                s.set_materials(std::move(materials));
            },
            py::arg("materials"),
            "The materials, indexed by the primitives: a list of Material or an array of Material.dtype "
            "(after set_media: their media index the scene's)")
        .def(
            "set_media",
            [](Scene& s, py::handle records, int32_t fog, py::handle grids) {
                std::vector<Medium> media = records_from(records, medium_fields());
                if (!grids.is_none()) {
                    py::list g = py::reinterpret_borrow<py::list>(grids);
                    if (g.size() != media.size()) throw py::value_error("grids: one (or None) a medium");
                    for (size_t i = 0; i < media.size(); ++i)
                        if (!g[i].is_none()) media[i].density = density_grid(g[i]);
                }
                for (const Medium& md : media) {
                    const Vec3 a = md.sigma_a, b = md.sigma_s;
                    if (!(std::min({a.x, a.y, a.z, b.x, b.y, b.z}) >= 0) ||
                        !std::isfinite(a.x + a.y + a.z + b.x + b.y + b.z))
                        throw py::value_error("a medium's coefficients must be finite and >= 0");
                    if (!(md.g > -1 && md.g < 1)) throw py::value_error("a medium's g must be in (-1, 1)");
                }
                if (fog < -1 || fog >= (int32_t)media.size())
                    throw py::value_error("fog: an index into the media or -1");
                for (const Material& mat : s.materials)
                    if (mat.medium >= (int32_t)media.size())
                        throw py::value_error("a material's medium is not among these");
                s.set_media(std::move(media), fog);
            },
            py::arg("media"), py::arg("fog") = -1, py::arg("grids") = py::none(),
            "The participating media: a list of Medium (the materials' medium fields index them), the "
            "index of the one filling the space outside every solid, or -1, and each one's density grid "
            "(media/grid.h: float32 (nz, ny, nx), x fastest, values >= 0) or None: homogeneous")
        .def(
            "set_textures",
            [](Scene& s, py::handle textures) {
                std::vector<Texture> out;
                for (py::handle t : textures) {
                    const Texture& tex = t.cast<const Texture&>();
                    if (tex.kind == TextureKind::Image && tex.levels.empty())
                        throw py::value_error("an image texture needs levels");
                    out.push_back(tex);
                }
                s.textures = std::move(out);
            },
            py::arg("textures"), "The textures the materials index: a list of Texture");
}

}  // namespace rt::bind
