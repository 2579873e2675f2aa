// Loading `svolod render` inputs into a RenderScene: .svo files as SVOs (memory-mapped), any mesh
// the baker imports as triangles, tessellated like a bake to the detail the image needs.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "svolod/baker/mesh.h"
#include "svolod/runtime/path_tracer.h"
#include "svolod/runtime/render_scene.h"
#include "svolod/scene/resolution.h"

namespace svolod::tools {

struct SceneInputStats {
  std::size_t svos = 0;
  std::size_t meshes = 0;
  std::vector<std::string> warnings;
  std::vector<int> subdiv_levels;  // per mesh, the level it was tessellated to
};

// The inputs after reading, before tessellation: the SVOs are in the scene, the meshes wait for
// the camera, which needs the bounds of all of them.
struct ReadInputs {
  std::vector<std::filesystem::path> mesh_paths;
  std::vector<baker::PolyMesh> cages;
  std::vector<Box3d> cage_bounds;  // per cage, for its pixel-sized tessellation
  Vec3f bounds_min{1e30f, 1e30f, 1e30f}, bounds_max{-1e30f, -1e30f, -1e30f};
};

// Reads every input: adds the .svo files to `scene` and imports the meshes. Throws
// baker::InputError / format::FormatError naming the file.
ReadInputs ReadRenderInputs(const std::vector<std::string>& inputs, runtime::RenderScene& scene,
                            SceneInputStats& stats);

// How finely mesh inputs tessellate at --subdiv auto: micro-edges of about `micro_edge_pixels`
// at the mesh's nearest point, at most `max_level` (also the level of a mesh the eye is inside,
// which has no nearest point to size a pixel at; each level quadruples the triangles).
struct AutoSubdiv {
  double micro_edge_pixels = 1.0;
  int max_level = 4;
};

// Tessellates each mesh and adds it to `scene`. `subdiv_level` < 0 (auto): the level `automatic`
// asks for this camera and image height, never finer than the mesh is (scene::PixelSubdivLevel,
// as scenes do); otherwise that uniform level.
void AddRenderMeshes(ReadInputs& read, const runtime::Camera& camera, int width, int height,
                     int subdiv_level, runtime::RenderScene& scene, SceneInputStats& stats,
                     const AutoSubdiv& automatic = {});

// --subdiv's value: "auto" is -1, else a level from 0 to 8; nullopt for anything else.
std::optional<int> ParseSubdivLevel(const std::string& text);

// The bytes `render --stats-json` reports as triangle_bytes for this mesh alone (vertex and index
// arrays plus Embree's BVH, measured by building it): what "equal memory" means everywhere.
std::uint64_t RenderedTriangleBytes(const baker::TriangleMesh& mesh);

}  // namespace svolod::tools
