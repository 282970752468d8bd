// A latitude-longitude environment image: radiance arriving from every direction at
// infinity, seen by any ray that leaves the scene. World +y is up; the image's centre
// column looks along -z, its left edge along +z going through -x at the quarter
// (longitude increases to the east, +x at three quarters); row 0 is straight up.
#pragma once
#include <cmath>
#include <cstddef>

#include "math.h"

namespace rt {

struct Environment {
    const float* rgb = nullptr;  // (height, width, 3) linear RGB, row 0 the zenith
    int width = 0, height = 0;
    bool present() const { return rgb != nullptr; }

    // Bilinear lookup, wrapping in longitude and clamping at the poles.
    Vec3 lookup(const Vec3& d) const {
        double u = 0.5 + std::atan2(d.x, -d.z) / (2 * M_PI);
        double v = std::acos(std::max(-1.0, std::min(1.0, d.y))) / M_PI;
        double x = u * width - 0.5, y = v * height - 0.5;
        int x0 = (int)std::floor(x), y0 = (int)std::floor(y);
        double fx = x - x0, fy = y - y0;
        Vec3 c{0, 0, 0};
        for (int j = 0; j < 2; ++j) {
            int yy = std::max(0, std::min(height - 1, y0 + j));
            double wy = j ? fy : 1 - fy;
            for (int i = 0; i < 2; ++i) {
                int xx = ((x0 + i) % width + width) % width;
                double w = wy * (i ? fx : 1 - fx);
                const float* p = rgb + 3 * ((size_t)yy * width + xx);
                c += Vec3(p[0], p[1], p[2]) * w;
            }
        }
        return c;
    }
};

}  // namespace rt
