// The camera models of gr.render's `lens` option. Film coordinates are in pixels, (0,0)
// the top-left corner of the image; lens (u, v) and time are the sampler's dimensions
// 2, 3 and 4 in [0, 1). Each model turns one film position into one ray (or none).
//   pinhole   the classic camera: eye, view direction, up, vertical fovy
//   thin      thin lens: a disc of diameter `aperture` at the eye, sharp at the plane
//             `focal_distance` in front of it (measured along the view direction)
//   ortho     parallel rays along the view direction; the film covers the rectangle the
//             pinhole camera sees at focal_distance (height 2 d tan(fovy/2))
//   fisheye   equidistant (angle from the axis proportional to the radius); the circle
//             inscribed in the image spans `fov` degrees; outside it no ray (black)
//   panorama  equirectangular: x spans 360 degrees of longitude (the view direction at
//             the centre), y 180 degrees of latitude (up at the top)
// A Camera may also move over the shutter (gr.camera_path): its frame at evenly spaced
// times, and each camera ray takes the frame at its own time.
#pragma once
#include <emmintrin.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "math.h"
#include "tracing.h"

namespace rt {

enum class LensType : int { Pinhole = 0, Thin = 1, Ortho = 2, Fisheye = 3, Panorama = 4 };

// The lens model and one frame: what a camera ray needs (small, copied freely).
struct CameraModel {
    LensType type = LensType::Pinhole;
    Vec3 eye, forward, right, up;  // orthonormal frame; up re-orthogonalised
    double width = 1, height = 1;
    double tan_half_fovy = 1;
    double lens_radius = 0;      // thin: aperture / 2
    double focal_distance = 1;   // thin, ortho
    double half_fov = M_PI / 2;  // fisheye: half its field of view, radians

    static CameraModel look(const Vec3& eye, const Vec3& view, const Vec3& up_hint, double fovy_degrees, int w, int h) {
        CameraModel c;
        c.eye = eye;
        c.forward = normalize(view);
        c.right = normalize(cross(c.forward, up_hint));
        c.up = cross(c.right, c.forward);
        c.width = w;
        c.height = h;
        c.tan_half_fovy = std::tan(fovy_degrees * M_PI / 360.0);
        return c;
    }

    // Film position -> the point (sx, sy) on the plane at distance 1 in front of the eye.
    void screen(double fx, double fy, double& sx, double& sy) const {
        sy = (1.0 - 2.0 * fy / height) * tan_half_fovy;
        sx = (2.0 * fx / width - 1.0) * tan_half_fovy * (width / height);
    }

    // Unit direction of the pinhole ray through film position (fx, fy).
    Vec3 direction(double fx, double fy) const {
        double sx, sy;
        screen(fx, fy, sx, sy);
        return normalize(forward + right * sx + up * sy);
    }

    // direction() for n film positions at once (x, y at film[stride k], film[stride k + 1]),
    // the same bits, two samples a step in SSE2 registers: a square root and a division
    // each (correctly rounded, lane by lane, as the scalar ones are), which one ray at a
    // time waited on in turn. One call a camera ray was a tenth of a Whitted render.
    void directions(const float* film, int stride, size_t n, Vec3* d) const {
        const __m128d w = _mm_set1_pd(width), h = _mm_set1_pd(height), t = _mm_set1_pd(tan_half_fovy);
        const __m128d aspect = _mm_set1_pd(width / height), one = _mm_set1_pd(1.0), two = _mm_set1_pd(2.0);
        const __m128d fx = _mm_set1_pd(forward.x), fy = _mm_set1_pd(forward.y), fz = _mm_set1_pd(forward.z);
        const __m128d rx = _mm_set1_pd(right.x), ry = _mm_set1_pd(right.y), rz = _mm_set1_pd(right.z);
        const __m128d ux = _mm_set1_pd(up.x), uy = _mm_set1_pd(up.y), uz = _mm_set1_pd(up.z);
        size_t k = 0;
        for (; k + 2 <= n; k += 2) {
            const float* a = film + (size_t)stride * k;
            const float* b = a + stride;
            const __m128d px = _mm_set_pd(b[0], a[0]), py = _mm_set_pd(b[1], a[1]);
            // screen(): sy = (1 - 2 fy / h) t, sx = (2 fx / w - 1) t (w / h)
            const __m128d sy = _mm_mul_pd(_mm_sub_pd(one, _mm_div_pd(_mm_mul_pd(two, py), h)), t);
            const __m128d sx = _mm_mul_pd(_mm_mul_pd(_mm_sub_pd(_mm_div_pd(_mm_mul_pd(two, px), w), one), t), aspect);
            // forward + right sx + up sy, then normalize(): v * (1 / |v|) where |v| > 0
            const __m128d x = _mm_add_pd(_mm_add_pd(fx, _mm_mul_pd(rx, sx)), _mm_mul_pd(ux, sy));
            const __m128d y = _mm_add_pd(_mm_add_pd(fy, _mm_mul_pd(ry, sx)), _mm_mul_pd(uy, sy));
            const __m128d z = _mm_add_pd(_mm_add_pd(fz, _mm_mul_pd(rz, sx)), _mm_mul_pd(uz, sy));
            const __m128d l = _mm_sqrt_pd(_mm_add_pd(_mm_add_pd(_mm_mul_pd(x, x), _mm_mul_pd(y, y)), _mm_mul_pd(z, z)));
            const __m128d r = _mm_div_pd(one, l);
            const __m128d ok = _mm_cmpgt_pd(l, _mm_setzero_pd());
            const __m128d ox = _mm_or_pd(_mm_and_pd(ok, _mm_mul_pd(x, r)), _mm_andnot_pd(ok, x));
            const __m128d oy = _mm_or_pd(_mm_and_pd(ok, _mm_mul_pd(y, r)), _mm_andnot_pd(ok, y));
            const __m128d oz = _mm_or_pd(_mm_and_pd(ok, _mm_mul_pd(z, r)), _mm_andnot_pd(ok, z));
            // Vec3 is three doubles: lane 0 to d[k], lane 1 to d[k + 1].
            _mm_storeu_pd(&d[k].x, _mm_unpacklo_pd(ox, oy));
            _mm_store_sd(&d[k].z, oz);
            _mm_storeu_pd(&d[k + 1].x, _mm_unpackhi_pd(ox, oy));
            _mm_storeh_pd(&d[k + 1].z, oz);
        }
        for (; k < n; ++k) d[k] = direction(film[(size_t)stride * k], film[(size_t)stride * k + 1]);
    }

