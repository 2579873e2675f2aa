#include "svolod/scene/prepare.h"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>

#include "scene_internal.h"
#include "svolod/baker/error.h"
#include "svolod/baker/sample.h"
#include "svolod/baker/tessellate.h"
#include "svolod/baker/texture_cache.h"
#include "svolod/format/spec.h"
#include "svolod/runtime/svo_object.h"
#include "svolod/scene/bake_cache.h"

namespace svolod::scene {

namespace {

using Clock = std::chrono::steady_clock;

// What one triangle costs the renderer, measured on the example city at lambda 0 (RenderScene's
// memory(): 10.2 M triangles in 1,104 MB of vertices, indices, normals and Embree's BVH, plus
// 3.5 B of material index): about 108 B. The estimate errs low, so a group is kept as an SVO
// only when it is clearly smaller (PrepareOptions::max_svo_fraction).
constexpr std::uint64_t kTriangleBytes = 100;

// Fewer bytes than any voxel layout stores per leaf (geometry alone, ESVO-style, is about 5 B):
// the bound below must err low.
constexpr double kMinLeafVoxelBytes = 4;

// Whether even the fewest voxels a bake of `merged` must produce (LeafVoxelLowerBound) take more
// than max_svo_fraction of the triangles the group replaces: then its SVO would be thrown away
// after the bake, so the bake is not run. At a small lambda a scene of many small objects asks
// each for a bake at vmax, most of which would end that way.
bool SvoCannotSave(const baker::TriangleMesh& merged, const baker::MeshBakeOptions& bake,
                   std::uint64_t triangles_replaced, double max_svo_fraction) {
  const double limit_bytes =
      max_svo_fraction * static_cast<double>(triangles_replaced * kTriangleBytes);
  const double stop = std::ceil(limit_bytes / kMinLeafVoxelBytes) + 1;
  if (!(stop < 1e18)) return false;
  baker::SampleOptions grid;
  baker::FitRootCube(baker::ComputeBounds(merged.positions), bake.vres, grid);
  const auto stop_at = static_cast<std::uint64_t>(stop);
  return baker::LeafVoxelLowerBound(merged, grid, stop_at) >= stop_at;
}

double Since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double Extent(const baker::Box3& b) {
  return std::max({b.max[0] - b.min[0], b.max[1] - b.min[1], b.max[2] - b.min[2]});
}

// "Model no more than the scene needs". As triangles: PixelSubdivLevel. Baked: half a voxel of
// the group, never finer than a level the asset fixes.
int TriangleLevel(const MeshAsset& asset, const Instance& inst, const LodView& view) {
  if (asset.subdiv >= 0) return asset.subdiv;
  return PixelSubdivLevel(*asset.cage, view, inst.world_bounds, UniformScale(inst.to_world),
                          asset.max_subdiv);
}

int BakeLevel(const MeshAsset& asset, const Instance& inst, const LodGroup& group) {
  const double voxel = Extent(group.box) / group.bake_vres;
  const double target = 0.5 * voxel / UniformScale(inst.to_world);
  const int cap = asset.subdiv >= 0 ? asset.subdiv : asset.max_subdiv;
  if (!(target > 0) || !std::isfinite(target)) return 0;
  return baker::ChooseSubdivLevel(*asset.cage, static_cast<float>(target), cap);
}

baker::TriangleMesh TessellateAsset(const MeshAsset& asset, int level,
                                    baker::TextureCache& textures, std::string* warning) {
  baker::TessellateOptions o;
  o.level = level;
  o.max_level = std::max(level, 0);
  o.allow_nonmanifold = true;  // a scene renders what is there; the warning says so
  baker::TessellateReport report;
  baker::TriangleMesh mesh = baker::Tessellate(*asset.cage, o, &textures, &report);
  if (warning && !report.warning.empty()) *warning = asset.cage->source + ": " + report.warning;
  return mesh;
}

// Appends `src` moved to world space: positions and normals transformed, winding flipped under
// a mirroring transform, material indices offset.
void AppendTransformed(baker::TriangleMesh& dst, const baker::TriangleMesh& src,
                       const runtime::Transform& t) {
  const auto base = static_cast<std::uint32_t>(dst.positions.size());
  const auto material_base = static_cast<std::uint32_t>(dst.materials.size());
  const bool mirrored = Determinant(t) < 0;
  for (const auto& p : src.positions) {
    const runtime::Vec3 q = t.Point({p[0], p[1], p[2]});
    dst.positions.push_back({q.x, q.y, q.z});
  }
  const bool normals = !src.normals.empty() && (dst.normals.size() == base);
  if (normals)
    for (const auto& n : src.normals) {
      const runtime::Vec3 m = t.Normal({n[0], n[1], n[2]});
      dst.normals.push_back({m.x, m.y, m.z});
    }
  else
    dst.normals.clear();  // all or nothing
  const bool uvs = !src.corner_uvs.empty() && dst.corner_uvs.size() == 3 * dst.triangles.size();
  for (std::size_t i = 0; i < src.triangles.size(); ++i) {
    auto tri = src.triangles[i];
    for (auto& v : tri) v += base;
    std::array<baker::Vec2, 3> uv{};
    if (uvs) uv = {src.corner_uvs[3 * i], src.corner_uvs[3 * i + 1], src.corner_uvs[3 * i + 2]};
    if (mirrored) std::swap(tri[1], tri[2]), std::swap(uv[1], uv[2]);
    dst.triangles.push_back(tri);
    if (uvs) dst.corner_uvs.insert(dst.corner_uvs.end(), uv.begin(), uv.end());
    dst.triangle_materials.push_back(
        material_base + (src.triangle_materials.empty() ? 0 : src.triangle_materials[i]));
  }
  if (!uvs) dst.corner_uvs.clear();
  dst.materials.insert(dst.materials.end(), src.materials.begin(), src.materials.end());
}

}  // namespace

int PixelSubdivLevel(const baker::PolyMesh& cage, const LodView& view,
                     const baker::Box3& world_bounds, double object_to_world_scale, int max_level) {
  const double d =
      baker::RayDiameter(view.pinhole, baker::DistanceToBox(view.pinhole.eye, world_bounds));
  const double target = d / object_to_world_scale;
  if (!(target > 0) || !std::isfinite(target)) return max_level;  // eye inside: finest
  return baker::ChooseSubdivLevel(cage, static_cast<float>(target), max_level);
}

namespace {

void HashCage(ContentHasher& h, const MeshAsset& asset) {
  const baker::PolyMesh& c = *asset.cage;
  const auto vec = [&](const auto& v) {
    h.Integer(v.size());
    if (!v.empty()) h.Bytes(v.data(), v.size() * sizeof(v[0]));
  };
  vec(c.positions);
  vec(c.face_sizes);
  vec(c.face_vertices);
  vec(c.uvs);
  vec(c.face_uvs);
  vec(c.face_materials);
  h.Integer(c.creases.size());
  for (const auto& k : c.creases) h.Integer(k.v0), h.Integer(k.v1), h.Number(k.sharpness);
  h.Integer(c.corners.size());
  for (const auto& k : c.corners) h.Integer(k.v), h.Number(k.sharpness);
  h.Integer(c.materials.size());
  for (const baker::Material& m : c.materials) {
    const baker::DisneyParams& p = m.params;
    for (float x :
         {p.base_color[0], p.base_color[1], p.base_color[2], p.metallic, p.subsurface, p.specular,
          p.specular_tint, p.roughness, p.anisotropic, p.sheen, p.sheen_tint, p.clearcoat,
          p.clearcoat_gloss, m.displacement.scale, m.displacement.bias, m.alpha, m.alpha_cutoff})
      h.Number(x);
    h.Integer(static_cast<std::uint64_t>(m.alpha_mode));
    const baker::MaterialTextures& t = m.textures;
    for (const std::string* path : {&t.base_color, &t.roughness, &t.metallic, &t.metallic_roughness,
                                    &t.normal, &t.displacement, &t.alpha})
      h.Text(path->empty() ? "" : FileContentHash(*path));
    h.Integer(t.alpha_from_first_channel);
  }
}

std::string GroupName(const std::vector<std::string>& node_paths, const LodGroup& g,
                      const std::vector<Instance>& instances) {
  if (g.items.size() == 1) return instances[static_cast<std::size_t>(g.items[0])].path;
  const std::string parent = g.node >= 0 ? node_paths[static_cast<std::size_t>(g.node)] : "";
  // A whole logical node keeps its name; an aggregate of some of its children lists a few.
  const auto under = [&](const std::string& path) {
    return parent.empty() || path == parent || path.rfind(parent + "/", 0) == 0;
  };
  const auto subtree = static_cast<std::size_t>(std::count_if(
      instances.begin(), instances.end(), [&](const Instance& i) { return under(i.path); }));
  if (!parent.empty() && subtree == g.items.size()) return parent;
  std::string name = parent.empty() ? "{" : parent + "/{";
  const std::size_t shown = std::min<std::size_t>(g.items.size(), 3);
  for (std::size_t k = 0; k < shown; ++k) {
    const std::string& p = instances[static_cast<std::size_t>(g.items[k])].path;
    name +=
        (k ? ", " : "") + (parent.empty() ? p : p.substr(std::min(p.size(), parent.size() + 1)));
  }
  if (g.items.size() > shown) name += ", ... " + std::to_string(g.items.size()) + " in all";
  return name + "}";
}

}  // namespace

runtime::DisneyMaterial RuntimeMaterial(const baker::Material& material, runtime::Vec3 emission) {
  const baker::DisneyParams& p = material.params;
  runtime::DisneyMaterial m;
  m.base_color = {p.base_color[0], p.base_color[1], p.base_color[2]};
  m.metallic = p.metallic;
  m.subsurface = p.subsurface;
  m.specular = p.specular;
  m.specular_tint = p.specular_tint;
  m.roughness = p.roughness;
  m.anisotropic = p.anisotropic;
  m.sheen = p.sheen;
  m.sheen_tint = p.sheen_tint;
  m.clearcoat = p.clearcoat;
  m.clearcoat_gloss = p.clearcoat_gloss;
  m.emission = emission;
  m.alpha_mode = static_cast<runtime::AlphaMode>(material.alpha_mode);
  m.alpha = material.alpha;
  m.alpha_cutoff = material.alpha_cutoff;
  return m;
}

RuntimeMesh ToRuntimeMesh(const baker::TriangleMesh& mesh,
                          std::span<const runtime::Vec3> emission) {
  RuntimeMesh rm;
  for (const auto& p : mesh.positions) rm.positions.push_back({p[0], p[1], p[2]});
  for (const auto& n : mesh.normals) rm.normals.push_back({n[0], n[1], n[2]});
  for (const auto& uv : mesh.corner_uvs) rm.corner_uvs.push_back({uv[0], uv[1]});
  for (std::size_t m = 0; m < mesh.materials.size(); ++m) {
    const baker::Material& mat = mesh.materials[m];
    rm.materials.push_back(RuntimeMaterial(
        mat, m < emission.size()
                 ? emission[m]
                 : runtime::Vec3{mat.emission[0], mat.emission[1], mat.emission[2]}));
    const baker::MaterialTextures& t = mat.textures;
    rm.textures.push_back({t.base_color, t.roughness, t.metallic, t.metallic_roughness, t.emission,
                           t.alpha, t.alpha_from_first_channel});
  }
  return rm;
}

std::string GroupKey(const Scene& scene, const std::vector<Instance>& instances,
                     const std::vector<int>& group_items, const std::vector<int>& levels,
                     const baker::MeshBakeOptions& bake) {
  ContentHasher h;
  h.Text("svolod group bake " SVOLOD_VERSION);
  h.Integer(baker::kBakeRevision);
  h.Integer(format::kVersionMajor), h.Integer(format::kVersionMinor);
  h.Integer(bake.vres), h.Integer(static_cast<std::uint64_t>(bake.distribution));
  h.Integer(bake.contours), h.Integer(bake.samples_per_voxel);
  h.Integer(static_cast<std::uint64_t>(bake.sampling)), h.Integer(bake.seed);
  // Cages are hashed once per distinct asset, referred to by position in this list.
  std::map<int, std::size_t> seen;
  h.Integer(group_items.size());
  for (std::size_t k = 0; k < group_items.size(); ++k) {
    const Instance& inst = instances[static_cast<std::size_t>(group_items[k])];
    const auto [it, first] = seen.try_emplace(inst.mesh, seen.size());
    h.Integer(it->second);
    if (first) HashCage(h, scene.meshes[static_cast<std::size_t>(inst.mesh)]);
    h.Integer(static_cast<std::uint64_t>(levels[k]));
    h.Bytes(&inst.to_world.m[0][0], sizeof inst.to_world.m);
  }
  return h.Hex();
}

PreparedScene PrepareScene(const Scene& scene, const PrepareOptions& options,
                           const std::function<void(const char*, double)>& progress) {
  auto report = [&](const char* stage, double f) {
    if (progress) progress(stage, f);
  };
  PreparedScene out;
  out.warnings = scene.warnings;
  auto start = Clock::now();

  // Flatten and select (Section 4).
  const std::vector<Instance> instances = FlattenInstances(scene);
  out.instances = instances.size();
  std::vector<LodNode> nodes(scene.nodes.size());
  std::vector<LodItem> items(instances.size());
  const std::vector<std::string> node_paths = NodePaths(scene);
  for (std::size_t i = 0; i < scene.nodes.size(); ++i) {
    nodes[i].children = scene.nodes[i].children;
    nodes[i].mode = scene.nodes[i].lod;
    nodes[i].lambda = scene.nodes[i].lambda;
  }
  for (std::size_t k = 0; k < instances.size(); ++k) {
    const Instance& inst = instances[k];
    nodes[static_cast<std::size_t>(inst.node)].items.push_back(static_cast<int>(k));
    items[k].box = inst.world_bounds;
    items[k].bakeable = !scene.meshes[static_cast<std::size_t>(inst.mesh)].emissive();
  }
  const LodView view = MakeLodView(options.camera, options.width, options.height);
  const LodSelection selection = SelectLod(nodes, scene.roots, items, view, options.lod);
  out.select_s = Since(start);

  // Bake the groups lazily through the cache, in parallel.
  start = Clock::now();
  baker::TextureCache textures;
  const std::filesystem::path cache_dir =
      options.cache_dir.empty() ? DefaultCacheDir() : options.cache_dir;
  std::optional<BakeCache> cache;
  if (!selection.groups.empty()) cache.emplace(cache_dir);
  out.groups.resize(selection.groups.size());
  std::vector<std::vector<int>> group_levels(selection.groups.size());
  for (std::size_t g = 0; g < selection.groups.size(); ++g) {
    const LodGroup& group = selection.groups[g];
    GroupReport& r = out.groups[g];
    r.name = GroupName(node_paths, group, instances);
    r.instances = group.items.size();
    r.vres = group.vres, r.lambda = group.lambda, r.bake_vres = group.bake_vres;
    r.offscreen = group.offscreen, r.forced = group.forced;
    for (int item : group.items) {
      const Instance& inst = instances[static_cast<std::size_t>(item)];
      const MeshAsset& asset = scene.meshes[static_cast<std::size_t>(inst.mesh)];
      group_levels[g].push_back(BakeLevel(asset, inst, group));
      r.triangles_replaced +=
          baker::TessellatedTriangleCount(*asset.cage, TriangleLevel(asset, inst, view));
    }
    baker::MeshBakeOptions bake = options.bake;
    bake.vres = group.bake_vres;
    r.key = GroupKey(scene, instances, group.items, group_levels[g], bake);
    std::string corrupt;
    if (const auto hit = cache->Find(r.key, &corrupt)) {
      r.file = *hit;
      r.cache_hit = true;
    } else if (!corrupt.empty()) {
      out.warnings.push_back(corrupt);
    }
  }
  std::vector<std::size_t> misses;
  for (std::size_t g = 0; g < out.groups.size(); ++g)
    if (!out.groups[g].cache_hit) misses.push_back(g);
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
  // A (mesh, level) that several groups bake is tessellated once for all of them, up front: a
  // scene of many copies of one object otherwise tessellates it once per group.
  std::map<std::pair<int, int>, std::size_t> groups_using;
  for (std::size_t g : misses) {
    std::set<std::pair<int, int>> used;
    for (std::size_t k = 0; k < selection.groups[g].items.size(); ++k)
      used.insert({instances[static_cast<std::size_t>(selection.groups[g].items[k])].mesh,
                   group_levels[g][k]});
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
  oneapi::tbb::parallel_for(std::size_t{0}, misses.size(), [&](std::size_t m) {
    const std::size_t g = misses[m];
    const LodGroup& group = selection.groups[g];
    GroupReport& r = out.groups[g];
    const auto bake_start = Clock::now();
    baker::TriangleMesh merged;
    std::map<std::pair<int, int>, baker::TriangleMesh> tessellated;  // this group's own
    std::set<std::size_t> used_shared;
    for (std::size_t k = 0; k < group.items.size(); ++k) {
      const Instance& inst = instances[static_cast<std::size_t>(group.items[k])];
      const auto key = std::pair(inst.mesh, group_levels[g][k]);
      const baker::TriangleMesh* mesh = nullptr;
      if (const auto it = shared.find(key); it != shared.end()) {
        mesh = &shared_meshes[it->second];
        used_shared.insert(it->second);
      } else {
        auto own = tessellated.find(key);
        if (own == tessellated.end()) own = tessellated.emplace(key, tessellate(key)).first;
        mesh = &own->second;
      }
      AppendTransformed(merged, *mesh, inst.to_world);
    }
    tessellated.clear();
    for (const std::size_t i : used_shared)
      if (--shared_users[i] == 0) shared_meshes[i] = baker::TriangleMesh();
    baker::MeshBakeOptions bake = options.bake;
    bake.vres = group.bake_vres;
    baker::BakeSummary summary;
    std::vector<std::byte> bytes;
    const std::size_t merged_triangles = merged.triangles.size();
    if (!r.forced && SvoCannotSave(merged, bake, r.triangles_replaced, options.max_svo_fraction)) {
      r.bake_skipped = true;
      report("bake", static_cast<double>(++baked) / static_cast<double>(misses.size()));
      return;
    }
    try {
      bytes = baker::BakeTriangleMesh(
          std::move(merged), textures, bake, scene.source.string() + ": group '" + r.name + "'",
          summary, [&](const baker::BakeSummary& s) {
            return nlohmann::json{{"tool", "svolod " SVOLOD_VERSION},
                                  {"bake_revision", baker::kBakeRevision},
                                  {"source", {{"scene", scene.source.string()}, {"group", r.name}}},
                                  {"key", r.key},
                                  {"bake",
                                   {{"vres", bake.vres},
                                    {"distribution", format::DistributionName(bake.distribution)},
                                    {"samples_per_voxel", bake.samples_per_voxel},
                                    {"seed", bake.seed}}},
                                  {"result",
                                   {{"instances", group.items.size()},
                                    {"triangles", merged_triangles},
                                    {"samples", s.samples},
                                    {"voxels", s.voxels}}}}
                .dump();
          });
    } catch (const baker::InputError& e) {
      // A group that cannot be baked (no extent, nothing any axis sees) must not fail the
      // render: it stays triangles, with the reason in the log.
      std::lock_guard<std::mutex> lock(warnings_mutex);
      out.warnings.push_back(std::string(e.what()) + "; rendered as triangles");
      r.bake_failed = true;
      return;
    }
    r.file = cache->Store(r.key, bytes);
    r.bake_s = Since(bake_start);
    report("bake", static_cast<double>(++baked) / static_cast<double>(misses.size()));
  });
  shared.clear();
  std::vector<baker::TriangleMesh>().swap(shared_meshes);
  out.bakes_skipped = static_cast<std::size_t>(std::count_if(
      out.groups.begin(), out.groups.end(), [](const GroupReport& r) { return r.bake_skipped; }));
  out.cache_misses = misses.size() - out.bakes_skipped;
  out.cache_hits = out.groups.size() - misses.size();
  out.bake_s = Since(start);

  // Beyond the paper: an SVO must save memory to replace triangles (PrepareOptions::
  // max_svo_fraction; a low-poly object seen large bakes to about as many bytes of voxels as it
  // has of triangles). Such groups, unless forced by "always", render as triangles after all.
  std::vector<int> triangle_items = selection.triangle_items;
  for (std::size_t g = 0; g < out.groups.size(); ++g) {
    GroupReport& r = out.groups[g];
    const bool has_svo = !r.bake_failed && !r.bake_skipped;
    if (has_svo) r.file_bytes = std::filesystem::file_size(r.file);
    const double triangle_bytes = static_cast<double>(r.triangles_replaced * kTriangleBytes);
    if (!has_svo || (!r.forced && static_cast<double>(r.file_bytes) >
                                      options.max_svo_fraction * triangle_bytes)) {
      r.kept_as_triangles = true;
      const auto& group_items = selection.groups[g].items;
      triangle_items.insert(triangle_items.end(), group_items.begin(), group_items.end());
    }
  }

  // What is left renders as triangles, each (mesh, level) tessellated once.
  start = Clock::now();
  std::vector<int> triangle_levels(instances.size(), 0);
  std::map<std::pair<int, int>, std::size_t> slot_of;
  std::vector<std::pair<int, int>> slots;
  for (int item : triangle_items) {
    const Instance& inst = instances[static_cast<std::size_t>(item)];
    const int level = TriangleLevel(scene.meshes[static_cast<std::size_t>(inst.mesh)], inst, view);
    triangle_levels[static_cast<std::size_t>(item)] = level;
    if (slot_of.try_emplace({inst.mesh, level}, slots.size()).second)
      slots.push_back({inst.mesh, level});
  }
  std::vector<baker::TriangleMesh> meshes(slots.size());
  std::vector<std::string> tess_warnings(slots.size());
  std::atomic<std::size_t> tessellated{0};
  oneapi::tbb::parallel_for(std::size_t{0}, slots.size(), [&](std::size_t s) {
    meshes[s] = TessellateAsset(scene.meshes[static_cast<std::size_t>(slots[s].first)],
                                slots[s].second, textures, &tess_warnings[s]);
    report("tessellate", static_cast<double>(++tessellated) / static_cast<double>(slots.size()));
  });
  for (const std::string& w : tess_warnings)
    if (!w.empty()) out.warnings.push_back(w);
  out.tessellate_s = Since(start);

  start = Clock::now();
  out.render = std::make_unique<runtime::RenderScene>();
  // Runtime copies of each slot's arrays, made once and shared by its instances.
  std::vector<RuntimeMesh> runtime_meshes(slots.size());
  for (std::size_t s = 0; s < slots.size(); ++s)
    runtime_meshes[s] =
        ToRuntimeMesh(meshes[s], scene.meshes[static_cast<std::size_t>(slots[s].first)].emission);
  // A slot that 2 or more instances use goes in once, in object space, and is instanced (one
  // BVH); single-use slots, and slots that emit (light sampling needs world-space emitter
  // triangles), are copied to world space.
  std::vector<int> slot_uses(slots.size(), 0);
  for (int item : triangle_items) {
    const Instance& inst = instances[static_cast<std::size_t>(item)];
    ++slot_uses[slot_of.at({inst.mesh, triangle_levels[static_cast<std::size_t>(item)]})];
  }
  std::vector<int> shared_mesh(slots.size(), -1);
  for (std::size_t s = 0; s < slots.size(); ++s) {
    if (slot_uses[s] < 2) continue;
    if (scene.meshes[static_cast<std::size_t>(slots[s].first)].emissive()) continue;
    const RuntimeMesh& rm = runtime_meshes[s];
    shared_mesh[s] = out.render->AddTriangleMesh(rm.positions, rm.normals, meshes[s].triangles,
                                                 meshes[s].triangle_materials, rm.materials,
                                                 rm.corner_uvs, rm.textures);
  }
  for (int item : triangle_items) {
    const Instance& inst = instances[static_cast<std::size_t>(item)];
    const std::size_t s = slot_of.at({inst.mesh, triangle_levels[static_cast<std::size_t>(item)]});
    const RuntimeMesh& rm = runtime_meshes[s];
    if (shared_mesh[s] >= 0)
      out.render->AddTriangleInstance(shared_mesh[s], inst.to_world);
    else
      out.render->AddTriangles(rm.positions, rm.normals, meshes[s].triangles,
                               meshes[s].triangle_materials, rm.materials, inst.to_world,
                               rm.corner_uvs, rm.textures);
    out.triangles += meshes[s].triangles.size();
  }
  meshes.clear();
  runtime_meshes.clear();
  int svo_index = 0;
  for (GroupReport& r : out.groups) {
    if (r.kept_as_triangles) continue;
    out.render->AddSvo(runtime::SvoObject::Open(r.file), runtime::Transform::Identity());
    r.svo_index = svo_index++;
    out.triangles_replaced += r.triangles_replaced;
  }
  out.render->Commit();
  out.build_s = Since(start);
  return out;
}

}  // namespace svolod::scene
