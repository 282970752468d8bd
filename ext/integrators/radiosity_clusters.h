// What a cluster of the radiosity mesh is made of (radiosity_mesh.h): pieces of surface,
// each a triangle (a fine mesh's, a tessellated Bezier patch's: radiosity_triangles.cpp) or
// a point standing for a share of a solid's area (a CSG solid's, a blob's: the three
// corners one point, radiosity_surfels.cpp). Pieces near each other and facing about one
// way make a cluster of about patch_size^2 of area: one patch, one value.
#pragma once
#include <cstdint>
#include <vector>

#include "integrators/radiosity_mesh.h"

namespace rt {

struct ClusterPiece {
    Vec3 c[3], n, centre;  // world corners, unit normal (the surface's front), centroid
    double area = 0;
    uint32_t id = 0;        // its index in its solid (a mesh's triangle, a solid's point)
    double lift = 0;        // how far the surface it stands for may lie off it (a Bezier patch's chord)
    int32_t material = -1;  // its material: a CSG solid's leaves have their own
};

// Solid `solid`'s pieces (`area` in all) in clusters of about patch^2, one material each (a
// small solid: one a material), a face each or (two_sided) a face pair: front and back.
// cluster_of[solid] maps each piece's id to its front face. Reorders `pieces`.
void add_clusters(RadiosityMesh& m, const Scene& scene, size_t solid, std::vector<ClusterPiece>& pieces, double area,
                  double patch, bool two_sided = true);

}  // namespace rt
