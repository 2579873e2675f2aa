#include "svolod/scene/scene.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>

#include "scene_internal.h"
#include "svolod/baker/error.h"
#include "svolod/baker/import.h"
#include "svolod/baker/tessellate.h"
#include "svolod/format/limits.h"
#include "svolod/format/spec.h"
#include "svolod/scene/bake_cache.h"
#include "svolod/scene/resource_estimate.h"

namespace svolod::scene {

bool MeshAsset::emissive() const {
  return std::any_of(emission.begin(), emission.end(), [](Vec3f e) { return MaxComponent(e) > 0; });
}

namespace {

std::string LowerExtension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

}  // namespace

bool IsSceneFile(const std::filesystem::path& path) {
  const std::string ext = LowerExtension(path);
  return ext == ".json" || ext == ".gltf" || ext == ".glb";
}

const NamedCamera& FindCamera(const Scene& scene, const std::string& name_or_index) {
  for (const NamedCamera& c : scene.cameras)
    if (c.node_name == name_or_index) return c;
  int index = -1;
  const auto [end, error] =
      std::from_chars(name_or_index.data(), name_or_index.data() + name_or_index.size(), index);
  if (error == std::errc() && end == name_or_index.data() + name_or_index.size())
    for (const NamedCamera& c : scene.cameras)
      if (c.camera == index) return c;
  std::string list;
  for (const NamedCamera& c : scene.cameras)
    list += (list.empty() ? "" : ", ") +
            ("'" + c.node_name + "' (camera " + std::to_string(c.camera) + ")");
  throw baker::InputError(scene.source.string() + ": no camera node named '" + name_or_index +
                          "' and no camera of that index; " +
                          (list.empty() ? "the scene has no camera nodes" : "it has " + list));
}

Scene LoadScene(const std::filesystem::path& path, const SceneLoadOptions& options) {
  const std::string ext = LowerExtension(path);
  if (ext == ".json") return LoadJsonScene(path, options);
  if (ext == ".gltf" || ext == ".glb") return LoadGltfScene(path);
  throw baker::InputError(path.string() + ": not a scene file (expected .json, .gltf or .glb)");
}

std::string CageContentHash(const baker::PolyMesh& c) {
  ContentHasher h;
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
    for (const format::DisneyScalar& s : format::kDisneyScalars)
      h.Number(format::Scalar(m.params, s));
    for (float x : {m.displacement.scale, m.displacement.bias, m.alpha, m.alpha_cutoff})
      h.Number(x);
    h.Integer(static_cast<std::uint64_t>(m.alpha_mode));
    const baker::MaterialTextures& t = m.textures;
    for (const std::string* path : {&t.base_color, &t.roughness, &t.metallic, &t.metallic_roughness,
                                    &t.normal, &t.displacement, &t.alpha})
      h.Text(path->empty() ? "" : FileContentHash(*path));
    h.Integer(t.alpha_from_first_channel);
  }
  return h.Hex();
}

baker::PolyMesh ApplyOverrides(const std::string& name, baker::PolyMesh cage,
                               const MeshOverrides& o, std::vector<Vec3f>* emission) {
  // The importers' emission (glTF emissiveFactor, MTL Ke); the scene's materials override it.
  std::vector<Vec3f> e;
  for (const baker::Material& m : cage.materials)
    e.push_back({m.emission[0], m.emission[1], m.emission[2]});
  if (o.all_faces) {
    cage.materials = {o.all_faces->material};
    cage.face_materials.clear();
    e = {o.all_faces->emission};
  }
  for (std::size_t i = 0; i < cage.materials.size(); ++i) {
    const auto it = o.by_name.find(cage.materials[i].name);
    if (it == o.by_name.end()) continue;
    cage.materials[i] = it->second.material;
    cage.materials[i].name = it->first;  // face_materials keep pointing at the slot
    e[i] = it->second.emission;
  }
  if (!o.displace_map.empty())
    for (baker::Material& m : cage.materials) {
      m.textures.displacement = o.displace_map;
      m.displacement = {o.displace_scale, o.displace_bias};
    }
  // Fail at load, naming the asset, rather than minutes later in a bake.
  for (const baker::Material& m : cage.materials) {
    const baker::MaterialTextures& t = m.textures;
    for (const std::string* path : {&t.base_color, &t.roughness, &t.metallic, &t.metallic_roughness,
                                    &t.normal, &t.displacement, &t.alpha})
      if (!path->empty() && !std::filesystem::is_regular_file(*path))
        throw baker::InputError(cage.source + ": mesh '" + name + "': material '" + m.name +
                                "': texture '" + *path + "': no such file");
  }
  if (emission) *emission = std::move(e);
  return cage;
}

