#include "svolod/scene/resource_estimate.h"

#include <oneapi/tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "scene_internal.h"
#include "svolod/baker/tessellate.h"
#include "svolod/scene/bake_cache.h"
#include "svolod/scene/lowpoly_group.h"

namespace svolod::scene {

namespace {

// A bake: a triangle costs its tessellated arrays (positions, normals, UVs, indices, materials)
// and its share of Embree's BVH, a leaf voxel its samples, filter arrays and file bytes (fitted to
// `svolod bake --json`'s peak_rss_bytes from 10^2 to 5.5 10^6 triangles and 14 to 3.6 10^6
// voxels). The margin: a farm task killed for its memory costs more than what it leaves unused.
constexpr double kBakeBytesPerTriangle = 100;
constexpr double kBakeBytesPerLeafVoxel = 380;
constexpr double kBakeMargin = 1.5;
constexpr double kVoxelsPerVoxelArea = 1.5;
// A job's own start (manifest, scene, key), a triangle's tessellation, BVH and rays, a voxel's
// samples and filter, on one core.
constexpr double kJobSeconds = 0.05;
constexpr double kSecondsPerTriangle = 0.5e-6;
constexpr double kSecondsPerLeafVoxel = 3e-6;
// An SVO file, all levels, per leaf voxel (`svolod bake --json`'s bytes_per_voxel.total, vMF).
constexpr double kFileBytesPerLeafVoxel = 10;
// A triangle rendered, at the peak of building the scene: the baker's tessellation, the runtime's
// copy and Embree's BVH while it is built; and an instance rendered as triangles, its share of
// the runtime's per-instance tables. Fitted to the peaks beyond the loaded scene of the example
// city (lambda 0 and 1, 1.0M to 3.7M triangles) and of the large and huge presets at lambda 1
// (1.1M triangles in 4,831 instances, 3.0M in 48,414): 207 B and 11 KB.
constexpr double kRenderBytesPerTriangle = 240;
constexpr double kRenderBytesPerInstance = 12 << 10;

double Extent(const Box3d& b) {
  return MaxComponent(b.Diagonal());
}

}  // namespace

double CageArea(const baker::PolyMesh& cage) {
  double area = 0;
  std::size_t first = 0;
  for (const std::uint32_t n : cage.face_sizes) {
    if (first + n > cage.face_vertices.size()) break;
    const auto& p0 = cage.positions[cage.face_vertices[first]];
    for (std::uint32_t k = 1; k + 1 < n; ++k) {
      const auto& p1 = cage.positions[cage.face_vertices[first + k]];
      const auto& p2 = cage.positions[cage.face_vertices[first + k + 1]];
      area += 0.5 * Length(Cross(Cast<double>(p1 - p0), Cast<double>(p2 - p0)));
    }
    first += n;
  }
  return area;
}

std::uint64_t CageBytes(const baker::PolyMesh& cage) {
  const auto bytes = [](const auto& v) { return std::uint64_t{v.capacity()} * sizeof(v[0]); };
  return bytes(cage.positions) + bytes(cage.face_sizes) + bytes(cage.face_vertices) +
         bytes(cage.uvs) + bytes(cage.face_uvs) + bytes(cage.face_materials) + bytes(cage.creases) +
         bytes(cage.corners);
}

double EstimateLeafVoxels(double area, double voxel, std::uint32_t vres) {
  const double all = static_cast<double>(vres) * vres * vres;
  if (!(voxel > 0) || !std::isfinite(area)) return all;
  return std::min(all, kVoxelsPerVoxelArea * area / (voxel * voxel));
}

GroupBakeEstimate EstimateGroupBake(const Scene& scene, const BakePlan& plan, std::size_t group) {
  const GroupBake& g = plan.groups[group];
  double area = 0;
  for (int item : g.items) {
    const Instance& inst = plan.instances[static_cast<std::size_t>(item)];
    const double scale = UniformScale(inst.to_world);
    area += scene.meshes[static_cast<std::size_t>(inst.mesh)].cage_area * scale * scale;
  }
  GroupBakeEstimate e;
  const double voxel = Extent(plan.selection.groups[group].box) / g.bake.vres;
  e.leaf_voxels = EstimateLeafVoxels(area, voxel, g.bake.vres);
  const auto triangles = static_cast<double>(g.triangles_baked);
  e.bytes = static_cast<std::uint64_t>(
      kBakeMargin * (kBakeBytesPerTriangle * triangles + kBakeBytesPerLeafVoxel * e.leaf_voxels));
  e.seconds = kJobSeconds + kSecondsPerTriangle * triangles + kSecondsPerLeafVoxel * e.leaf_voxels;
  e.file_bytes = static_cast<std::uint64_t>(kFileBytesPerLeafVoxel * e.leaf_voxels);
  return e;
}

RenderMemoryEstimate EstimateRenderMemory(const Scene& scene, const BakePlan& plan,
                                          const PrepareOptions& options,
                                          std::uint64_t process_bytes) {
  const LodView view = MakeLodView(options.camera, options.width, options.height);
  RenderMemoryEstimate e;
  e.process_bytes = process_bytes;
  e.groups = plan.groups.size();
  const std::filesystem::path cache_dir =
      options.cache_dir.empty() ? DefaultCacheDir() : options.cache_dir;
  // Groups the baker refused before (BakeCache::FindRefusal) render as triangles.
  std::vector<int> triangle_items = plan.selection.triangle_items;
  std::vector<bool> refused(plan.groups.size(), false);
  for (std::size_t g = 0; g < plan.groups.size(); ++g) {
    std::error_code error;
    refused[g] = std::filesystem::exists(cache_dir / (plan.groups[g].key + ".refused"), error);
    if (refused[g])
      triangle_items.insert(triangle_items.end(), plan.groups[g].items.begin(),
                            plan.groups[g].items.end());
  }
  // Triangles as PrepareScene adds them: a (mesh, level) that two or more instances use is
  // tessellated once and instanced, unless it emits.
  std::map<std::pair<int, int>, std::size_t> uses;
  std::set<int> cages_used;
  for (int item : triangle_items) {
    const Instance& inst = plan.instances[static_cast<std::size_t>(item)];
    ++uses[{inst.mesh,
            TriangleLevel(scene.meshes[static_cast<std::size_t>(inst.mesh)], inst, view)}];
    cages_used.insert(inst.mesh);
  }
  for (const auto& [slot, n] : uses) {
    const MeshAsset& asset = scene.meshes[static_cast<std::size_t>(slot.first)];
    const std::uint64_t t = baker::TessellatedTriangleCount(asset.face_counts, slot.second);
    e.triangles += (n >= 2 && !asset.emissive()) ? t : t * n;
  }
  e.triangle_bytes = static_cast<std::uint64_t>(
      kRenderBytesPerTriangle * static_cast<double>(e.triangles) +
      kRenderBytesPerInstance * static_cast<double>(triangle_items.size()));

  std::vector<std::uint64_t> bake_bytes;
  std::uint64_t lowpoly_triangles = 0;
  for (std::size_t g = 0; g < plan.groups.size(); ++g) {
    if (refused[g]) continue;  // counted as triangles already, the most a low-poly of it takes
    const GroupBake& group = plan.groups[g];
    const std::filesystem::path file = cache_dir / (group.key + ".svo");
    std::error_code error;
    std::uint64_t svo_bytes = std::filesystem::file_size(file, error);
    const bool bakes = static_cast<bool>(error);
    if (bakes) {
      const GroupBakeEstimate bake = EstimateGroupBake(scene, plan, g);
      svo_bytes = bake.file_bytes;
      bake_bytes.push_back(bake.bytes);
      ++e.bakes;
    }
    // The hybrid selection's choice as PrepareScene makes it, where the low-poly is cached;
    // where it is not, the largest low-poly it could choose (one within the SVO's bytes and the
    // memory fraction).
    GroupCandidates c;
    c.svo_bytes = svo_bytes;
    c.triangle_bytes = group.triangles_replaced * kTriangleBytes;
    c.max_svo_fraction = options.max_svo_fraction;
    c.forced = group.forced;
    std::uint64_t low = 0;
    bool makes_lowpoly = false;
    if (!group.lowpoly_key.empty()) {
      const auto info = PeekLowpoly(cache_dir / (group.lowpoly_key + ".lowpoly"));
      makes_lowpoly = !info;
      low = info ? info->triangles
                 : static_cast<std::uint64_t>(
                       std::min(static_cast<double>(svo_bytes),
                                options.max_svo_fraction * static_cast<double>(c.triangle_bytes)) /
                       kTriangleBytes);
      if (low > 0) c.lowpoly_bytes = low * kTriangleBytes;
    }
    if (ChooseGroupKind(c) == GroupKind::kLowpoly)
      lowpoly_triangles += low;
    else
      e.svo_bytes += svo_bytes;
    if (bakes || makes_lowpoly)
      for (int item : group.items)
        cages_used.insert(plan.instances[static_cast<std::size_t>(item)].mesh);
  }
  for (int m : cages_used) {
    const CageHandle& cage = scene.meshes[static_cast<std::size_t>(m)].cage;
    if (cage.on_demand() && !cage.resident())
      e.cage_bytes += scene.meshes[static_cast<std::size_t>(m)].cage_bytes;
  }
  e.triangles += lowpoly_triangles;
  e.triangle_bytes +=
      static_cast<std::uint64_t>(kRenderBytesPerTriangle * static_cast<double>(lowpoly_triangles));
  // The bakes run in parallel, one a core: the largest of them may be at their peaks together.
  const std::size_t cores =
      std::max<std::size_t>(oneapi::tbb::global_control::active_value(
                                oneapi::tbb::global_control::max_allowed_parallelism),
                            1);
  std::sort(bake_bytes.rbegin(), bake_bytes.rend());
  for (std::size_t i = 0; i < std::min(cores, bake_bytes.size()); ++i)
    e.bake_bytes += bake_bytes[i];
  return e;
}

std::optional<double> SmallestFittingLambda(const Scene& scene, const PrepareOptions& options,
                                            std::uint64_t budget, std::uint64_t extra_bytes,
                                            std::uint64_t process_bytes) {
  PrepareOptions o = options;
  const auto fits = [&](double lambda) {
    o.lod.lambda = lambda;
    const RenderMemoryEstimate e =
        EstimateRenderMemory(scene, PlanGroupBakes(scene, o), o, process_bytes);
    return e.resident_bytes() + extra_bytes <= budget;
  };
  double low = options.lod.lambda;
  if (fits(low)) return low;
  // Memory falls as lambda grows (more and coarser groups): double until it fits, then bisect.
  double high = std::max(low, 0.25);
  constexpr double kLargest = 1 << 20;
  do {
    low = high;
    high *= 2;
    if (high > kLargest) return std::nullopt;
  } while (!fits(high));
  while (high > 1.05 * low) {
    const double mid = std::sqrt(low * high);
    (fits(mid) ? high : low) = mid;
  }
  return high;
}

}  // namespace svolod::scene
