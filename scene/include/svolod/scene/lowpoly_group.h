// Hybrid selection, beyond the paper, in the spirit of hybrid mesh-volume LOD (Loubet and Neyret
// 2017): a group that passes Eq. (2) renders as whichever of three takes the least memory within
// the error lambda allows: its SVO, a meshoptimizer low-poly of its triangles, or the triangles
// themselves. Both LODs' errors are predicted without rendering: the SVO's is its voxel extent
// (lambda pixels, by Eq. 1-2), the low-poly's is meshoptimizer's own error estimate, and the
// low-poly is simplified as far as that estimate stays within lowpoly_voxel_error voxel extents
// (calibrated against `svolod bench`, README "Hybrid selection"). The low-poly is cached by key
// beside the SVOs (<key>.lowpoly), so a warm render neither tessellates nor simplifies it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "svolod/baker/mesh.h"

namespace svolod::scene {

struct GroupBake;  // group_bake.h
struct Instance;   // scene.h
struct Scene;

enum class GroupKind { kSvo, kLowpoly, kTriangles };
const char* GroupKindName(GroupKind kind);  // "svo", "lowpoly", "triangles"

// What a group may render as, in the memory each takes (PrepareScene's measure: file bytes for
// an SVO, kTriangleBytes a triangle), absent when there is none.
struct GroupCandidates {
  std::optional<std::uint64_t> svo_bytes, lowpoly_bytes;
  std::uint64_t triangle_bytes = 0;  // the triangles the group replaces
  double max_svo_fraction = 0.5;     // a LOD must take at most this fraction of triangle_bytes
  bool forced = false;               // lod "always": its SVO whenever there is one
};
// The least memory among the LODs within max_svo_fraction of the triangles, else the triangles.
// A tie goes to the SVO, the paper's LOD.
GroupKind ChooseGroupKind(const GroupCandidates& c);

// The low-poly's error bound in world units: lowpoly_voxel_error of the group's voxel extent.
double LowpolyTargetError(const GroupBake& group, double lowpoly_voxel_error);

// The content address of a group's low-poly: the group's bake key (its cages and transforms),
// the levels it is simplified from (GroupBake::triangle_levels) and the error bound.
std::string LowpolyKey(const GroupBake& group, double target_error);

// The fewest triangles of `merged` (world space) within target_error (baker::SimplifyMesh).
// `error` gets meshoptimizer's estimate of what it reached, world units. Empty (no low-poly)
// when the simplification lost more than a tenth of the surface area: parts vanished.
baker::TriangleMesh SimplifyGroup(const baker::TriangleMesh& merged, double target_error,
                                  float* error);

// The materials a group's merged mesh indexes (MergeGroup's order: each instance's cage
// materials in turn), which the low-poly file does not repeat.
std::vector<baker::Material> GroupMaterials(const Scene& scene,
                                            const std::vector<Instance>& instances,
                                            const GroupBake& group);

// The low-poly cache file: a header, then the arrays, little-endian as the host writes them
// (the bake cache is per machine architecture, as its SVOs are).
//
//   offset  size  field
//   0       8     magic "SVOLPOLY"
//   8       4     version (kLowpolyFileVersion)
//   12      4     flags: bit 0 normals, bit 1 corner UVs
//   16      8     vertex_count V
//   24      8     triangle_count T
//   32      4     material_count (the group's, GroupMaterials)
//   36      4     error (float, world units)
//   40      32    XXH3-128 of everything after the header, hex
//   72      12 V  positions (float x 3); then normals (12 V, flag bit 0); then triangles (12 T,
//                 u32 x 3); then triangle materials (4 T); then corner UVs (24 T, flag bit 1)
inline constexpr std::uint32_t kLowpolyFileVersion = 1;

struct LowpolyInfo {
  std::uint64_t vertices = 0, triangles = 0;
  std::uint32_t materials = 0;
  float error = 0;
};

// A cache file's bytes; throws format::IoError naming it when it cannot be read.
std::vector<std::byte> ReadLowpolyFile(const std::filesystem::path& path);

std::vector<std::byte> EncodeLowpoly(const baker::TriangleMesh& low, float error);
// Checks the header, the size, the checksum and every index; throws format::FormatError naming
// `path` and the problem.
LowpolyInfo CheckLowpoly(std::span<const std::byte> bytes, const std::filesystem::path& path);
// The header of a cache file alone (its counts, unchecked), for the memory estimate; nullopt
// when there is no such file or it is not a low-poly file.
std::optional<LowpolyInfo> PeekLowpoly(const std::filesystem::path& path);
// The checked file's mesh with `materials` (whose count must be the file's).
baker::TriangleMesh DecodeLowpoly(std::span<const std::byte> bytes,
                                  std::vector<baker::Material> materials,
                                  const std::filesystem::path& path);

}  // namespace svolod::scene