MeshAsset MakeAsset(const std::string& name, baker::PolyMesh imported, const MeshOverrides& o) {
  MeshAsset asset;
  asset.name = name;
  asset.subdiv = o.subdiv;
  asset.max_subdiv = o.max_subdiv;
  baker::PolyMesh cage = ApplyOverrides(name, std::move(imported), o, &asset.emission);
  // Heights are read in [0, 1]: the offset scale * h + bias lies between these two.
  float pad = 0;
  for (const baker::Material& m : cage.materials)
    if (!m.textures.displacement.empty())
      pad = std::max({pad, std::abs(m.displacement.bias),
                      std::abs(m.displacement.scale + m.displacement.bias)});
  // The limit surface lies in the cage's convex hull, so its box bounds the tessellation.
  const Box3f b = baker::ComputeBounds(cage.positions);
  for (int a = 0; a < 3; ++a) {
    asset.bounds.min[a] = static_cast<double>(b.min[a]) - pad;
    asset.bounds.max[a] = static_cast<double>(b.max[a]) + pad;
  }
  asset.median_edge_length = baker::MedianEdgeLength(cage);
  asset.cage_area = CageArea(cage);
  asset.materials = cage.materials;
  asset.cage_hash = CageContentHash(cage);
  asset.face_counts = baker::CountCageFaces(cage);
  asset.cage_bytes = CageBytes(cage);
  asset.cage = CageHandle(std::move(cage));
  return asset;
}

CageHandle OnDemandCage(const std::filesystem::path& file, const std::string& name,
                        const MeshOverrides& o, const std::string& cage_hash) {
  // Only the overrides and the hash: the asset's measures (median edge, area, bounds) are the
  // load's.
  return CageHandle([=]() {
    baker::PolyMesh cage = ApplyOverrides(name, baker::ImportMesh(file), o, nullptr);
    if (CageContentHash(cage) != cage_hash)
      throw baker::InputError(file.string() + ": mesh '" + name +
                              "': the file changed after the scene was loaded; render again");
    return std::make_shared<const baker::PolyMesh>(std::move(cage));
  });
}

Transform TranslateRotateScale(Vec3f t, const std::vector<double>& rotate, Vec3f s) {
  // Rodrigues' rotation formula, R = I cos + (1 - cos) a a^T + sin [a]x.
  double ax = rotate[0], ay = rotate[1], az = rotate[2];
  const double len = std::sqrt(ax * ax + ay * ay + az * az);
  const double angle = rotate[3] * M_PI / 180;
  double r[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  if (len > 0 && angle != 0) {
    ax /= len, ay /= len, az /= len;
    const double c = std::cos(angle), sn = std::sin(angle), k = 1 - c;
    const double rot[3][3] = {{c + ax * ax * k, ax * ay * k - az * sn, ax * az * k + ay * sn},
                              {ay * ax * k + az * sn, c + ay * ay * k, ay * az * k - ax * sn},
                              {az * ax * k - ay * sn, az * ay * k + ax * sn, c + az * az * k}};
    std::copy(&rot[0][0], &rot[0][0] + 9, &r[0][0]);
  }
  Transform m;
  const float scale[3] = {s.x, s.y, s.z};
  const float translate[3] = {t.x, t.y, t.z};
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col) m.m[row][col] = static_cast<float>(r[row][col]) * scale[col];
    m.m[row][3] = translate[row];
  }
  return m;
}

double Determinant(const Transform& t) {
  const auto& m = t.m;
  return static_cast<double>(m[0][0]) * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
         static_cast<double>(m[0][1]) * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
         static_cast<double>(m[0][2]) * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

Transform Compose(const Transform& a, const Transform& b) {
  Transform out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) {
      float v = c == 3 ? a.m[r][3] : 0;
      for (int k = 0; k < 3; ++k) v += a.m[r][k] * b.m[k][c];
      out.m[r][c] = v;
    }
  return out;
}

