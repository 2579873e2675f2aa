// One Embree scene holding triangle meshes and baked SVOs side by side: each SVO is an Embree
// user geometry (bounds, intersect and occluded callbacks over the mapped file), instanced with
// a transform, so camera, bounce and shadow rays go through both (the paper's Section 7 setup).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "svolod/runtime/disney_brdf.h"
#include "svolod/runtime/math.h"
#include "svolod/runtime/svo_object.h"

namespace svolod::runtime {

// A ray with its cone (footprint width at distance t: width + t * spread).
struct SceneRay {
  Vec3f origin, direction;  // direction of unit length
  float tmin = 0, tmax = 1e30f;
  float width = 0, spread = 0;
  // Spawned at an SVO hit (a bounce or shadow ray): SVO slabs next to the origin whose layer
  // holds it are not hit (svo_object.h, Ray::leaves_surface).
  bool leaves_surface = false;
};

// What shading needs at the nearest hit, in world space.
struct SceneHit {
  float t = 0;
  Vec3f p;
  Vec3f n_geom;   // oriented as authored (triangles: counter-clockwise front; SVO: n_geom)
  Vec3f n_shade;  // triangles: interpolated normal; SVOs: n_geom (sample the distribution)
  DisneyMaterial material;
  bool svo = false;
  int svo_index = -1;      // SVO hits: which AddSvo call (0, 1, ...) the hit belongs to
  int lowpoly_index = -1;  // triangle hits: AddTriangles' lowpoly_index (the group view's tag)
  // SVO hits: the normal distribution to draw n_shade from, and the offset rule inputs.
  format::Distribution distribution = format::Distribution::kVmf;
  std::array<float, 6> normal_params{};
  float node_size = 0;    // world units
  float exit_offset = 0;  // world units along n_geom to the slab's far plane
  Vec3f n_geom_object;    // n_geom in the SVO's object space, where its distribution lives
  const Transform* to_world = nullptr;  // null: the SVO is in world space
  int emitter = -1;  // emissive triangles: the index in the scene's light list (EmitterPdfArea)
};

// The shading normal a hit shows, in world space: a triangle's n_shade; at an SVO hit one drawn
// from the voxel's normal distribution (the paper's Section 5.3) with the uniforms u (the Gauss
// uses all three, vMF and ellipse u.x and u.y).
Vec3f SampleHitNormal(const SceneHit& hit, Vec3f u);

// A point drawn on the scene's emissive triangles (RenderScene::SampleEmitter).
struct EmitterSample {
  Vec3f p;             // world space
  Vec3f n;             // the triangle's unit geometric normal (either side: emission is two-sided)
  Vec3f emission;      // radiance leaving p (DisneyMaterial::emission)
  float pdf_area = 0;  // density of p per unit area: P(triangle) / area(triangle)
};

struct SceneMemory {
  std::uint64_t triangle_bytes = 0;  // vertex and index arrays plus Embree's BVH (its monitor)
  std::uint64_t svo_bytes = 0;       // mapped .svo files, less their BRDF tables
  // Per-triangle material tables and the SVOs' BRDF tables (the paper's Table 2 split).
  std::uint64_t material_bytes = 0;
};

class RenderScene {
 public:
  RenderScene();
  ~RenderScene();
  RenderScene(const RenderScene&) = delete;
  RenderScene& operator=(const RenderScene&) = delete;

  // normals may be empty (flat shading); triangle_materials may be empty (all material 0).
  // corner_uvs: 3 per triangle (face-varying), or empty (untextured). textures: parallel to
  // materials, or empty (none). With both, Intersect looks the material's textures up at the
  // hit's interpolated UV, filtered over the ray cone's footprint, in the order the baker applies
  // them (base_color, metallic_roughness, roughness, metallic), and clamps the results to [0, 1].
  // Files that cannot be read, and failed lookups, keep the material's constants.
  // lowpoly_index, when not -1, tags the triangles as a LOD group's low-poly (SceneHit).
  void AddTriangles(std::span<const Vec3f> positions, std::span<const Vec3f> normals,
                    std::span<const std::array<std::uint32_t, 3>> triangles,
                    std::span<const std::uint32_t> triangle_materials,
                    std::span<const DisneyMaterial> materials, const Transform& to_world,
                    std::span<const Vec2f> corner_uvs = {},
                    std::span<const DisneyTextures> textures = {}, int lowpoly_index = -1);
  // A triangle mesh in object space that several instances share (Embree instancing: one BVH
  // for all of them). Same arguments as AddTriangles less the transform; returns the handle for
  // AddTriangleInstance. Emissive materials do not join the light list here: meshes that emit
  // belong in AddTriangles, whose world-space triangles light sampling needs.
  int AddTriangleMesh(std::span<const Vec3f> positions, std::span<const Vec3f> normals,
                      std::span<const std::array<std::uint32_t, 3>> triangles,
                      std::span<const std::uint32_t> triangle_materials,
                      std::span<const DisneyMaterial> materials,
                      std::span<const Vec2f> corner_uvs = {},
                      std::span<const DisneyTextures> textures = {});
  void AddTriangleInstance(int mesh, const Transform& to_world);
  void AddSvo(std::shared_ptr<const SvoObject> svo, const Transform& to_world);
  // Builds the acceleration structure, and the light list: every triangle whose material has
  // emission of positive luminance, chosen with probability proportional to its power
  // (area x luminance of the emission, pbrt's power light sampler, PBR 4th ed. Section 12.6.2).
  void Commit();

  std::optional<SceneHit> Intersect(const SceneRay& ray) const;
  bool Occluded(const SceneRay& ray) const;

  // Light sampling of the emissive triangles (none before Commit()). SampleEmitter picks a
  // triangle with u_choice and a uniform point on it with u (both in [0, 1)); nullopt when the
  // light list is empty. EmitterPdfArea is SampleEmitter's density per area at a hit (0 for a
  // hit on no light), for the MIS weight of a BRDF-sampled ray that hits an emitter.
  std::size_t emitter_count() const;
  std::optional<EmitterSample> SampleEmitter(float u_choice, Vec2f u) const;
  float EmitterPdfArea(const SceneHit& hit) const;

  Vec3f bounds_min() const;
  Vec3f bounds_max() const;
  SceneMemory memory() const;
  std::uint64_t triangle_count() const;  // as rendered: a shared mesh once per instance

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace svolod::runtime
