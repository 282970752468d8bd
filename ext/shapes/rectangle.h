// gr.rectangle: the square x, z in [-1, 1] at y = 0, normal +y (the orientation of the
// classic plane.obj). A surface, not a solid.
#pragma once
#include "math.h"
#include "shapes/disc.h"

namespace rt {

struct RectangleShape : FlatShape<RectangleShape> {
    static constexpr const char* name = "rectangle";
    static bool inside(const Vec3& p) { return std::fabs(p.x) <= 1.0 && std::fabs(p.z) <= 1.0; }
};

}  // namespace rt