Box3d TransformBox(const Transform& t, const Box3d& box) {
  Box3d out;
  for (int a = 0; a < 3; ++a) out.min[a] = 1e300, out.max[a] = -1e300;
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3f p = t.Point({static_cast<float>((corner & 1) ? box.max[0] : box.min[0]),
                             static_cast<float>((corner & 2) ? box.max[1] : box.min[1]),
                             static_cast<float>((corner & 4) ? box.max[2] : box.min[2])});
    for (int a = 0; a < 3; ++a) {
      out.min[a] = std::min(out.min[a], static_cast<double>(p[a]));
      out.max[a] = std::max(out.max[a], static_cast<double>(p[a]));
    }
  }
  return out;
}

double UniformScale(const Transform& t) {
  return std::cbrt(std::abs(Determinant(t)));
}

namespace {

// Depth-first over the node tree from the roots, parents before children. The JSON reader builds
// trees and the glTF reader refuses anything else; the bound stops a hand-built cyclic Scene.
template <typename Visit>
void WalkNodes(const Scene& scene, Visit&& visit) {
  std::vector<int> stack(scene.roots.rbegin(), scene.roots.rend());
  std::vector<int> parent(scene.nodes.size(), -1);
  std::size_t visited = 0;
  while (!stack.empty()) {
    const int n = stack.back();
    stack.pop_back();
    if (++visited > scene.nodes.size())
      throw baker::InputError(scene.source.string() + ": the node hierarchy has a cycle");
    visit(n, parent[static_cast<std::size_t>(n)]);
    const auto& children = scene.nodes[static_cast<std::size_t>(n)].children;
    for (auto c = children.rbegin(); c != children.rend(); ++c) {
      parent[static_cast<std::size_t>(*c)] = n;
      stack.push_back(*c);
    }
  }
}

}  // namespace

std::vector<std::string> NodePaths(const Scene& scene) {
  std::vector<std::string> paths(scene.nodes.size());
  WalkNodes(scene, [&](int n, int parent) {
    const std::string& name = scene.nodes[static_cast<std::size_t>(n)].name;
    paths[static_cast<std::size_t>(n)] =
        parent < 0 ? name : paths[static_cast<std::size_t>(parent)] + "/" + name;
  });
  return paths;
}

std::string ShortForMessage(const std::string& path) {
  constexpr std::size_t kMax = 160, kHead = 60, kTail = 90;
  if (path.size() <= kMax) return path;
  return path.substr(0, kHead) + " ... " + path.substr(path.size() - kTail);
}

namespace {

// An instance the renderer can trace: a finite, invertible transform (a scale of 0 collapses the
// mesh to nothing a ray can hit, and its normals to NaN) and world bounds within what float rays
// resolve. Throws InputError naming the scene, the node and the value.
void CheckInstance(const Scene& scene, const Instance& inst) {
  const auto fail = [&](const std::string& problem) {
    throw baker::InputError(scene.source.string() + ": node '" + ShortForMessage(inst.path) +
                            "': " + problem);
  };
  for (const auto& row : inst.to_world.m)
    for (float x : row)
      if (!std::isfinite(x)) fail("its transform is not finite");
  const double det = Determinant(inst.to_world);
  if (!(std::abs(det) > 0) || !std::isfinite(det))
    fail("its transform is singular (a scale of 0), determinant " + std::to_string(det));
  for (int a = 0; a < 3; ++a)
    for (double x : {inst.world_bounds.min[a], inst.world_bounds.max[a]})
      if (!(std::abs(x) <= format::kMaxCoordinate))
        fail("it reaches the coordinate " + std::to_string(x) +
             ", beyond the 1e15 that float rays resolve");
}

}  // namespace

std::vector<Instance> FlattenInstances(const Scene& scene) {
  std::vector<Instance> out;
  std::vector<Transform> world(scene.nodes.size());
  const std::vector<std::string> paths = NodePaths(scene);
  WalkNodes(scene, [&](int n, int parent) {
    const SceneNode& node = scene.nodes[static_cast<std::size_t>(n)];
    world[static_cast<std::size_t>(n)] =
        parent < 0 ? node.local : Compose(world[static_cast<std::size_t>(parent)], node.local);
    if (node.mesh < 0) return;
    Instance inst;
    inst.node = n;
    inst.mesh = node.mesh;
    inst.to_world = world[static_cast<std::size_t>(n)];
    inst.world_bounds =
        TransformBox(inst.to_world, scene.meshes[static_cast<std::size_t>(node.mesh)].bounds);
    inst.path = paths[static_cast<std::size_t>(n)];
    CheckInstance(scene, inst);
    out.push_back(std::move(inst));
  });
  return out;
}

}  // namespace svolod::scene
