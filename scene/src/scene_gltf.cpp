// glTF 2.0 files as scenes: the node hierarchy (the logical hierarchy of Section 4), each glTF
// mesh once as an asset that nodes instance, metallic-roughness materials mapped to Disney by the
// baker's importer (import.h), and the default scene's cameras
// (the first is the default; --camera-node picks another).
#include <cmath>

#include "scene_internal.h"
#include "svolod/baker/error.h"
#include "svolod/baker/import.h"

namespace svolod::scene {

namespace {

Transform FromColumnMajor(const std::array<double, 16>& c) {
  Transform t;
  for (int r = 0; r < 3; ++r)
    for (int col = 0; col < 4; ++col) t.m[r][col] = static_cast<float>(c[col * 4 + r]);
  return t;
}

}  // namespace

Scene LoadGltfScene(const std::filesystem::path& path) {
  baker::GltfScene gltf = baker::ImportGltfScene(path);
  Scene scene;
  scene.source = path;
  scene.warnings = std::move(gltf.warnings);
  // Meshes without triangles (all primitives skipped) are kept as assets so node indices stay
  // valid, and instanced by nobody.
  std::vector<int> asset_of(gltf.meshes.size(), -1);
  for (std::size_t m = 0; m < gltf.meshes.size(); ++m) {
    if (gltf.meshes[m].face_sizes.empty()) continue;
    asset_of[m] = static_cast<int>(scene.meshes.size());
    // glTF meshes are final surfaces, not subdivision cages (glTF has no subdivision): level 0,
    // or CAD parts would be rounded off by Loop subdivision.
    MeshOverrides as_authored;
    as_authored.subdiv = 0;
    scene.meshes.push_back(
        MakeAsset("mesh_" + std::to_string(m), std::move(gltf.meshes[m]), as_authored));
  }
  const std::size_t count = gltf.nodes.size();
  for (std::size_t i = 0; i < count; ++i) {
    const baker::GltfNode& g = gltf.nodes[i];
    SceneNode n;
    n.name = g.name.empty() ? "node_" + std::to_string(i) : g.name;
    n.local = FromColumnMajor(g.matrix);
    n.mesh = g.mesh >= 0 ? asset_of[static_cast<std::size_t>(g.mesh)] : -1;
    n.children = g.children;
    scene.nodes.push_back(std::move(n));
  }
  // glTF 2.0 Section 3.5.1: the nodes form disjoint strict trees. Anything else (two parents, a
  // cycle) is refused here so the LOD selection can recurse without guards.
  std::vector<int> seen(count, 0);
  std::vector<int> stack = gltf.roots;
  while (!stack.empty()) {
    const int n = stack.back();
    stack.pop_back();
    if (seen[static_cast<std::size_t>(n)]++)
      throw baker::InputError(path.string() + ": node '" +
                              scene.nodes[static_cast<std::size_t>(n)].name +
                              "' is reached twice (two parents or a cycle)");
    for (int c : gltf.nodes[static_cast<std::size_t>(n)].children) stack.push_back(c);
  }
  scene.roots = gltf.roots;

  // Every camera node of the default scene, in document order (depth first, children in their
  // order); the first is the default. glTF cameras look down their -Z with +Y up.
  std::vector<std::pair<int, Transform>> walk;
  for (auto r = scene.roots.rbegin(); r != scene.roots.rend(); ++r)
    walk.push_back({*r, Transform::Identity()});
  while (!walk.empty()) {
    const auto [n, parent] = walk.back();
    walk.pop_back();
    const SceneNode& node = scene.nodes[static_cast<std::size_t>(n)];
    const Transform world = Compose(parent, node.local);
    const int cam = gltf.nodes[static_cast<std::size_t>(n)].camera;
    if (cam >= 0 && cam < static_cast<int>(gltf.cameras.size())) {
      const baker::GltfCamera& g = gltf.cameras[static_cast<std::size_t>(cam)];
      if (g.perspective) {
        NamedCamera named{node.name, n, cam, g.name, {}};
        runtime::Camera& c = named.spec.camera;
        c.eye = world.Point({0, 0, 0});
        c.target = c.eye + Normalize(world.Vector({0, 0, -1}));
        c.up = Normalize(world.Vector({0, 1, 0}));
        c.vertical_fov_degrees = static_cast<float>(g.yfov * 180.0 / M_PI);
        scene.cameras.push_back(std::move(named));
      } else {
        scene.warnings.push_back(path.string() + ": camera node '" + node.name +
                                 "' is orthographic; svolod renders perspective cameras only");
      }
    }
    for (auto c = node.children.rbegin(); c != node.children.rend(); ++c)
      walk.push_back({*c, world});
  }
  if (!scene.cameras.empty()) scene.camera = scene.cameras.front().spec;
  return scene;
}

}  // namespace svolod::scene
