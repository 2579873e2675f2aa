#include "svolod/scene/group_bake.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "scene_internal.h"
#include "svolod/baker/error.h"
#include "svolod/baker/sample.h"
#include "svolod/baker/tessellate.h"
#include "svolod/format/spec.h"
#include "svolod/scene/bake_cache.h"
#include "svolod/scene/lowpoly_group.h"

namespace svolod::scene {

namespace {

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

double Extent(const Box3d& b) {
  return MaxComponent(b.Diagonal());
}

// Baked: half a voxel of the group, never finer than a level the asset fixes.
int BakeLevel(const MeshAsset& asset, const Instance& inst, const LodGroup& group) {
  const double voxel = Extent(group.box) / group.bake_vres;
  const double target = 0.5 * voxel / UniformScale(inst.to_world);
  const int cap = asset.subdiv >= 0 ? asset.subdiv : asset.max_subdiv;
  if (!(target > 0) || !std::isfinite(target)) return 0;
  return baker::SubdivLevelForEdge(asset.median_edge_length, static_cast<float>(target), cap);
}

// Appends `src` moved to world space: positions and normals transformed, winding flipped under
// a mirroring transform, material indices offset.
void AppendTransformed(baker::TriangleMesh& dst, const baker::TriangleMesh& src,
                       const Transform& t) {
  const auto base = static_cast<std::uint32_t>(dst.positions.size());
  const auto material_base = static_cast<std::uint32_t>(dst.materials.size());
  const bool mirrored = Determinant(t) < 0;
  for (const auto& p : src.positions) {
    const Vec3f q = t.Point({p[0], p[1], p[2]});
    dst.positions.push_back({q.x, q.y, q.z});
  }
  const bool normals = !src.normals.empty() && (dst.normals.size() == base);
  if (normals)
    for (const auto& n : src.normals) {
      const Vec3f m = t.Normal({n[0], n[1], n[2]});
      dst.normals.push_back({m.x, m.y, m.z});
    }
  else
    dst.normals.clear();  // all or nothing
  const bool uvs = !src.corner_uvs.empty() && dst.corner_uvs.size() == 3 * dst.triangles.size();
  for (std::size_t i = 0; i < src.triangles.size(); ++i) {
    auto tri = src.triangles[i];
    for (auto& v : tri) v += base;
    std::array<Vec2f, 3> uv{};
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

// Per node, the instances in its subtree.
std::vector<std::size_t> SubtreeInstances(const Scene& scene,
                                          const std::vector<Instance>& instances) {
  std::vector<int> parent(scene.nodes.size(), -1);
  for (std::size_t n = 0; n < scene.nodes.size(); ++n)
    for (int c : scene.nodes[n].children) parent[static_cast<std::size_t>(c)] = static_cast<int>(n);
  std::vector<std::size_t> count(scene.nodes.size(), 0);
  for (const Instance& inst : instances)
    for (int n = inst.node; n >= 0; n = parent[static_cast<std::size_t>(n)])
      ++count[static_cast<std::size_t>(n)];
  return count;
}

std::string GroupName(const std::vector<std::string>& node_paths,
                      const std::vector<std::size_t>& subtree_instances, const LodGroup& g,
                      const std::vector<Instance>& instances) {
  if (g.items.size() == 1) return instances[static_cast<std::size_t>(g.items[0])].path;
  const std::string parent = g.node >= 0 ? node_paths[static_cast<std::size_t>(g.node)] : "";
  // A whole logical node keeps its name; an aggregate of some of its children lists a few.
  if (g.node >= 0 && subtree_instances[static_cast<std::size_t>(g.node)] == g.items.size())
    return parent;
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

int TriangleLevel(const MeshAsset& asset, const Instance& inst, const LodView& view) {
  if (asset.subdiv >= 0) return asset.subdiv;
  return PixelSubdivLevel(asset.median_edge_length, view, inst.world_bounds,
                          UniformScale(inst.to_world), asset.max_subdiv);
}

baker::TriangleMesh TessellateAsset(const MeshAsset& asset, int level,
                                    baker::TextureCache& textures, std::string* warning) {
  baker::TessellateOptions o;
  o.level = level;
  o.max_level = std::max(level, 0);
  o.allow_nonmanifold = true;  // a scene renders what is there; the warning says so
  baker::TessellateReport report;
  const std::shared_ptr<const baker::PolyMesh> cage = asset.cage.Get();
  baker::TriangleMesh mesh = baker::Tessellate(*cage, o, &textures, &report);
  if (warning && !report.warning.empty()) *warning = cage->source + ": " + report.warning;
  return mesh;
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
    if (first) h.Text(scene.meshes[static_cast<std::size_t>(inst.mesh)].cage_hash);
    h.Integer(static_cast<std::uint64_t>(levels[k]));
    h.Bytes(&inst.to_world.m[0][0], sizeof inst.to_world.m);
  }
  return h.Hex();
}

BakePlan PlanGroupBakes(const Scene& scene, const PrepareOptions& options) {
  BakePlan plan;
  plan.instances = FlattenInstances(scene);
  const std::vector<Instance>& instances = plan.instances;
  std::vector<LodNode> nodes(scene.nodes.size());
  std::vector<LodItem> items(instances.size());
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
  plan.selection = SelectLod(nodes, scene.roots, items, view, options.lod);

  const std::vector<std::string> node_paths = NodePaths(scene);
  const std::vector<std::size_t> subtree_instances = SubtreeInstances(scene, instances);
  for (const LodGroup& group : plan.selection.groups) {
    GroupBake& g = plan.groups.emplace_back();
    g.name = GroupName(node_paths, subtree_instances, group, instances);
    g.items = group.items;
    g.vres = group.vres, g.lambda = group.lambda;
    g.offscreen = group.offscreen, g.forced = group.forced;
    for (int item : group.items) {
      const Instance& inst = instances[static_cast<std::size_t>(item)];
      const MeshAsset& asset = scene.meshes[static_cast<std::size_t>(inst.mesh)];
      // Never finer than lambda 0's triangles at this view: the LOD stands in for what they
      // show. A displaced cage tessellated for half a voxel holds displacement detail that its
      // triangles at the pixel's level do not, and its SVO then differs from them by that
      // detail, not by its filtering.
      const int triangle_level = TriangleLevel(asset, inst, view);
      const int level = std::min(BakeLevel(asset, inst, group), triangle_level);
      g.levels.push_back(level);
      g.triangle_levels.push_back(triangle_level);
      g.triangles_baked += baker::TessellatedTriangleCount(asset.face_counts, level);
      g.triangles_replaced += baker::TessellatedTriangleCount(asset.face_counts, triangle_level);
    }
    g.bake = options.bake;
    g.bake.vres = group.bake_vres;
    g.voxel_extent = Extent(group.box) / group.bake_vres;
    g.key = GroupKey(scene, instances, g.items, g.levels, g.bake);
    if (options.hybrid && !g.forced) {
      g.lowpoly_target_error = LowpolyTargetError(g, options.lowpoly_voxel_error);
      g.lowpoly_key = LowpolyKey(g, g.lowpoly_target_error);
    }
  }
  return plan;
}

baker::TriangleMesh MergeGroup(
    const std::vector<Instance>& instances, const GroupBake& group,
    const std::function<const baker::TriangleMesh&(int mesh, int level)>& mesh_at) {
  baker::TriangleMesh merged;
  for (std::size_t k = 0; k < group.items.size(); ++k) {
    const Instance& inst = instances[static_cast<std::size_t>(group.items[k])];
    AppendTransformed(merged, mesh_at(inst.mesh, group.levels[k]), inst.to_world);
  }
  return merged;
}

GroupBakeResult BakeMergedGroup(const Scene& scene, const GroupBake& group,
                                baker::TriangleMesh merged, double max_svo_fraction,
                                baker::TextureCache& textures) {
  GroupBakeResult result;
  if (!group.forced &&
      SvoCannotSave(merged, group.bake, group.triangles_replaced, max_svo_fraction)) {
    result.outcome = GroupBakeOutcome::kSkipped;
    return result;
  }
  const std::size_t merged_triangles = merged.triangles.size();
  const baker::MeshBakeOptions& bake = group.bake;
  try {
    result.bytes = baker::BakeTriangleMesh(
        std::move(merged), textures, bake, scene.source.string() + ": group '" + group.name + "'",
        result.summary, [&](const baker::BakeSummary& s) {
          return nlohmann::json{
              {"tool", "svolod " SVOLOD_VERSION},
              {"bake_revision", baker::kBakeRevision},
              {"source", {{"scene", scene.source.string()}, {"group", group.name}}},
              {"key", group.key},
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
    result.outcome = GroupBakeOutcome::kRefused;
    result.message = e.what();
  }
  return result;
}

}  // namespace svolod::scene
