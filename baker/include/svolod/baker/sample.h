// Six-axis ray sampling of a triangle mesh with Embree, the paper's Section 5: orthographic grids
// of rays cast perpendicular into each of the six faces of the root cube, a few jittered rays per
// voxel face. First hits only (the paper) discard what no axis sees, which also keeps colours of
// nearby surfaces apart; every hit along each ray is the documented alternative for cavities.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string_view>
#include <vector>

#include "svolod/baker/mesh.h"
#include "svolod/format/split_mix.h"

namespace svolod::baker {

class TextureCache;

enum class SamplingMode { kFirstHit, kAllHits };

// "first-hit" / "all-hits", the names the command line and the bake metadata use.
std::string_view SamplingModeName(SamplingMode mode);
// false (and *out unchanged) for any other name.
bool ParseSamplingMode(std::string_view name, SamplingMode* out);

struct SampleOptions {
  std::uint32_t vres = 256;
  Vec3f root_min{0, 0, 0};
  float root_size = 1;
  std::uint32_t samples_per_voxel = 4;  // rays per voxel face; rounded up to a square n x n
  SamplingMode mode = SamplingMode::kFirstHit;
  std::uint64_t seed = 0;  // jitter; the same seed gives the same samples on any thread count
  // false: cast the same rays but only count the hits, no shading or storing: Embree's raw
  // throughput on exactly these rays, which benchmarks compare the sampling stage against.
  bool record_hits = true;
  // Embree BVHs built one after another over parts of the mesh, each ray keeping its nearest
  // hit of all: the peak holds one part's BVH. 0 picks: one part, or for a first-hit bake of a
  // mesh of more than 2^18 triangles and four times more triangles than rays (a dense scan at a
  // low vres) the fewest parts whose BVH builds each take less memory than the mesh. 1 or more
  // forces that many (all-hits bakes always use one).
  std::uint32_t bvh_parts = 0;
};

// What one ray hit: position p, the micro-triangle's geometric normal n_geom (as wound), the
// shading normal n_shade (interpolated, normal-mapped, turned to n_geom's side), UV and material.
struct SurfaceSample {
  Vec3f p;
  Vec3f n_geom;
  Vec3f n_shade;
  Vec2f uv;
  float uv_footprint;  // width in UV space of the surface this sample stands for
  std::uint32_t material;
};

// The root cube a bake samples in, for voxels of 1 / vres of the bounds' largest extent (padded
// so that no sample sits on a far face of the voxels): any vres from 1 to 2^format::kMaxDepth,
// not only a power of two. The octree's resolution options.vres is the power of two at or above
// vres, and the root cube grows by that over vres, its surplus beyond the bounds' far corner: the
// voxels are exactly the size asked for, and the empty space costs no voxel (the paper's Eq. 1-2
// ask for vres; rounding it up to a power of two gave about 2.2x the voxels). The cube starts
// where a cube of the padded extent centred on the bounds would. root_size is 0 for bounds
// without extent.
void FitRootCube(const Box3f& bounds, std::uint32_t vres, SampleOptions& options);

// The smallest power of two >= v, at most 2^format::kMaxDepth: the octree resolution that holds
// voxels of 1 / v of an extent (FitRootCube).
std::uint32_t PowerOfTwoAtLeast(std::uint32_t v);

// The fewest leaf voxels a first-hit bake with these options can give the mesh, counted before
// any work: along each axis, the voxel columns whose whole face one triangle's projection covers.
// Every ray cast into such a column hits, so it holds at least one voxel; the axis that counts
// most is the bound. Stops counting once it reaches stop_at, which keeps a bound that only has to
// beat a threshold cheap.
std::uint64_t LeafVoxelLowerBound(const TriangleMesh& mesh, const SampleOptions& options,
                                  std::uint64_t stop_at);

// The rays SampleSixAxes casts for a mesh with these bounds (one per grid cell its bounds'
// projection overlaps, on each of the six faces): a first-hit bake stores at most one sample
// per ray, so this bounds its memory before any work.
std::uint64_t SixAxisRayCount(const Box3f& bounds, const SampleOptions& options);

// The voxel holding t, a coordinate in voxels along one axis of a grid of vres, clamped to the
// grid.
inline std::uint32_t CellAt(double t, std::uint32_t vres) {
  return static_cast<std::uint32_t>(std::clamp(std::floor(t), 0.0, static_cast<double>(vres - 1)));
}

// The voxel, along one axis, of coordinate x in a grid of vres voxels of edge `voxel` from
// root_min: how samples are binned (build_svo.cpp) and first hits placed.
inline std::uint32_t CellAlong(float x, float root_min, double voxel, std::uint32_t vres) {
  return CellAt((x - root_min) / voxel, vres);
}

// Where in its grid cell (i, j) the ray of face f (axis f / 2, towards +axis for even f) runs:
// fractions in [0, 1) of a cell along the face's transverse axes b = (axis + 1) % 3 and
// c = (axis + 2) % 3, a hash of the seed and the ray alone.
inline std::array<float, 2> RayJitter(std::uint64_t seed, int face, std::uint32_t i,
                                      std::uint32_t j) {
  const std::uint64_t id =
      format::SplitMix64(seed ^ (std::uint64_t(face) << 58) ^ (std::uint64_t(i) << 29) ^ j);
  return {format::UnitFloat(id), format::UnitFloat(format::SplitMix64(id))};
}

// Where each ray's first hit lies, for coverage (build_svo.h): one code per ray of the six faces.
// Face f (axis f / 2, towards +axis for even f) has rays over the cells [lo, hi] of its two
// transverse axes b = (axis + 1) % 3 and c = (axis + 2) % 3, n x n cells per voxel face; the ray
// of cells (i, j) is ray face_first[f] + (i - lo[b]) * (hi[c] - lo[c] + 1) + (j - lo[c]).
struct FirstHits {
  static constexpr std::uint32_t kMiss = 0x7FFFFFFFu;  // the ray hit nothing
  // Set where the ray enters a solid: it first hits a component (mesh_components.h) whose far
  // side, as an opposite ray of the same or a neighbouring cell first hits it, lies more than a
  // voxel beyond, and the component is closed or both rays meet its front; or it meets a closed
  // component's front and, gone on from there, nothing within a voxel.
  static constexpr std::uint32_t kEntersSolid = 1u << 31;
  std::uint32_t n = 1;     // rays per voxel side
  std::uint64_t seed = 0;  // SampleOptions::seed: the rays' jitter (RayJitter)
  std::uint32_t lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  std::uint64_t face_first[7] = {};
  // Per ray: the voxel along its axis holding its first hit (CellAlong), or kMiss; | kEntersSolid.
  std::vector<std::uint32_t> codes;
  bool empty() const { return codes.empty(); }
};

struct SampleSet {
  std::vector<SurfaceSample> samples;  // in a fixed order: axis, direction, row, column, hit
  FirstHits first_hits;                // when SampleOptions::record_hits
  std::uint64_t rays = 0;
  std::uint64_t hits = 0;
  float sample_spacing = 0;     // distance between neighbouring rays
  std::uint32_t bvh_parts = 1;  // Embree BVHs built (SampleOptions::bvh_parts)
  double bvh_seconds = 0;       // building Embree's BVH
  double ray_seconds = 0;       // casting and shading the rays
};

// Progress: called with the fraction of rays cast so far (from several threads, serialized).
using ProgressCallback = std::function<void(double fraction)>;

// Casts the rays. `textures` serves normal maps (may be null when no material has one).
SampleSet SampleSixAxes(const TriangleMesh& mesh, const SampleOptions& options,
                        TextureCache* textures, const ProgressCallback& progress = {});

}  // namespace svolod::baker
