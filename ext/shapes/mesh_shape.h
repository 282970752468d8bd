// A parsed mesh with its own Embree BVH, built once however many scenes, instances and
// CSG solids use it. (Implemented in scene.cpp, beside the device.)
#pragma once
#include <embree3/rtcore.h>

#include "shapes/mesh.h"

namespace rt {

RTCDevice embree_device();  // one device for the process

class MeshShape {
  public:
    explicit MeshShape(Mesh m);
    ~MeshShape();
    MeshShape(const MeshShape&) = delete;
    MeshShape& operator=(const MeshShape&) = delete;
    const Mesh& mesh() const { return mesh_; }
    RTCScene bvh();  // built on first use
  private:
    Mesh mesh_;
    RTCScene bvh_ = nullptr;
};

}  // namespace rt
