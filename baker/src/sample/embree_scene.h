// An Embree scene over one TriangleMesh, or over a contiguous range of its triangles (internal
// to the baker's sampling). Where a material has coverage (Material::alpha_mode), an Embree
// filter rejects hits where the surface is not there, so sampling rays see through cut-outs.
#pragma once

#include <embree3/rtcore.h>

#include <cstddef>

#include "svolod/baker/mesh.h"
#include "svolod/baker/texture_cache.h"

namespace svolod::baker {

// The most memory Embree's build of the BVH below takes a triangle (Morton builder, compact
// leaves): 61 B measured with rtcSetDeviceMemoryMonitorFunction on a 5.5M-triangle scan, of
// which 50 B stay for the BVH.
inline constexpr std::size_t kBvhBuildBytesPerTriangle = 64;

class EmbreeScene {
 public:
  // `textures` reads alpha textures (may be null: only the materials' constant alpha counts).
  EmbreeScene(const TriangleMesh& mesh, TextureCache* textures)
      : EmbreeScene(mesh, textures, 0, mesh.triangles.size()) {}
  // Triangles [first, first + count): hits report primID - first.
  EmbreeScene(const TriangleMesh& mesh, TextureCache* textures, std::size_t first,
              std::size_t count);
  // Replaces the scene by one over other triangles of the same mesh, on the same device (a new
  // device per BVH part cost more than its build); the old BVH is freed first.
  void Rebuild(std::size_t first, std::size_t count);
  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;
  RTCScene scene() const { return scene_; }

 private:
  static void CoverageFilter(const RTCFilterFunctionNArguments* args);

  const TriangleMesh& mesh_;
  TextureCache* textures_;
  std::size_t first_ = 0;
  bool coverage_ = false;  // some material has coverage: the filter is installed
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
};

}  // namespace svolod::baker
