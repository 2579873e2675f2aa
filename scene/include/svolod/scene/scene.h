// A scene: camera, lights, materials, mesh assets and the logical node hierarchy that the LOD
// selection of the paper's Section 4 walks. Loaded from svolod's JSON scene files
// (scene/SCHEMA.md) or from glTF 2.0 files; every mesh is imported once, however many nodes
// instance it.
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "svolod/baker/mesh.h"
#include "svolod/baker/tessellate.h"
#include "svolod/runtime/math.h"
#include "svolod/runtime/path_tracer.h"
#include "svolod/runtime/render_scene.h"
#include "svolod/scene/cage_handle.h"
#include "svolod/scene/lod_selection.h"
#include "svolod/scene/resolution.h"

namespace svolod::scene {

// A mesh asset: the imported cage with its materials resolved (scene materials applied,
// displacement set), how to subdivide it, and what the selection and the cache keys read of the
// cage, so that a cage loaded on demand is not imported for them.
struct MeshAsset {
  std::string name;
  CageHandle cage;
  int subdiv = -1;     // -1: auto (view-dependent as triangles, voxel-dependent when baked)
  int max_subdiv = 6;  // cap of auto
  // The cage's materials, and the linear emitted radiance of each.
  std::vector<baker::Material> materials;
  std::vector<Vec3f> emission;
  // CageContentHash: what the bake cache keys a group by.
  std::string cage_hash;
  baker::CageFaceCounts face_counts;
  std::uint64_t cage_bytes = 0;  // CageBytes: what importing the cage again holds
  // Object-space bounds of anything tessellation and displacement can make of the cage.
  Box3d bounds;
  // baker::MedianEdgeLength of the cage, once: every instance's level is chosen by it.
  double median_edge_length = 0;
  // The cage's surface area (CageArea, resource_estimate.h), once: a group's bake estimate sums
  // it over every instance.
  double cage_area = 0;
  bool emissive() const;
};

struct SceneNode {
  std::string name;
  Transform local;
  int mesh = -1;  // into Scene::meshes, or -1
  std::vector<int> children;
  LodMode lod = LodMode::kInherit;
  double lambda = -1;  // < 0: inherit
};

struct EnvironmentSpec {
  Vec3f color{1, 1, 1};
  std::filesystem::path map;  // empty: the constant colour
  float intensity = 1, rotation_degrees = 0;
};

struct CameraSpec {
  runtime::Camera camera;
  int width = 0, height = 0;  // 0: not given
};

// A camera a scene file holds: glTF nodes that instance a camera, in document order.
struct NamedCamera {
  std::string node_name;    // the node's name ("node_<i>" when it has none)
  int node = -1;            // index into the glTF's nodes
  int camera = -1;          // index into the glTF's cameras array
  std::string camera_name;  // the camera's own name, may be empty
  CameraSpec spec;
};

// The default of PrepareOptions::max_svo_fraction, and so of a scene's lod.max_svo_fraction.
inline constexpr double kDefaultMaxSvoFraction = 0.5;
// PrepareOptions::lowpoly_voxel_error's default, calibrated against `svolod bench`.
inline constexpr double kDefaultLowpolyVoxelError = 0.25;

struct LodDefaults {
  double lambda = 1, vmax = 256, offscreen_multiplier = 4;
  double max_svo_fraction = kDefaultMaxSvoFraction;  // PrepareOptions::max_svo_fraction
};

struct Scene {
  std::filesystem::path source;
  std::optional<CameraSpec> camera;  // the scene's default: a JSON scene's, a glTF's first
  std::vector<NamedCamera> cameras;  // every glTF camera node (camera is the first)
  EnvironmentSpec environment;
  std::optional<runtime::Sun> sun;
  LodDefaults lod;
  std::vector<MeshAsset> meshes;
  std::vector<SceneNode> nodes;
  std::vector<int> roots;
  std::vector<std::string> warnings;  // from the importers, "path: what"
};

// The camera --camera-node names: a node's name first, else an index into the glTF's cameras
// array (the first node that instances it). Throws InputError listing the cameras otherwise.
const NamedCamera& FindCamera(const Scene& scene, const std::string& name_or_index);

// True for the files LoadScene reads as scenes: .json, .gltf, .glb.
bool IsSceneFile(const std::filesystem::path& path);

// What LoadScene imports. A farm job bakes one group, so it reads the scene's nodes and materials
// but imports only the meshes of its group: another group's missing or broken mesh file then
// fails that group's job and not every job.
struct SceneLoadOptions {
  // Given a JSON scene's index into its "meshes", whether to import that mesh; empty: all. A mesh
  // not imported keeps its name and gets an empty cage and empty bounds, and its file is not
  // opened. glTF scenes, one file for all their meshes, always import everything.
  std::function<bool(std::size_t mesh)> import_mesh;
  // kOnDemand: each JSON scene's cage is imported, measured and dropped, and imported again when
  // asked for (CageHandle); PrepareScene drops those it used once the render scene is built. A
  // file changed since the load then fails with InputError. glTF cages are always held.
  enum class Cages { kHeld, kOnDemand } cages = Cages::kHeld;
};

// Reads a scene. Throws baker::InputError("<file>: <JSON path or asset>: <problem>") on anything
// it cannot use: bad JSON, unknown keys, a missing mesh or texture, a reference to an undefined
// mesh or material, a node hierarchy with a cycle.
Scene LoadScene(const std::filesystem::path& path, const SceneLoadOptions& options = {});

// One node that instances a mesh, with its world transform: the scene flattened for rendering
// and baking. `world_bounds` encloses the tessellated, displaced mesh.
struct Instance {
  int node = -1;
  int mesh = -1;
  Transform to_world;
  Box3d world_bounds;
  std::string path;  // node names from the root, "city/block_0/tower_1"
};
std::vector<Instance> FlattenInstances(const Scene& scene);

// Each node's name path from its root ("city/block_0/tower_1"), indexed like Scene::nodes; the
// paths Instance::path and the LOD groups' names use.
std::vector<std::string> NodePaths(const Scene& scene);

// a * b: apply b, then a.
Transform Compose(const Transform& a, const Transform& b);
Box3d TransformBox(const Transform& t, const Box3d& box);
// Uniform part of a transform: the cube root of |det|, world units per object unit.
double UniformScale(const Transform& t);

}  // namespace svolod::scene
