// From a loaded scene and a camera to a RenderScene, the paper's pipeline on scene load: flatten
// the node tree into instances, select LOD groups (lod_selection.h), bake each group lazily
// through the content-addressed cache (bake_cache.h, in parallel), and add the SVOs and the
// remaining triangles to one Embree scene. The triangles a group replaces are never tessellated
// for rendering.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "svolod/baker/bake.h"
#include "svolod/runtime/disney_brdf.h"
#include "svolod/runtime/render_scene.h"
#include "svolod/scene/lod_selection.h"
#include "svolod/scene/lowpoly_group.h"
#include "svolod/scene/scene.h"

namespace svolod::scene {

struct BakePlan;  // group_bake.h

struct PrepareOptions {
  LodSettings lod;
  runtime::Camera camera;
  int width = 640, height = 480;    // the image the LOD is selected for (Eq. 1's ray diameter)
  std::filesystem::path cache_dir;  // empty: DefaultCacheDir()
  // Sampling and filtering of group bakes; vres comes from each group.
  baker::MeshBakeOptions bake;
  // Beyond the paper: a group renders as its SVO only when the SVO takes at most this fraction
  // of its triangles' memory; otherwise (unless its lod is "always") as triangles after all, the
  // bake staying cached. Eq. (2) passes any group whose vres is within lambda vmax, including
  // low-poly objects near the camera, whose SVO is nearly as large as their triangles: such a
  // group buys little memory for its LOD error and is slower to trace than its few triangles.
  // 1: only an SVO larger than its triangles is refused; infinity: the paper's selection.
  double max_svo_fraction = kDefaultMaxSvoFraction;
  // Hybrid selection (lowpoly_group.h): a group may also render as a low-poly of its triangles
  // whose meshoptimizer error is at most lowpoly_voxel_error of its voxel extent, when that takes
  // less memory than its SVO. Off (the default): the paper's choice of SVO or triangles. Opt-in
  // because meshoptimizer's estimate does not tell which of the two is more accurate (README,
  // "Hybrid selection").
  bool hybrid = false;
  double lowpoly_voxel_error = kDefaultLowpolyVoxelError;
};

struct GroupReport {
  std::string name;  // the logical node it replaces, or "<parent>/{a, b, ...}" for aggregates
  std::size_t instances = 0;
  std::uint64_t triangles_replaced = 0;
  double vres = 0, lambda = 0;
  std::uint32_t bake_vres = 0;
  double voxel_extent = 0;  // GroupBake::voxel_extent
  bool offscreen = false, forced = false;
  std::string key;  // content address
  std::filesystem::path file;
  bool cache_hit = false;
  double bake_s = 0;  // 0 for a hit
  std::uint64_t file_bytes = 0;
  bool bake_failed = false;        // the bake refused the group (a warning says why), now or
                                   // before (BakeCache::FindRefusal)
  bool bake_skipped = false;       // not baked: even its fewest voxels outweigh its triangles
  bool kept_as_triangles = false;  // kind kTriangles: no LOD saved enough memory
  int svo_index = -1;              // SceneHit::svo_index of its hits; -1 unless an SVO
  // Hybrid selection: what it renders as, and its low-poly (when hybrid selection is on).
  GroupKind kind = GroupKind::kTriangles;
  std::string lowpoly_key;
  std::filesystem::path lowpoly_file;  // empty: none
  bool lowpoly_cache_hit = false;
  std::uint64_t lowpoly_triangles = 0;
  double lowpoly_error = 0;  // meshoptimizer's estimate, world units
  int lowpoly_index = -1;    // SceneHit::lowpoly_index of its hits; -1 unless a low-poly
};

struct PreparedScene {
  std::unique_ptr<runtime::RenderScene> render;
  std::vector<GroupReport> groups;
  std::size_t instances = 0;
  std::uint64_t triangles = 0;                   // rendered as triangles, low-poly ones included
  std::uint64_t triangles_replaced = 0;          // by the groups' LODs (kept_as_triangles excluded)
  std::size_t lowpoly_groups = 0;                // of the groups, those rendered as low-poly
  std::uint64_t lowpoly_triangles = 0;           // their triangles
  std::size_t cache_hits = 0, cache_misses = 0;  // misses: the groups baked
  std::size_t bakes_skipped = 0;                 // groups not baked (GroupReport::bake_skipped)
  double select_s = 0, bake_s = 0, tessellate_s = 0, build_s = 0;  // wall-clock per stage
  std::vector<std::string> warnings;
};

// progress(stage, fraction) with stage "bake" or "tessellate". Throws baker::InputError for
// assets that cannot be used, format::IoError when the cache cannot be written.
// `plan`, when given, is PlanGroupBakes(scene, options), made already (for a memory estimate).
PreparedScene PrepareScene(const Scene& scene, const PrepareOptions& options,
                           const std::function<void(const char*, double)>& progress = {},
                           const BakePlan* plan = nullptr);

// The renderer's material for a scene material.
runtime::DisneyMaterial RuntimeMaterial(const baker::Material& material, Vec3f emission);

// A tessellated mesh as RenderScene::AddTriangles and AddTriangleMesh take it (the triangles and
// triangle_materials arrays are the TriangleMesh's own): positions, normals and corner UVs in the
// runtime's types, and per material its DisneyMaterial with emission[i] (materials beyond
// emission.size() emit their own baker::Material::emission) and its texture paths.
struct RuntimeMesh {
  std::vector<Vec3f> positions, normals;
  std::vector<Vec2f> corner_uvs;
  std::vector<runtime::DisneyMaterial> materials;
  std::vector<runtime::DisneyTextures> textures;
};
RuntimeMesh ToRuntimeMesh(const baker::TriangleMesh& mesh, std::span<const Vec3f> emission = {});

// "Model no more than the image needs", for geometry rendered as triangles: the subdivision
// level whose micro-edges are about one pixel footprint (Eq. 1's ray diameter) at the point of
// `world_bounds` nearest the eye, in object units (`object_to_world_scale` converts), never finer
// (baker::ChooseSubdivLevel, so a cage already finer renders as it is), at most max_level. The
// eye inside the bounds gets max_level.
int PixelSubdivLevel(const baker::PolyMesh& cage, const LodView& view, const Box3d& world_bounds,
                     double object_to_world_scale, int max_level);
// The same for a cage whose baker::MedianEdgeLength is known (MeshAsset::median_edge_length).
int PixelSubdivLevel(double median_edge_length, const LodView& view, const Box3d& world_bounds,
                     double object_to_world_scale, int max_level);

// The cache key of a group bake: the cages (geometry, UVs, creases), their materials and the
// bytes of every texture they read, each instance's transform and subdivision level, the bake
// parameters and the svolod and format versions.
std::string GroupKey(const Scene& scene, const std::vector<Instance>& instances,
                     const std::vector<int>& group_items, const std::vector<int>& levels,
                     const baker::MeshBakeOptions& bake);

}  // namespace svolod::scene
