#include "scene_input.h"

#include "commands.h"

#include <algorithm>
#include <cmath>

#include "svolod/baker/import.h"
#include "svolod/baker/tessellate.h"
#include "svolod/baker/texture_cache.h"
#include "svolod/runtime/svo_object.h"
#include "svolod/scene/prepare.h"

namespace svolod::tools {

namespace {

void Grow(ReadInputs& read, Vec3f lo, Vec3f hi) {
  Vec3f& a = read.bounds_min;
  Vec3f& b = read.bounds_max;
  a = {std::min(a.x, lo.x), std::min(a.y, lo.y), std::min(a.z, lo.z)};
  b = {std::max(b.x, hi.x), std::max(b.y, hi.y), std::max(b.z, hi.z)};
}

}  // namespace

ReadInputs ReadRenderInputs(const std::vector<std::string>& inputs, runtime::RenderScene& scene,
                            SceneInputStats& stats) {
  ReadInputs read;
  for (const std::filesystem::path path : inputs) {
    if (path.extension() == ".svo") {
      auto svo = runtime::SvoObject::Open(path);
      const auto b = svo->bounds();
      Grow(read, {b.min[0], b.min[1], b.min[2]}, {b.max[0], b.max[1], b.max[2]});
      scene.AddSvo(std::move(svo), Transform::Identity());
      ++stats.svos;
      continue;
    }
    baker::PolyMesh cage = baker::ImportMesh(path);
    stats.warnings.insert(stats.warnings.end(), cage.warnings.begin(), cage.warnings.end());
    const Box3f b = baker::ComputeBounds(cage.positions);
    Grow(read, {b.min[0], b.min[1], b.min[2]}, {b.max[0], b.max[1], b.max[2]});
    Box3d& box = read.cage_bounds.emplace_back();
    for (int a = 0; a < 3; ++a) box.min[a] = b.min[a], box.max[a] = b.max[a];
    read.mesh_paths.push_back(path);
    read.cages.push_back(std::move(cage));
  }
  return read;
}

void AddRenderMeshes(ReadInputs& read, const runtime::Camera& camera, int width, int height,
                     int subdiv_level, runtime::RenderScene& scene, SceneInputStats& stats,
                     const AutoSubdiv& automatic) {
  const scene::LodView view = scene::MakeLodView(camera, width, height);
  baker::TextureCache textures;  // displacement maps, read where the tessellation displaces
  for (std::size_t i = 0; i < read.cages.size(); ++i) {
    baker::PolyMesh& cage = read.cages[i];
    baker::TessellateOptions tess;
    tess.allow_nonmanifold = true;  // rendering shows what is there
    if (subdiv_level >= 0) {
      tess.level = subdiv_level;
      tess.max_level = subdiv_level;
    } else {
      // A finer target reads as a larger object.
      tess.level = scene::PixelSubdivLevel(cage, view, read.cage_bounds[i],
                                           1.0 / automatic.micro_edge_pixels, automatic.max_level);
      tess.max_level = tess.level;
    }
    baker::TessellateReport report;
    const baker::TriangleMesh mesh = baker::Tessellate(cage, tess, &textures, &report);
    if (!report.warning.empty())
      stats.warnings.push_back(read.mesh_paths[i].string() + ": " + report.warning);
    cage = {};  // the cage is no longer needed once tessellated
    const scene::RuntimeMesh rm = scene::ToRuntimeMesh(mesh);
    scene.AddTriangles(rm.positions, rm.normals, mesh.triangles, mesh.triangle_materials,
                       rm.materials, Transform::Identity(), rm.corner_uvs, rm.textures);
    stats.subdiv_levels.push_back(report.level);
    ++stats.meshes;
  }
}

std::optional<int> ParseSubdivLevel(const std::string& text) {
  if (text == "auto") return -1;
  try {
    std::size_t used = 0;
    const int level = std::stoi(text, &used);
    if (used == text.size() && level >= 0 && level <= 8) return level;
  } catch (const std::exception&) {
  }
  return std::nullopt;
}

CLI::Validator SubdivLevelValidator() {
  return CLI::Validator(
      [](const std::string& text) -> std::string {
        return ParseSubdivLevel(text) ? ""
                                      : "must be auto or a level from 0 to 8, not '" + text + "'";
      },
      "auto|0..8");
}

std::uint64_t RenderedTriangleBytes(const baker::TriangleMesh& mesh) {
  runtime::RenderScene scene;
  const scene::RuntimeMesh rm = scene::ToRuntimeMesh(mesh);
  scene.AddTriangles(rm.positions, rm.normals, mesh.triangles, mesh.triangle_materials,
                     rm.materials, Transform::Identity(), rm.corner_uvs, rm.textures);
  scene.Commit();
  return scene.memory().triangle_bytes;
}

}  // namespace svolod::tools
