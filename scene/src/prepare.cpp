#include "svolod/scene/prepare.h"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <optional>
#include <set>

#include "scene_internal.h"
#include "svolod/baker/memory_budget.h"
#include "svolod/baker/tessellate.h"
#include "svolod/baker/texture_cache.h"
#include "svolod/format/atomic_file.h"
#include "svolod/runtime/svo_object.h"
#include "svolod/scene/bake_cache.h"
#include "svolod/scene/group_bake.h"

namespace svolod::scene {

namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace

namespace {

// PixelSubdivLevel's target edge in object units, or a negative value with the eye inside.
double PixelTarget(const LodView& view, const Box3d& world_bounds, double object_to_world_scale) {
  const double d = RayDiameter(view.pinhole, DistanceToBox(view.pinhole.eye, world_bounds));
  const double target = d / object_to_world_scale;
  if (!(target > 0) || !std::isfinite(target)) return -1;
  return std::min(target, 3e38);  // a float: far enough away, level 0
}

}  // namespace

int PixelSubdivLevel(const baker::PolyMesh& cage, const LodView& view, const Box3d& world_bounds,
                     double object_to_world_scale, int max_level) {
  const double target = PixelTarget(view, world_bounds, object_to_world_scale);
  if (target < 0) return max_level;  // eye inside: finest
  return baker::ChooseSubdivLevel(cage, static_cast<float>(target), max_level);
}

int PixelSubdivLevel(double median_edge_length, const LodView& view, const Box3d& world_bounds,
                     double object_to_world_scale, int max_level) {
  const double target = PixelTarget(view, world_bounds, object_to_world_scale);
  if (target < 0) return max_level;
  return baker::SubdivLevelForEdge(median_edge_length, static_cast<float>(target), max_level);
}

runtime::DisneyMaterial RuntimeMaterial(const baker::Material& material, Vec3f emission) {
  runtime::DisneyMaterial m;
  static_cast<format::DisneyParams&>(m) = material.params;
  m.emission = emission;
  m.alpha_mode = static_cast<runtime::AlphaMode>(material.alpha_mode);
  m.alpha = material.alpha;
  m.alpha_cutoff = material.alpha_cutoff;
  return m;
}

RuntimeMesh ToRuntimeMesh(const baker::TriangleMesh& mesh, std::span<const Vec3f> emission) {
  RuntimeMesh rm;
  for (const auto& p : mesh.positions) rm.positions.push_back({p[0], p[1], p[2]});
  for (const auto& n : mesh.normals) rm.normals.push_back({n[0], n[1], n[2]});
  for (const auto& uv : mesh.corner_uvs) rm.corner_uvs.push_back({uv[0], uv[1]});
  for (std::size_t m = 0; m < mesh.materials.size(); ++m) {
    const baker::Material& mat = mesh.materials[m];
    rm.materials.push_back(RuntimeMaterial(
        mat, m < emission.size() ? emission[m]
                                 : Vec3f{mat.emission[0], mat.emission[1], mat.emission[2]}));
    const baker::MaterialTextures& t = mat.textures;
    rm.textures.push_back({t.base_color, t.roughness, t.metallic, t.metallic_roughness, t.emission,
                           t.alpha, t.alpha_from_first_channel});
  }
  return rm;
}

namespace {

// The group's low-poly in the cache, checked whole; a corrupt one is made again (`warning`).
void FindLowpoly(const BakeCache& cache, GroupReport& r, std::string* warning) {
  const std::filesystem::path path = cache.LowpolyPathFor(r.lowpoly_key);
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) return;
  try {
    const LowpolyInfo info = CheckLowpoly(ReadLowpolyFile(path), path);
    std::filesystem::last_write_time(path, std::filesystem::file_time_type::clock::now(),
                                     error);  // its last use, which `cache clean` evicts by
    r.lowpoly_file = path;
    r.lowpoly_cache_hit = true;
    r.lowpoly_triangles = info.triangles;
    r.lowpoly_error = info.error;
  } catch (const std::exception& e) {
    *warning = "bake cache: " + std::string(e.what()) + "; the low-poly is made again";
  }
}

// The group's low-poly, simplified from its merged triangles and stored.
void MakeLowpoly(const GroupBake& group, const baker::TriangleMesh& merged, const BakeCache& cache,
                 GroupReport& r) {
  float error = 0;
  const baker::TriangleMesh low = SimplifyGroup(merged, group.lowpoly_target_error, &error);
  r.lowpoly_file = cache.LowpolyPathFor(group.lowpoly_key);
  format::WriteFileAtomically(r.lowpoly_file, EncodeLowpoly(low, error));
  r.lowpoly_triangles = low.triangles.size();
  r.lowpoly_error = error;
}

// Each group's file in the cache, or its refusal there, and its low-poly. Looked up in parallel:
// a first hit verifies its file, and a warm scene of thousands of groups spent seconds here on
// one core. Returns each group's refusal, the baker's from the cache ("" for none).
std::vector<std::string> LookUpGroups(const BakePlan& plan, BakeCache& cache, PreparedScene& out) {
  out.groups.resize(plan.groups.size());
  std::vector<std::string> refusals(plan.groups.size());
  std::vector<std::string> corrupt(2 * plan.groups.size());
  oneapi::tbb::parallel_for(std::size_t{0}, plan.groups.size(), [&](std::size_t g) {
    const GroupBake& group = plan.groups[g];
    GroupReport& r = out.groups[g];
    r.name = group.name;
    r.instances = group.items.size();
    r.vres = group.vres, r.lambda = group.lambda;
    r.bake_vres = group.bake.vres;
    r.voxel_extent = group.voxel_extent;
    r.offscreen = group.offscreen, r.forced = group.forced;
    r.triangles_replaced = group.triangles_replaced;
    r.key = group.key;
    if (const auto hit = cache.Find(r.key, &corrupt[2 * g])) {
      r.file = *hit;
      r.cache_hit = true;
    } else if (const auto refusal = cache.FindRefusal(r.key)) {
      r.bake_failed = true;
      refusals[g] = *refusal;
    }
    r.lowpoly_key = group.lowpoly_key;
    if (!r.lowpoly_key.empty()) FindLowpoly(cache, r, &corrupt[2 * g + 1]);
  });
  for (const std::string& w : corrupt)
    if (!w.empty()) out.warnings.push_back(w);
  return refusals;
}

// What a group the cache does not hold whole needs made: its SVO, its low-poly.
bool NeedsBake(const GroupReport& r) {
  return !r.cache_hit && !r.bake_failed;
}
bool NeedsLowpoly(const GroupReport& r) {
  return !r.lowpoly_key.empty() && !r.lowpoly_cache_hit;
}
bool Missing(const GroupReport& r) {
  return NeedsBake(r) || NeedsLowpoly(r);
}
// Whether the group merges its instances at its bake's levels: for the bake, or for a low-poly
// whose triangles' levels are the same.
bool MergesAtBakeLevels(const GroupReport& r, const GroupBake& g) {
  return NeedsBake(r) || (NeedsLowpoly(r) && g.triangle_levels == g.levels);
}

// The groups the cache does not hold, baked (and their low-polys made) in parallel and stored. A
// (mesh, level) that several groups bake is tessellated once for all of them, up front: a scene of
// many copies of one object otherwise tessellates it once per group. A group the baker refuses (no
// extent, nothing any axis sees) must not fail the render: it stays triangles, with the reason in
// refusals.
void BakeMisses(const Scene& scene, const BakePlan& plan, const std::vector<std::size_t>& misses,
                const PrepareOptions& options, BakeCache& cache, baker::TextureCache& textures,
                const std::function<void(const char*, double)>& report, PreparedScene& out,
                std::vector<std::string>& refusals) {
  const std::vector<Instance>& instances = plan.instances;
  std::mutex warnings_mutex;
  auto tessellate = [&](std::pair<int, int> mesh_level) {
    std::string warning;
    baker::TriangleMesh mesh =
        TessellateAsset(scene.meshes[static_cast<std::size_t>(mesh_level.first)], mesh_level.second,
                        textures, &warning);
    if (!warning.empty()) {
      std::lock_guard<std::mutex> lock(warnings_mutex);
      out.warnings.push_back(warning);
    }
    return mesh;
  };
  std::map<std::pair<int, int>, std::size_t> groups_using;
  for (std::size_t g : misses) {
    if (!MergesAtBakeLevels(out.groups[g], plan.groups[g])) continue;
    std::set<std::pair<int, int>> used;
    for (std::size_t k = 0; k < plan.groups[g].items.size(); ++k)
      used.insert({instances[static_cast<std::size_t>(plan.groups[g].items[k])].mesh,
                   plan.groups[g].levels[k]});
    for (const auto& key : used) ++groups_using[key];
  }
  std::vector<std::pair<int, int>> shared_keys;
  for (const auto& [key, uses] : groups_using)
    if (uses >= 2) shared_keys.push_back(key);
  std::vector<baker::TriangleMesh> shared_meshes(shared_keys.size());
  oneapi::tbb::parallel_for(std::size_t{0}, shared_keys.size(),
                            [&](std::size_t i) { shared_meshes[i] = tessellate(shared_keys[i]); });
  // Each is freed when the last group that uses it has merged it.
  std::map<std::pair<int, int>, std::size_t> shared;
  std::vector<std::atomic<std::size_t>> shared_users(shared_keys.size());
  for (std::size_t i = 0; i < shared_keys.size(); ++i) {
    shared[shared_keys[i]] = i;
    shared_users[i] = groups_using[shared_keys[i]];
  }

  std::atomic<std::size_t> baked{0};
  const baker::KeepFreedMemory keep_freed_memory;  // the next group reuses what one frees
  oneapi::tbb::parallel_for(std::size_t{0}, misses.size(), [&](std::size_t m) {
    const std::size_t g = misses[m];
    const GroupBake& group = plan.groups[g];
    GroupReport& r = out.groups[g];
    const auto bake_start = Clock::now();
    std::map<std::pair<int, int>, baker::TriangleMesh> tessellated;  // this group's own
    const auto own_mesh = [&](int mesh, int level) -> const baker::TriangleMesh& {
      const auto key = std::pair(mesh, level);
      auto own = tessellated.find(key);
      if (own == tessellated.end()) own = tessellated.emplace(key, tessellate(key)).first;
      return own->second;
    };
    std::set<std::size_t> used_shared;
    baker::TriangleMesh merged;
    if (MergesAtBakeLevels(r, group))
      merged = MergeGroup(instances, group, [&](int mesh, int level) -> const baker::TriangleMesh& {
        if (const auto it = shared.find({mesh, level}); it != shared.end()) {
          used_shared.insert(it->second);
          return shared_meshes[it->second];
        }
        return own_mesh(mesh, level);
      });
    // The low-poly stands in for the triangles the view would render, so it is simplified from
    // them: a bake's coarser levels (half a voxel) would lose what the simplification keeps.
    if (NeedsLowpoly(r)) {
      if (group.triangle_levels == group.levels) {
        MakeLowpoly(group, merged, cache, r);
      } else {
        GroupBake at_triangle_levels = group;
        at_triangle_levels.levels = group.triangle_levels;
        MakeLowpoly(group, MergeGroup(instances, at_triangle_levels, own_mesh), cache, r);
      }
    }
    tessellated.clear();
    for (const std::size_t i : used_shared)
      if (--shared_users[i] == 0) shared_meshes[i] = baker::TriangleMesh();
    if (!NeedsBake(r)) {  // only the low-poly was missing
      r.bake_s = Since(bake_start);
      report("bake", static_cast<double>(++baked) / static_cast<double>(misses.size()));
      return;
    }
    GroupBakeResult result =
        BakeMergedGroup(scene, group, std::move(merged), options.max_svo_fraction, textures);
    if (result.outcome == GroupBakeOutcome::kSkipped) {
      r.bake_skipped = true;
      report("bake", static_cast<double>(++baked) / static_cast<double>(misses.size()));
      return;
    }
    if (result.outcome == GroupBakeOutcome::kRefused) {
      cache.StoreRefusal(r.key, result.message);
      refusals[g] = result.message;
      r.bake_failed = true;
      return;
    }
    r.file = cache.Store(r.key, result.bytes);
    r.bake_s = Since(bake_start);
    report("bake", static_cast<double>(++baked) / static_cast<double>(misses.size()));
  });
  shared.clear();
  std::vector<baker::TriangleMesh>().swap(shared_meshes);
}

// A few refusals each say why; thousands (far thin poles of a huge scene) are counted.
void WarnRefusals(const std::vector<std::string>& refusals, std::vector<std::string>& warnings) {
  constexpr std::size_t kRefusalsListed = 3;
  std::size_t refused = 0;
  for (const std::string& message : refusals) {
    if (message.empty()) continue;
    if (++refused <= kRefusalsListed) warnings.push_back(message + "; rendered as triangles");
  }
  if (refused > kRefusalsListed)
    warnings.push_back("... and " + std::to_string(refused - kRefusalsListed) +
                       " more groups the baker refused, rendered as triangles");
}

// Each group's kind (ChooseGroupKind), and the items that render as triangles: those the
// selection left, and the groups' where no LOD saves enough memory. Beyond the paper: a LOD must
// save memory to replace triangles (PrepareOptions::max_svo_fraction; a low-poly object seen
// large bakes to about as many bytes of voxels as it has of triangles). Such groups, unless
// forced by "always", render as triangles after all.
std::vector<int> ChooseGroupKinds(const LodSelection& selection, const PrepareOptions& options,
                                  PreparedScene& out) {
  std::vector<int> triangle_items = selection.triangle_items;
  for (std::size_t g = 0; g < out.groups.size(); ++g) {
    GroupReport& r = out.groups[g];
    GroupCandidates c;
    if (!r.bake_failed && !r.bake_skipped) {
      r.file_bytes = std::filesystem::file_size(r.file);
      c.svo_bytes = r.file_bytes;
    }
    if (r.lowpoly_triangles > 0) c.lowpoly_bytes = r.lowpoly_triangles * kTriangleBytes;
    c.triangle_bytes = r.triangles_replaced * kTriangleBytes;
    c.max_svo_fraction = options.max_svo_fraction;
    c.forced = r.forced;
    r.kind = ChooseGroupKind(c);
    if (r.kind == GroupKind::kTriangles) {
      r.kept_as_triangles = true;
      const auto& group_items = selection.groups[g].items;
      triangle_items.insert(triangle_items.end(), group_items.begin(), group_items.end());
    }
  }
  return triangle_items;
}

// The items that render as triangles, each at the level the view asks of it (TriangleLevel), by
// (mesh, level) slot: each slot tessellated once, in parallel.
struct TriangleSlots {
  std::vector<int> levels;  // per instance (items only)
  std::map<std::pair<int, int>, std::size_t> slot_of;
  std::vector<std::pair<int, int>> slots;   // (mesh, level)
  std::vector<baker::TriangleMesh> meshes;  // per slot
};
TriangleSlots TessellateTriangleItems(const Scene& scene, const std::vector<Instance>& instances,
                                      const std::vector<int>& items, const LodView& view,
                                      baker::TextureCache& textures,
                                      const std::function<void(const char*, double)>& report,
                                      PreparedScene& out) {
  TriangleSlots t;
  t.levels.assign(instances.size(), 0);
  for (int item : items) {
    const Instance& inst = instances[static_cast<std::size_t>(item)];
    const int level = TriangleLevel(scene.meshes[static_cast<std::size_t>(inst.mesh)], inst, view);
    t.levels[static_cast<std::size_t>(item)] = level;
    if (t.slot_of.try_emplace({inst.mesh, level}, t.slots.size()).second)
      t.slots.push_back({inst.mesh, level});
  }
  t.meshes.resize(t.slots.size());
  std::vector<std::string> tess_warnings(t.slots.size());
  std::atomic<std::size_t> tessellated{0};
  oneapi::tbb::parallel_for(std::size_t{0}, t.slots.size(), [&](std::size_t s) {
    t.meshes[s] = TessellateAsset(scene.meshes[static_cast<std::size_t>(t.slots[s].first)],
                                  t.slots[s].second, textures, &tess_warnings[s]);
    report("tessellate", static_cast<double>(++tessellated) / static_cast<double>(t.slots.size()));
  });
  for (const std::string& w : tess_warnings)
    if (!w.empty()) out.warnings.push_back(w);
  return t;
}

// The triangle items into the render scene. A slot that 2 or more instances use goes in once,
// in object space, and is instanced (one BVH); single-use slots, and slots that emit (light
// sampling needs world-space emitter triangles), are copied to world space. Frees the slots'
// meshes once they are in.
void AddTriangleItems(const Scene& scene, const std::vector<Instance>& instances,
                      const std::vector<int>& items, TriangleSlots& t, PreparedScene& out) {
  // Runtime copies of each slot's arrays, made once and shared by its instances.
  std::vector<RuntimeMesh> runtime_meshes(t.slots.size());
  for (std::size_t s = 0; s < t.slots.size(); ++s)
    runtime_meshes[s] = ToRuntimeMesh(
        t.meshes[s], scene.meshes[static_cast<std::size_t>(t.slots[s].first)].emission);
  std::vector<int> slot_uses(t.slots.size(), 0);
  for (int item : items) {
    const Instance& inst = instances[static_cast<std::size_t>(item)];
    ++slot_uses[t.slot_of.at({inst.mesh, t.levels[static_cast<std::size_t>(item)]})];
  }
  std::vector<int> shared_mesh(t.slots.size(), -1);
  for (std::size_t s = 0; s < t.slots.size(); ++s) {
    if (slot_uses[s] < 2) continue;
    if (scene.meshes[static_cast<std::size_t>(t.slots[s].first)].emissive()) continue;
    const RuntimeMesh& rm = runtime_meshes[s];
    shared_mesh[s] = out.render->AddTriangleMesh(rm.positions, rm.normals, t.meshes[s].triangles,
                                                 t.meshes[s].triangle_materials, rm.materials,
                                                 rm.corner_uvs, rm.textures);
  }
  for (int item : items) {
    const Instance& inst = instances[static_cast<std::size_t>(item)];
    const std::size_t s = t.slot_of.at({inst.mesh, t.levels[static_cast<std::size_t>(item)]});
    const RuntimeMesh& rm = runtime_meshes[s];
    if (shared_mesh[s] >= 0)
      out.render->AddTriangleInstance(shared_mesh[s], inst.to_world);
    else
      out.render->AddTriangles(rm.positions, rm.normals, t.meshes[s].triangles,
                               t.meshes[s].triangle_materials, rm.materials, inst.to_world,
                               rm.corner_uvs, rm.textures);
    out.triangles += t.meshes[s].triangles.size();
  }
  t.meshes.clear();
  runtime_meshes.clear();
}

// The groups that render as their low-polys, read from the cache, in world space.
void AddLowpolys(const Scene& scene, const BakePlan& plan, PreparedScene& out) {
  int lowpoly_index = 0;
  for (std::size_t g = 0; g < out.groups.size(); ++g) {
    GroupReport& r = out.groups[g];
    if (r.kind != GroupKind::kLowpoly) continue;
    const baker::TriangleMesh low =
        DecodeLowpoly(ReadLowpolyFile(r.lowpoly_file),
                      GroupMaterials(scene, plan.instances, plan.groups[g]), r.lowpoly_file);
    const RuntimeMesh rm = ToRuntimeMesh(low);
    out.render->AddTriangles(rm.positions, rm.normals, low.triangles, low.triangle_materials,
                             rm.materials, Transform::Identity(), rm.corner_uvs, rm.textures,
                             lowpoly_index);
    r.lowpoly_index = lowpoly_index++;
    out.triangles += low.triangles.size();
    out.lowpoly_triangles += low.triangles.size();
    ++out.lowpoly_groups;
    out.triangles_replaced += r.triangles_replaced;
  }
}

// The groups that render as their SVOs, each file mapped.
void AddSvos(PreparedScene& out) {
  int svo_index = 0;
  for (GroupReport& r : out.groups) {
    if (r.kind != GroupKind::kSvo) continue;
    out.render->AddSvo(runtime::SvoObject::Open(r.file), Transform::Identity());
    r.svo_index = svo_index++;
    out.triangles_replaced += r.triangles_replaced;
  }
}

}  // namespace

