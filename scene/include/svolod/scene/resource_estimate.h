// What a bake or a render will cost, predicted from a plan before any tessellation or bake: a
// farm task asks for the memory its bake needs (farm/), and a render refuses at once, with the
// lambda that would fit, what the machine cannot hold, rather than running until the kernel kills
// it. Each constant is fitted to peak resident memory and times measured on this project's
// scenes (README: "farm", "production scale"), erring high.
#pragma once

#include <cstdint>
#include <optional>

#include "svolod/scene/group_bake.h"
#include "svolod/scene/prepare.h"
#include "svolod/scene/scene.h"

namespace svolod::scene {

// A svolod process before any work: its libraries and Embree's and oneTBB's arenas (a farm job
// of a few triangles peaks at 129 MiB).
inline constexpr std::uint64_t kProcessBytes = std::uint64_t{160} << 20;

struct GroupBakeEstimate {
  double leaf_voxels = 0;        // EstimateLeafVoxels on the group's area
  std::uint64_t bytes = 0;       // the bake's arrays at their peak, beyond kProcessBytes
  double seconds = 0;            // on one core
  std::uint64_t file_bytes = 0;  // the .svo it writes, all levels
};

// The group's bake, from its tessellated triangle count and its instances' cage area.
GroupBakeEstimate EstimateGroupBake(const Scene& scene, const BakePlan& plan, std::size_t group);

// Leaf voxels of a bake of a surface of `area` (world units squared) into voxels of edge
// `voxel`: a plane crosses about 1.5 voxels per voxel face of its area over all orientations, at
// most vres^3.
double EstimateLeafVoxels(double area, double voxel, std::uint32_t vres);

// The cage's surface area, its polygons as fans: the limit surface of a smooth cage has about the
// same, and tessellation does not change it.
double CageArea(const baker::PolyMesh& cage);

// The bytes a cage's arrays hold: what importing it on demand adds to the process.
std::uint64_t CageBytes(const baker::PolyMesh& cage);

struct RenderMemoryEstimate {
  std::uint64_t triangles = 0;       // tessellated for rendering; an instanced mesh counts once
  std::uint64_t triangle_bytes = 0;  // theirs while the scene is built: the tessellation, the
                                     // runtime's copies and Embree's BVH
  std::uint64_t bake_bytes = 0;      // the bakes not in the cache, as many at once as cores
  std::uint64_t svo_bytes = 0;       // the groups' files: their sizes when cached, else estimated
  // The cages loaded on demand (CageHandle) and not held now that the bakes and the triangles
  // need: PrepareScene imports them and holds them until the render scene is built.
  std::uint64_t cage_bytes = 0;
  std::size_t groups = 0, bakes = 0;
  // The process before tessellation: kProcessBytes, or what a caller measured with the scene
  // loaded (its cages, their textures' cache).
  std::uint64_t process_bytes = kProcessBytes;
  // What must fit in memory. The SVO files are mapped and read on demand, so their pages come and
  // go under a memory limit: a render whose files exceed it still completes.
  std::uint64_t resident_bytes() const {
    return process_bytes + cage_bytes + triangle_bytes + bake_bytes;
  }
};

// From the selection PrepareScene makes for these options (`plan`, PlanGroupBakes) and the cache
// options.cache_dir.
RenderMemoryEstimate EstimateRenderMemory(const Scene& scene, const BakePlan& plan,
                                          const PrepareOptions& options,
                                          std::uint64_t process_bytes = kProcessBytes);

// The smallest lambda at or above options.lod.lambda (within about 5%) whose resident_bytes plus
// `extra_bytes` fits `budget`, or nullopt when even a huge lambda does not (what stays triangles
// whatever lambda is, lod "never" and emissive meshes, is too large).
std::optional<double> SmallestFittingLambda(const Scene& scene, const PrepareOptions& options,
                                            std::uint64_t budget, std::uint64_t extra_bytes,
                                            std::uint64_t process_bytes = kProcessBytes);

}  // namespace svolod::scene
