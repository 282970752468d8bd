// Materials and textures, set on a Scene.
#include "bindings/convert.h"

namespace rt::bind {

void bind_materials(py::module_& m) {
    py::native_enum<TextureKind>(m, "TextureKind", "enum.IntEnum", "The textures (textures/texture.h)")
        .value("image", TextureKind::Image)
        .value("checker", TextureKind::Checker)
        .value("noise", TextureKind::Noise)
        .value("marble", TextureKind::Marble)
        .value("wood", TextureKind::Wood)
        .finalize();

    auto scene = py::reinterpret_borrow<py::class_<Scene>>(m.attr("Scene"));
    scene
        .def("set_materials",
             [](Scene& s, const Array<double>& rows) {
                 // The classic 10 columns (kd ks shininess reflect) or the full row; missing
                 // columns keep Material's defaults.
                 if (rows.ndim() != 2 ||
                     (rows.shape(1) != Material::kFields && rows.shape(1) != Material::kClassicFields &&
                      rows.shape(1) != Material::kDielectricFields))
                     throw py::value_error("materials must have shape (M, " + std::to_string(Material::kFields) +
                                           "), (M, " + std::to_string(Material::kDielectricFields) + ") or (M, " +
                                           std::to_string(Material::kClassicFields) + ")");
                 std::vector<Material> materials;
                 auto r = rows.unchecked<2>();
                 for (py::ssize_t i = 0; i < rows.shape(0); ++i) {
                     Material m;
                     m.kd = {r(i, 0), r(i, 1), r(i, 2)};
                     m.ks = {r(i, 3), r(i, 4), r(i, 5)};
                     m.shininess = r(i, 6);
                     m.reflect = {r(i, 7), r(i, 8), r(i, 9)};
                     if (rows.shape(1) >= Material::kDielectricFields) {
                         m.transmit = {r(i, 10), r(i, 11), r(i, 12)};
                         m.ior = r(i, 13);
                         m.absorption = {r(i, 14), r(i, 15), r(i, 16)};
                         m.texture = (int32_t)r(i, 17);
                         m.bump = (int32_t)r(i, 18);
                         m.bump_strength = r(i, 19);
                     }
                     if (rows.shape(1) == Material::kFields) {
                         m.emission = {r(i, 20), r(i, 21), r(i, 22)};
                         m.roughness = std::clamp(r(i, 23), 0.0, 1.0);
                         m.light_samples = std::max(1, (int)r(i, 24));
                         m.glossy_samples = std::clamp((int)r(i, 25), 1, kMaxGlossySamples);
                     }
                     if (!(m.ior > 0)) throw py::value_error("material " + std::to_string(i) + ": ior must be > 0");
                     materials.push_back(m);
                 }
                 s.set_materials(std::move(materials));
             })
        .def(
            "set_textures",
            [](Scene& s, py::list textures) {
                s.textures.clear();
                for (py::handle t : textures) s.textures.push_back(texture_from(t.cast<py::dict>()));
            },
            py::arg("textures"), "Textures as dicts (raytracer/textures: kind, scale, offset, a, b, ..., levels)");
}

}  // namespace rt::bind
