// An Embree scene over one TriangleMesh, or over a contiguous range of its triangles (internal
// to the baker's sampling).
#pragma once

#include <embree3/rtcore.h>

#include <cstddef>

#include "svolod/baker/mesh.h"

namespace svolod::baker {

class EmbreeScene {
 public:
  explicit EmbreeScene(const TriangleMesh& mesh) : EmbreeScene(mesh, 0, mesh.triangles.size()) {}
  // Triangles [first, first + count): hits report primID - first.
  EmbreeScene(const TriangleMesh& mesh, std::size_t first, std::size_t count);
  // Replaces the scene by one over other triangles of the same mesh, on the same device (a new
  // device per BVH part cost more than its build); the old BVH is freed first.
  void Rebuild(std::size_t first, std::size_t count);
  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;
  RTCScene scene() const { return scene_; }

 private:
  const TriangleMesh& mesh_;
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
};

}  // namespace svolod::baker
