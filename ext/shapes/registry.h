// The analytic shapes, registered once. RT_ANALYTIC_SHAPES lists each shape's trait (struct
// <Name>Shape at the end of shapes/<name>.h, see shapes/shape.h); from it come the ShapeKind
// numbering, _core.ShapeKind and _core.shapes (bindings/scene.cpp), and every dispatch over
// kinds (shapes/analytic.cpp, csg/csg.cpp, lights/scene_lights.cpp). Adding a shape is its
// header, its #include and one line here (docs/architecture.md, "Adding a shape").
#pragma once
#include <cstdint>
#include <utility>
#include <vector>

#include "shapes/bezier.h"
#include "shapes/blob.h"
#include "shapes/box.h"
#include "shapes/cone.h"
#include "shapes/cylinder.h"
#include "shapes/disc.h"
#include "shapes/implicit.h"
#include "shapes/plane.h"
#include "shapes/quadric.h"
#include "shapes/rectangle.h"
#include "shapes/sphere.h"
#include "shapes/torus.h"
#include "shapes/volume.h"

// clang-format off
#define RT_ANALYTIC_SHAPES(X) \
    X(Sphere)                 \
    X(Box)                    \
    X(Cylinder)               \
    X(Cone)                   \
    X(Torus)                  \
    X(Disc)                   \
    X(Rectangle)              \
    X(Plane)                  \
    X(Quadric)                \
    X(Blob)                   \
    X(Implicit)               \
    X(Bezier)                 \
    X(Volume)
// clang-format on

namespace rt {

// Every kind of primitive: meshes, the registered analytic shapes in their order, CSG solids.
#define RT_SHAPE_ENUM(N) N,
enum class ShapeKind : int32_t {
    Mesh = -1,                         // a triangle mesh (an instance, a CSG leaf, or an area light over its triangles)
    RT_ANALYTIC_SHAPES(RT_SHAPE_ENUM)  // Sphere = 0, ...
    Csg,                               // a CSG solid: its leaves are solved inside (csg/csg.h)
};
#undef RT_SHAPE_ENUM

// The kind of a trait.
template <class S>
constexpr ShapeKind kind_of();
#define RT_SHAPE_KIND_OF(N)                   \
    template <>                               \
    constexpr ShapeKind kind_of<N##Shape>() { \
        return ShapeKind::N;                  \
    }
RT_ANALYTIC_SHAPES(RT_SHAPE_KIND_OF)
#undef RT_SHAPE_KIND_OF

// f(S{}) with S the trait of analytic kind `kind`, or otherwise() for a mesh or CSG kind.
template <class F, class Otherwise>
inline decltype(auto) with_shape(ShapeKind kind, F&& f, Otherwise&& otherwise) {
#define RT_SHAPE_CASE(N) \
    case ShapeKind::N:   \
        return f(N##Shape{});
    switch (kind) {
        RT_ANALYTIC_SHAPES(RT_SHAPE_CASE)
        default:
            return otherwise();
    }
#undef RT_SHAPE_CASE
}

// What Python and the checks read about a kind (_core.shapes).
struct ShapeInfo {
    ShapeKind kind;
    const char* name;
    const char* const* params;  // param_count names
    int param_count;
    bool solid;        // a CSG operand
    bool area_light;   // sampled as a light when emissive
    bool analytic;     // one of RT_ANALYTIC_SHAPES (Scene::add_analytic), not a mesh or CSG solid
    bool flat;         // a surface with no inside (disc, rectangle): never a CSG operand
    const char* tail;  // the variable run after params (a blob's balls), or null
    int tail_fields;   // numbers an entry of the tail
};

// Mesh, every analytic shape in kind order, CSG.
inline const std::vector<ShapeInfo>& shape_registry() {
#define RT_SHAPE_INFO(N)                    \
    ShapeInfo{ShapeKind::N,                 \
              N##Shape::name,               \
              N##Shape::params.data(),      \
              (int)N##Shape::params.size(), \
              N##Shape::solid,              \
              N##Shape::emitters > 0,       \
              true,                         \
              N##Shape::flat,               \
              N##Shape::tail,               \
              N##Shape::tail_fields},
    static const std::vector<ShapeInfo> all = {
        ShapeInfo{ShapeKind::Mesh, "mesh", nullptr, 0, true, true, false, false, nullptr, 0},
        RT_ANALYTIC_SHAPES(RT_SHAPE_INFO)
            ShapeInfo{ShapeKind::Csg, "csg", nullptr, 0, true, false, false, false, nullptr, 0},
    };
#undef RT_SHAPE_INFO
    return all;
}

// The entry of `kind`, or null for a number that is no kind.
inline const ShapeInfo* shape_info(int32_t kind) {
    for (const ShapeInfo& s : shape_registry())
        if ((int32_t)s.kind == kind) return &s;
    return nullptr;
}

}  // namespace rt
