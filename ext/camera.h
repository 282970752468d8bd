// Pinhole camera of the classic gr.render call: eye, view DIRECTION, up, vertical fov.
// Film coordinates are in pixels, (0,0) the top-left corner of the image.
#pragma once
#include "math.h"

namespace rt {

struct Camera {
    Vec3 eye, forward, right, up;  // orthonormal frame; up re-orthogonalised
    double width = 1, height = 1;
    double tan_half_fovy = 1;

    static Camera look(const Vec3& eye, const Vec3& view, const Vec3& up_hint, double fovy_degrees, int w,
                       int h) {
        Camera c;
        c.eye = eye;
        c.forward = normalize(view);
        c.right = normalize(cross(c.forward, up_hint));
        c.up = cross(c.right, c.forward);
        c.width = w;
        c.height = h;
        c.tan_half_fovy = std::tan(fovy_degrees * M_PI / 360.0);
        return c;
    }

    // Unit direction through film position (fx, fy).
    Vec3 direction(double fx, double fy) const {
        double sy = (1.0 - 2.0 * fy / height) * tan_half_fovy;
        double sx = (2.0 * fx / width - 1.0) * tan_half_fovy * (width / height);
        return normalize(forward + right * sx + up * sy);
    }
};

}  // namespace rt