    // The ray for film position (fx, fy) and lens sample (lu, lv); false: no ray (the
    // corners outside a fisheye's circle).
    bool generate(double fx, double fy, double lu, double lv, Ray& ray) const {
        ray.tmax = INFINITY;
        switch (type) {
            case LensType::Pinhole:
                ray.o = eye;
                ray.d = direction(fx, fy);
                return true;
            case LensType::Thin: {
                double sx, sy;
                screen(fx, fy, sx, sy);
                // The pinhole ray meets the plane of focus here; every lens point aims at it.
                Vec3 focus = eye + (forward + right * sx + up * sy) * focal_distance;
                double dx, dy;
                concentric_disc(lu, lv, dx, dy);
                ray.o = eye + right * (dx * lens_radius) + up * (dy * lens_radius);
                ray.d = normalize(focus - ray.o);
                return true;
            }
            case LensType::Ortho: {
                double sx, sy;
                screen(fx, fy, sx, sy);
                ray.o = eye + (right * sx + up * sy) * focal_distance;
                ray.d = forward;
                return true;
            }
            case LensType::Fisheye: {
                // Pixel units about the image centre, the inscribed circle of radius 1.
                double r_px = 0.5 * std::min(width, height);
                double px = (fx - 0.5 * width) / r_px, py = (0.5 * height - fy) / r_px;
                double r = std::sqrt(px * px + py * py);
                if (r > 1.0) return false;
                double theta = r * half_fov, phi = std::atan2(py, px);
                double st = std::sin(theta);
                ray.o = eye;
                ray.d = normalize(forward * std::cos(theta) + right * (st * std::cos(phi)) + up * (st * std::sin(phi)));
                return true;
            }
            case LensType::Panorama: {
                double lon = (fx / width - 0.5) * 2.0 * M_PI;  // 0 straight ahead, + to the right
                double lat = (0.5 - fy / height) * M_PI;       // +pi/2 at the top row's edge
                double cl = std::cos(lat);
                ray.o = eye;
                ray.d = normalize(forward * (cl * std::cos(lon)) + right * (cl * std::sin(lon)) + up * std::sin(lat));
                return true;
            }
        }
        return false;
    }

    // Shirley and Chiu's concentric map of the unit square onto the unit disc: keeps the
    // sampler's stratification (areas preserved, little distortion).
    static void concentric_disc(double u, double v, double& x, double& y) {
        double a = 2 * u - 1, b = 2 * v - 1;
        if (a == 0 && b == 0) {
            x = y = 0;
            return;
        }
        double r, phi;
        if (std::fabs(a) > std::fabs(b)) {
            r = a;
            phi = (M_PI / 4) * (b / a);
        } else {
            r = b;
            phi = M_PI / 2 - (M_PI / 4) * (a / b);
        }
        x = r * std::cos(phi);
        y = r * std::sin(phi);
    }
};

// Where the camera is at one time: the eye and its orthonormal frame.
struct CameraFrame {
    Vec3 eye, forward, right, up;
};

struct Camera : CameraModel {
    // The frames at STEPS + 1 evenly spaced times over the shutter, open to close
    // (scene/keyframe_steps.py); empty: the camera stands still.
    std::vector<CameraFrame> path;

    Camera() = default;
    Camera(const CameraModel& m) : CameraModel(m) {}  // NOLINT: a still camera is a model

    // The model at ray time t in [0, 1] (the shutter's fraction): between two steps the eye
    // moves on the straight line and the frame turns by its normalised blend (a chord of
    // the path's rotation; the steps are close enough together that it is the curve's).
    CameraModel at(double t) const {
        CameraModel m = *this;
        if (path.size() < 2) return m;
        const double x = std::clamp(t, 0.0, 1.0) * (double)(path.size() - 1);
        const size_t k = std::min((size_t)x, path.size() - 2);
        const double s = x - (double)k;
        const CameraFrame &a = path[k], &b = path[k + 1];
        m.eye = a.eye * (1 - s) + b.eye * s;
        m.forward = normalize(a.forward * (1 - s) + b.forward * s);
        m.right = normalize(cross(m.forward, a.up * (1 - s) + b.up * s));
        m.up = cross(m.right, m.forward);
        return m;
    }

    // generate() at ray time t: the frame the path has then.
    bool generate_at(double t, double fx, double fy, double lu, double lv, Ray& ray) const {
        if (path.empty()) return generate(fx, fy, lu, lv, ray);
        return at(t).generate(fx, fy, lu, lv, ray);
    }
};

}  // namespace rt
