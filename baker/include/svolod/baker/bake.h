// One bake job, end to end: import, tessellate and displace, sample from six axes, filter into an
// SVO, write it atomically. `svolod bake` and farm jobs call this; each stage is also a plain
// function of its own header for programs that need only part of it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "svolod/baker/build_svo.h"
#include "svolod/baker/mesh.h"
#include "svolod/baker/sample.h"
#include "svolod/baker/texture_cache.h"
#include "svolod/format/spec.h"

namespace svolod::baker {

// What sampling and filtering need besides the mesh: the options of a bake after its
// tessellation stage, which scene groups (scene/group_bake.h) set on their own.
struct MeshBakeOptions {
  // Voxels across the mesh's largest extent, 1 to 2^format::kMaxDepth (FitRootCube: the octree
  // is the next power of two, its root cube padded).
  std::uint32_t vres = 256;
  format::Distribution distribution = format::Distribution::kVmf;
  bool contours = true;
  std::uint32_t samples_per_voxel = 4;
  SamplingMode sampling = SamplingMode::kFirstHit;
  std::uint64_t seed = 0;
};

struct BakeOptions {
  std::filesystem::path input;
  std::filesystem::path output;
  MeshBakeOptions mesh;   // sampling and filtering
  int subdiv_level = -1;  // -1: auto, micro-edges about half a voxel, never finer
  int max_subdiv_level = 6;
  std::string displace_map;  // applied to every material; empty: the materials' own
  float displace_scale = 1, displace_bias = 0;
  std::filesystem::path material_file;  // JSON materials (import.h), optional
  bool allow_nonmanifold = false;
};

struct BakeSummary {
  // Seconds per stage.
  double load_s = 0, tessellate_s = 0, bvh_s = 0, rays_s = 0, filter_s = 0, write_s = 0;
  std::uint32_t vres = 0;
  std::size_t cage_faces = 0;
  int subdiv_level = 0;
  const char* subdiv_scheme = "";
  std::size_t triangles = 0;
  std::uint64_t mesh_bytes = 0;    // the tessellated mesh's arrays
  std::uint64_t sample_bytes = 0;  // the samples' array
  std::uint64_t rays = 0, samples = 0;
  std::uint64_t voxels = 0, inner_nodes = 0;
  BrdfClusterReport brdf;
  std::uint64_t file_bytes = 0;
  std::vector<std::string> warnings;
};

// Stage names and progress within the stage (0..1), for a progress bar.
using BakeProgress = std::function<void(const char* stage, double fraction)>;

// Throws InputError (bad input, naming the file), format::IoError (the output cannot be written;
// no partial file is left) or std::runtime_error.
BakeSummary Bake(const BakeOptions& options, const BakeProgress& progress = {});

// The bake's last stages on a mesh already tessellated, in the space the SVO is to live in:
// sample from six axes, filter into an octree whose root cube encloses the mesh, serialize. Bake
// calls it; so do scene groups (many instances merged into one mesh, scene/bake_cache.h).
// `metadata` makes the METADATA section from the filled summary. `what` names the input in
// errors. Fills summary's bvh/rays/filter times, rays, samples, voxels and clustering; throws
// InputError when no ray hits the mesh. The mesh is taken by value and its geometry released
// once sampled, before the filter's arrays grow (about 0.6 GB for 17.8M triangles).
std::vector<std::byte> BakeTriangleMesh(
    TriangleMesh mesh, TextureCache& textures, const MeshBakeOptions& options,
    const std::string& what, BakeSummary& summary,
    const std::function<std::string(const BakeSummary&)>& metadata,
    const BakeProgress& progress = {});

// The revision of what a bake makes of the same inputs and options. Bumped whenever
// tessellation, sampling or filtering change their output, so that content-addressed caches
// (scene/bake_cache.h) miss instead of serving bakes of the old code. What each revision
// changed is listed in the README ("Bake revisions").
inline constexpr int kBakeRevision = 12;

// The bake parameters and source hashes recorded in the file's METADATA section (and used by
// content-addressed caches): the same inputs and options give the same string.
std::string BakeMetadata(const BakeOptions& options, const BakeSummary& summary);

}  // namespace svolod::baker