PreparedScene PrepareScene(const Scene& scene, const PrepareOptions& options,
                           const std::function<void(const char*, double)>& progress,
                           const BakePlan* given_plan) {
  const std::function<void(const char*, double)> report = [&](const char* stage, double f) {
    if (progress) progress(stage, f);
  };
  PreparedScene out;
  out.warnings = scene.warnings;
  auto start = Clock::now();
  // The render scene holds its own copies: cages imported on demand go again, on every exit.
  struct ReleaseCages {
    const Scene& scene;
    ~ReleaseCages() {
      for (const MeshAsset& asset : scene.meshes) asset.cage.Release();
      baker::ReleaseFreedMemory();
    }
  } release_cages{scene};

  // Flatten, select (Section 4) and address each group.
  std::optional<BakePlan> own_plan;
  if (!given_plan) own_plan = PlanGroupBakes(scene, options);
  const BakePlan& plan = given_plan ? *given_plan : *own_plan;
  out.instances = plan.instances.size();
  const LodView view = MakeLodView(options.camera, options.width, options.height);
  out.select_s = Since(start);

  // Bake the groups lazily through the cache, in parallel.
  start = Clock::now();
  baker::TextureCache textures;
  std::optional<BakeCache> cache;
  if (!plan.groups.empty())
    cache.emplace(options.cache_dir.empty() ? DefaultCacheDir() : options.cache_dir);
  std::vector<std::string> refusals;
  std::vector<std::size_t> misses;
  if (cache) {
    refusals = LookUpGroups(plan, *cache, out);
    for (std::size_t g = 0; g < out.groups.size(); ++g)
      if (Missing(out.groups[g])) misses.push_back(g);
    BakeMisses(scene, plan, misses, options, *cache, textures, report, out, refusals);
  }
  out.bakes_skipped = static_cast<std::size_t>(std::count_if(
      out.groups.begin(), out.groups.end(), [](const GroupReport& r) { return r.bake_skipped; }));
  out.cache_misses = misses.size() - out.bakes_skipped;
  out.cache_hits = out.groups.size() - misses.size();
  out.bake_s = Since(start);
  WarnRefusals(refusals, out.warnings);
  const std::vector<int> triangle_items = ChooseGroupKinds(plan.selection, options, out);

  // What is left renders as triangles, each (mesh, level) tessellated once.
  start = Clock::now();
  TriangleSlots slots =
      TessellateTriangleItems(scene, plan.instances, triangle_items, view, textures, report, out);
  out.tessellate_s = Since(start);

  start = Clock::now();
  out.render = std::make_unique<runtime::RenderScene>();
  AddTriangleItems(scene, plan.instances, triangle_items, slots, out);
  AddLowpolys(scene, plan, out);
  AddSvos(out);
  out.render->Commit();
  out.build_s = Since(start);
  return out;
}

}  // namespace svolod::scene
