// One LOD group's bake as a unit of work of its own: what PrepareScene runs for every group it
// does not find in the bake cache, and what a farm job (svolod farm, farm/) runs alone in its own
// process. Planning is the paper's selection (Section 4) and each group's content address;
// baking is the merge of the group's instances into world space, the memory test of
// PrepareOptions::max_svo_fraction and the bake.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "svolod/baker/bake.h"
#include "svolod/baker/texture_cache.h"
#include "svolod/scene/lod_selection.h"
#include "svolod/scene/prepare.h"
#include "svolod/scene/scene.h"

namespace svolod::scene {

struct GroupBake {
  std::string name;        // GroupReport::name
  std::vector<int> items;  // indices into BakePlan::instances
  // Each item's level in the bake: half a voxel, never finer than its triangles' in this view.
  std::vector<int> levels;
  std::vector<int> triangle_levels;      // each item's as triangles in this view (TriangleLevel)
  baker::MeshBakeOptions bake;           // vres: the group's bake_vres
  std::string key;                       // the content address, GroupKey
  std::uint64_t triangles_replaced = 0;  // what the group's triangles cost at the view's level
  std::uint64_t triangles_baked = 0;     // what the bake merges, at `levels`
  double vres = 0, lambda = 0;
  double voxel_extent = 0;  // world units: the group box's extent over bake.vres
  bool offscreen = false, forced = false;
  // Hybrid selection (lowpoly_group.h), when on and the group is not forced: the low-poly's
  // error bound (world units) and content address; else 0 and empty.
  double lowpoly_target_error = 0;
  std::string lowpoly_key;
};

struct BakePlan {
  std::vector<Instance> instances;  // FlattenInstances
  LodSelection selection;
  std::vector<GroupBake> groups;  // one per selection.groups, in its order
};

// Flattens, selects and addresses: no tessellation and no bake.
BakePlan PlanGroupBakes(const Scene& scene, const PrepareOptions& options);

// A mesh asset tessellated for a bake at `level` (non-manifold cages allowed: a scene renders
// what is there); `warning` (when given) gets what the tessellation reported, naming the file.
baker::TriangleMesh TessellateAsset(const MeshAsset& asset, int level,
                                    baker::TextureCache& textures, std::string* warning);

// The group's instances in world space, in one mesh: mesh_at(mesh, level) gives each instance's
// tessellation (PrepareScene shares one between the groups that use it).
baker::TriangleMesh MergeGroup(
    const std::vector<Instance>& instances, const GroupBake& group,
    const std::function<const baker::TriangleMesh&(int mesh, int level)>& mesh_at);

enum class GroupBakeOutcome {
  kBaked,
  kSkipped,  // even its fewest voxels outweigh its triangles (max_svo_fraction): not baked
  kRefused,  // the baker refused the group (no extent, nothing any axis sees): `message` says why
};

struct GroupBakeResult {
  GroupBakeOutcome outcome = GroupBakeOutcome::kBaked;
  std::vector<std::byte> bytes;  // the .svo file, when baked
  std::string message;
  baker::BakeSummary summary;
};

// Bakes the merged group. A forced group (lod "always") is never skipped. Throws what the baker
// throws besides InputError (format::IoError, std::bad_alloc).
GroupBakeResult BakeMergedGroup(const Scene& scene, const GroupBake& group,
                                baker::TriangleMesh merged, double max_svo_fraction,
                                baker::TextureCache& textures);

}  // namespace svolod::scene
