// Shared pieces of the scene readers (scene_json.cpp, scene_gltf.cpp) and scene.cpp.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "svolod/baker/material.h"
#include "svolod/scene/lod_selection.h"
#include "svolod/scene/scene.h"

namespace svolod::scene {

// A scene material: the Disney parameters and textures a bake filters, plus the emission that
// only the renderer uses (an SVO stores none).
struct MaterialEntry {
  baker::Material material;
  Vec3f emission{0, 0, 0};
};

// What a scene says about one mesh asset beyond its file.
struct MeshOverrides {
  int subdiv = -1, max_subdiv = 6;
  std::string displace_map;
  float displace_scale = 1, displace_bias = 0;
  std::optional<MaterialEntry> all_faces;        // "material"
  std::map<std::string, MaterialEntry> by_name;  // "materials"
};

// The cage with the overrides applied (materials, displacement) and its textures checked; the
// emission table per material into `emission` when given.
baker::PolyMesh ApplyOverrides(const std::string& name, baker::PolyMesh cage,
                               const MeshOverrides& o, std::vector<Vec3f>* emission);

// ApplyOverrides, then what the asset keeps of the cage (bounds, hash, counts). The cage is held.
MeshAsset MakeAsset(const std::string& name, baker::PolyMesh cage, const MeshOverrides& o);

// The cage of `file` as MakeAsset makes it with these overrides, imported when asked for. An
// import whose content hash is not `cage_hash`, the load's, throws InputError: the file changed.
CageHandle OnDemandCage(const std::filesystem::path& file, const std::string& name,
                        const MeshOverrides& o, const std::string& cage_hash);

// What the bake cache keys a cage by: its arrays, its materials' parameters and the contents of
// the texture files they read (XXH3-128, hex).
std::string CageContentHash(const baker::PolyMesh& cage);

// T * R * S with R a rotation of angle_degrees = rotate[3] about the axis rotate[0..2].
Transform TranslateRotateScale(Vec3f t, const std::vector<double>& rotate, Vec3f s);
double Determinant(const Transform& t);

// A path in a message (a JSON path, a node path) shortened to its start and end past 160
// characters: a 300-deep tree's path made a 3 KB error line.
std::string ShortForMessage(const std::string& path);

Scene LoadJsonScene(const std::filesystem::path& path, const SceneLoadOptions& options);
Scene LoadGltfScene(const std::filesystem::path& path);

// What one triangle costs the renderer: RenderScene's memory() for its vertices, indices,
// normals, material index and Embree's BVH, per triangle of the example city at lambda 0,
// rounded down. The estimate errs low, so a group is kept as an SVO only when it is clearly
// smaller (PrepareOptions::max_svo_fraction).
constexpr std::uint64_t kTriangleBytes = 100;

// "Model no more than the scene needs" for an instance rendered as triangles: its asset's fixed
// level, else PixelSubdivLevel.
int TriangleLevel(const MeshAsset& asset, const Instance& inst, const LodView& view);

}  // namespace svolod::scene
