// BDPT in participating media (integrators/bdpt_kernel.h; pbrt-v4's BDPT with media, the
// path tracer's tracking, media/medium.h, media/tracking.h). In a volumetric scene
// (Scene::volumetric) both subpaths sample the media they travel through as the path
// tracer does: free flight in a homogeneous medium (one channel picked by the throughput,
// the balance of the three), delta tracking against the majorant grid in a heterogeneous
// one. A ray that scatters makes a medium vertex (VertexKind::Medium), joined by every
// strategy as a surface vertex is, with the Henyey-Greenstein phase function in place of a
// BSDF (its density, with no cosine, in the MIS weights: bdpt_mis.h), and continued by a
// direction drawn exactly from that phase function. Index-matched boundaries are no
// vertices: a ray crosses them unbent into or out of their medium, and a path's length
// (max_depth, Russian roulette) counts only its surface and medium vertices, as Mitsuba's
// volpath does. Every join (s = 1, s, t >= 2, t = 1) is a shadow ray that starts in the
// media on its side of the vertex and passes index-matched boundaries, dimmed by the media
// along it (integrators/driver.h, trace_medium_shadows: Beer-Lambert, or ratio tracking
// through a grid, seeded by the ray). A light subpath starts in the media around its
// light (media_at).
#pragma once
#include "integrators/common.h"
#include "scene.h"

namespace rt {

// The media on either side of a path vertex: `near` the one its subpath arrived through
// (the side wo is on), `far` the other (the same unless the surface is transparent). A
// medium vertex is inside one medium: both.
struct VertexMedia {
    MediumStack near, far;
};

// The transparent solids that enclose point p, as a media stack (outermost first), found
// by walking a ray from p out of the scene: each solid it leaves without having entered it
// holds p. Used for the start of light subpaths (a lamp inside a fog box or a murky glass).
MediumStack media_at(const Scene& scene, const Vec3& p, double time);

}  // namespace rt
