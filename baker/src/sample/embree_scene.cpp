#include "embree_scene.h"

#include <cstring>
#include <stdexcept>
#include <string>

namespace svolod::baker {

EmbreeScene::EmbreeScene(const TriangleMesh& mesh) {
  device_ = rtcNewDevice(nullptr);
  if (!device_) throw std::runtime_error("cannot create an Embree device");
  scene_ = rtcNewScene(device_);
  // Robust mode: no rays slip between triangles sharing an edge, which would leave holes in the
  // sampled surface. High quality (spatial splits) for meshes whose BVH is small next to the
  // samples: a bake casts millions of rays at one scene. From kCompactTriangles on, the BVH
  // would be the bake's largest allocation: compact nodes and no spatial splits. For the bunny
  // at level 4 (17.8M triangles, vres 1024) that cut the sampling stage's peak from 2.72 to
  // 2.13 GB, for 31% slower rays (3.7 -> 4.9 s) and a faster build (6.1 -> 5.4 s).
  constexpr std::size_t kCompactTriangles = 4'000'000;
  const bool compact = mesh.triangles.size() >= kCompactTriangles;
  rtcSetSceneFlags(
      scene_, compact ? RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_COMPACT : RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(scene_, compact ? RTC_BUILD_QUALITY_MEDIUM : RTC_BUILD_QUALITY_HIGH);
  RTCGeometry geometry = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
  // Embree owns copies: its buffers get the padding its vector loads need.
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0,
                                                               RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                               mesh.positions.size()));
  std::memcpy(vertices, mesh.positions.data(), mesh.positions.size() * sizeof(Vec3));
  auto* indices = static_cast<unsigned*>(
      rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                              3 * sizeof(unsigned), mesh.triangles.size()));
  std::memcpy(indices, mesh.triangles.data(), mesh.triangles.size() * 3 * sizeof(unsigned));
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(scene_, geometry);
  rtcReleaseGeometry(geometry);
  rtcCommitScene(scene_);
  if (const RTCError error = rtcGetDeviceError(device_); error != RTC_ERROR_NONE)
    throw std::runtime_error("Embree failed to build the scene (error " +
                             std::to_string(static_cast<int>(error)) + ")");
}

EmbreeScene::~EmbreeScene() {
  rtcReleaseScene(scene_);
  rtcReleaseDevice(device_);
}

}  // namespace svolod::baker
