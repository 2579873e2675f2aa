#include "embree_scene.h"

#include "svolod/baker/memory_budget.h"
#include "svolod/format/split_mix.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

namespace svolod::baker {

void EmbreeScene::CoverageFilter(const RTCFilterFunctionNArguments* args) {
  const auto* self = static_cast<const EmbreeScene*>(args->geometryUserPtr);
  const TriangleMesh& mesh = self->mesh_;
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const std::size_t tri = self->first_ + RTCHitN_primID(args->hit, args->N, i);
    const Material& m =
        mesh.materials[mesh.triangle_materials.empty() ? 0 : mesh.triangle_materials[tri]];
    if (!HasCoverage(m)) continue;
    float alpha = m.alpha;
    if (!m.textures.alpha.empty() && self->textures_ && !mesh.corner_uvs.empty()) {
      const float u = RTCHitN_u(args->hit, args->N, i), v = RTCHitN_v(args->hit, args->N, i);
      const float w = 1 - u - v;
      const Vec2f &a = mesh.corner_uvs[3 * tri], &b = mesh.corner_uvs[3 * tri + 1],
                  &c = mesh.corner_uvs[3 * tri + 2];
      try {
        alpha *= self->textures_->LookupAlpha(m.textures.alpha, w * a[0] + u * b[0] + v * c[0],
                                              w * a[1] + u * b[1] + v * c[1], 0,
                                              m.textures.alpha_from_first_channel);
      } catch (const std::exception&) {
        // Checked before the bake (RequireTextures); a lookup failing here keeps the surface.
      }
    }
    bool covered = alpha >= m.alpha_cutoff;
    if (m.alpha_mode == AlphaMode::kBlend) {
      RTCRayN* r = args->ray;
      const unsigned n = args->N;
      const float ray[6] = {RTCRayN_org_x(r, n, i), RTCRayN_org_y(r, n, i), RTCRayN_org_z(r, n, i),
                            RTCRayN_dir_x(r, n, i), RTCRayN_dir_y(r, n, i), RTCRayN_dir_z(r, n, i)};
      covered = format::CoverageDraw(static_cast<std::uint32_t>(tri), ray) < alpha;
    }
    if (!covered) args->valid[i] = 0;
  }
}

EmbreeScene::EmbreeScene(const TriangleMesh& mesh, TextureCache* textures, std::size_t first,
                         std::size_t count)
    : mesh_(mesh),
      textures_(textures),
      coverage_(std::any_of(mesh.materials.begin(), mesh.materials.end(), HasCoverage)) {
  device_ = rtcNewDevice(nullptr);
  if (!device_) throw std::runtime_error("cannot create an Embree device");
  Rebuild(first, count);
}

void EmbreeScene::Rebuild(std::size_t first, std::size_t count) {
  if (scene_) rtcReleaseScene(scene_);
  scene_ = nullptr;
  first_ = first;
  ReleaseFreedMemory();  // the previous BVH's pages, before the next one is built
  const TriangleMesh& mesh = mesh_;
  scene_ = rtcNewScene(device_);
  // Robust mode: no rays slip between triangles sharing an edge, which would leave holes in the
  // sampled surface. Compact leaves (indices into the shared vertices, below) and the lowest
  // build quality, whatever the size: a bake casts about one ray per triangle, or fewer, so the
  // BVH's build and memory count more than its ray speed. Embree takes a geometry's quality
  // only under a scene of low quality (a two-level BVH), and low selects its Morton builder,
  // much faster to build than the medium quality one for a few percent of ray speed.
  rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_COMPACT);
  rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_LOW);
  RTCGeometry geometry = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
  // The mesh's own arrays, shared rather than copied (a copy was a fifth of the sampling stage's
  // peak on a dense mesh), and with the compact flag
  // Embree's leaves index into them too. The mesh outlives the scene (SampleSixAxes holds both).
  // Embree reads a vertex buffer's last element with a 16-byte load: vertices are shared only
  // where the vector's capacity covers the 4 bytes past its end (BakeTriangleMesh reserves
  // them), else copied into a buffer of Embree's, which pads.
  static_assert(sizeof(Vec3f) == 3 * sizeof(float) &&
                sizeof(mesh.triangles[0]) == 3 * sizeof(unsigned));
  if (mesh.positions.capacity() > mesh.positions.size()) {
    rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                               mesh.positions.data(), 0, sizeof(Vec3f), mesh.positions.size());
  } else {
    auto* vertices = static_cast<float*>(
        rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                sizeof(Vec3f), mesh.positions.size()));
    if (vertices)
      std::memcpy(vertices, mesh.positions.data(), mesh.positions.size() * sizeof(Vec3f));
  }
  rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                             mesh.triangles.data(), first * sizeof(mesh.triangles[0]),
                             sizeof(mesh.triangles[0]), count);
  if (coverage_) {
    rtcSetGeometryUserData(geometry, this);
    rtcSetGeometryIntersectFilterFunction(geometry, CoverageFilter);
    rtcSetGeometryOccludedFilterFunction(geometry, CoverageFilter);
  }
  rtcSetGeometryBuildQuality(geometry, RTC_BUILD_QUALITY_LOW);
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
