#include "embree_scene.h"

#include "../release_freed_memory.h"

#include <cstring>
#include <stdexcept>
#include <string>

namespace svolod::baker {

EmbreeScene::EmbreeScene(const TriangleMesh& mesh, std::size_t first, std::size_t count)
    : mesh_(mesh) {
  device_ = rtcNewDevice(nullptr);
  if (!device_) throw std::runtime_error("cannot create an Embree device");
  Rebuild(first, count);
}

void EmbreeScene::Rebuild(std::size_t first, std::size_t count) {
  if (scene_) rtcReleaseScene(scene_);
  scene_ = nullptr;
  ReleaseFreedMemory();  // the previous BVH's pages, before the next one is built
  const TriangleMesh& mesh = mesh_;
  scene_ = rtcNewScene(device_);
  // Robust mode: no rays slip between triangles sharing an edge, which would leave holes in the
  // sampled surface. Compact leaves (indices into the shared vertices, below) and a medium
  // quality build, whatever the size: a bake casts about one ray per triangle, or fewer, so the
  // BVH's build and memory count more than its ray speed. Against high quality with spatial
  // splits (bench_bake, side by side): 1M triangles at vres 64, bake 0.79 -> 0.63 s and the
  // peak over the memory budget 3.2 -> 2.1; the displaced 3M-triangle cage at vres 256, the
  // same 2.5 s at 1.42 -> 0.89 of the budget; rays 5-15% slower.
  rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_COMPACT);
  rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_MEDIUM);
  RTCGeometry geometry = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
  // The mesh's own arrays, shared rather than copied (a copy was a fifth of the sampling stage's
  // peak at vres 1024: 17.8M triangles and 8.9M vertices, 320 MB), and with the compact flag
  // Embree's leaves index into them too. The mesh outlives the scene (SampleSixAxes holds both).
  // Embree reads a vertex buffer's last element with a 16-byte load: vertices are shared only
  // where the vector's capacity covers the 4 bytes past its end (BakeTriangleMesh reserves
  // them), else copied into a buffer of Embree's, which pads.
  static_assert(sizeof(Vec3) == 3 * sizeof(float) &&
                sizeof(mesh.triangles[0]) == 3 * sizeof(unsigned));
  if (mesh.positions.capacity() > mesh.positions.size()) {
    rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                               mesh.positions.data(), 0, sizeof(Vec3), mesh.positions.size());
  } else {
    auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX,
                                                                 0, RTC_FORMAT_FLOAT3, sizeof(Vec3),
                                                                 mesh.positions.size()));
    if (vertices)
      std::memcpy(vertices, mesh.positions.data(), mesh.positions.size() * sizeof(Vec3));
  }
  rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                             mesh.triangles.data(), first * sizeof(mesh.triangles[0]),
                             sizeof(mesh.triangles[0]), count);
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(scene_, geometry);
  rtcReleaseGeometry(geometry);
  rtcCommitScene(scene_);
  if (const RTCError error = rtcGetDeviceError(device_); error != RTC_ERROR_NONE)
    throw std::runtime_error("Embree failed to build the scene (error " +
                             std::to_string(static_cast<int>(error)) + ")");
}

EmbreeScene::~EmbreeScene() {
  if (scene_) rtcReleaseScene(scene_);
  rtcReleaseDevice(device_);
}

}  // namespace svolod::baker
