// glTF 2.0 (.gltf, .glb) through tinygltf: the TRIANGLES primitives of the default scene, node
// transforms applied, flattened into one PolyMesh with metallic-roughness materials mapped to
// Disney (import.h). Debian's tinygltf 2.7 is built without TINYGLTF_ENABLE_DRACO, so primitives
// with KHR_draco_mesh_compression are decoded here with Draco from their buffer view.
#include <dlfcn.h>
#include <draco/mesh/mesh.h>
#include <tiny_gltf.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <unordered_map>

#include "import_internal.h"
#include "svolod/baker/json_input.h"

namespace svolod::baker::import {
namespace {

using Matrix = std::array<double, 16>;  // column-major, as glTF stores it
constexpr Matrix kIdentity = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

Matrix Multiply(const Matrix& a, const Matrix& b) {
  Matrix m{};
  for (int col = 0; col < 4; ++col)
    for (int row = 0; row < 4; ++row)
      for (int k = 0; k < 4; ++k) m[col * 4 + row] += a[k * 4 + row] * b[col * 4 + k];
  return m;
}

// glTF 2.0 Section 3.5.3: M = T * R * S, unless the node gives a matrix.
Matrix NodeMatrix(const tinygltf::Node& node) {
  if (node.matrix.size() == 16) {
    Matrix m;
    std::copy(node.matrix.begin(), node.matrix.end(), m.begin());
    return m;
  }
  Matrix m = kIdentity;
  if (node.rotation.size() == 4) {
    const double x = node.rotation[0], y = node.rotation[1], z = node.rotation[2],
                 w = node.rotation[3];
    m = {1 - 2 * (y * y + z * z),
         2 * (x * y + z * w),
         2 * (x * z - y * w),
         0,
         2 * (x * y - z * w),
         1 - 2 * (x * x + z * z),
         2 * (y * z + x * w),
         0,
         2 * (x * z + y * w),
         2 * (y * z - x * w),
         1 - 2 * (x * x + y * y),
         0,
         0,
         0,
         0,
         1};
  }
  if (node.scale.size() == 3)
    for (int col = 0; col < 3; ++col)
      for (int row = 0; row < 3; ++row) m[col * 4 + row] *= node.scale[col];
  if (node.translation.size() == 3)
    for (int row = 0; row < 3; ++row) m[12 + row] = node.translation[row];
  return m;
}

double Determinant3(const Matrix& m) {
  return m[0] * (m[5] * m[10] - m[9] * m[6]) - m[4] * (m[1] * m[10] - m[9] * m[2]) +
         m[8] * (m[1] * m[6] - m[5] * m[2]);
}

// One primitive's vertices before welding and transformation.
struct Primitive {
  // As the accessors hold them: read in place by ConvertValue and hashed by their bits.
  std::vector<std::array<float, 3>> positions;
  std::vector<std::array<float, 2>> uvs;  // empty or one per position, glTF convention (v down)
  std::vector<std::uint32_t> indices;
};

class GltfImporter {
 public:
  GltfImporter(const std::filesystem::path& path, const tinygltf::Model& model)
      : path_(path), dir_(path.parent_path()), model_(model) {}

  PolyMesh Run() {
    int scene = model_.defaultScene;
    if (scene < 0 && !model_.scenes.empty()) scene = 0;
    if (scene >= static_cast<int>(model_.scenes.size())) Fail(path_, "default scene out of range");
    if (scene >= 0) {
      for (int node : model_.scenes[static_cast<std::size_t>(scene)].nodes)
        VisitNode(node, kIdentity, 0);
    } else {
      // No scene at all: the file is a mesh library; take each mesh once, untransformed.
      for (std::size_t m = 0; m < model_.meshes.size(); ++m)
        AddMesh(static_cast<int>(m), kIdentity);
    }
    if (skipped_primitives_ > 0)
      Note(path_, std::to_string(skipped_primitives_) +
                      " primitive(s) of mode points/lines/strips/fans skipped");
    if (degenerate_ > 0)
      Note(path_, std::to_string(degenerate_) + " degenerate triangle(s) dropped");
    if (mesh_.face_sizes.empty()) Fail(path_, "the default scene has no triangles");
    if (!any_uvs_) {
      mesh_.uvs.clear();
      mesh_.face_uvs.clear();
    }
    return std::move(mesh_);
  }

  // Each glTF mesh on its own, untransformed, and the hierarchy that instances them.
  GltfScene RunScene() {
    GltfScene out;
    for (std::size_t m = 0; m < model_.meshes.size(); ++m) {
      mesh_ = PolyMesh{};
      mesh_.source = path_.string() + "#mesh" + std::to_string(m);
      material_slots_.clear();
      no_uv_slot_ = kNone;
      any_uvs_ = false;
      AddMesh(static_cast<int>(m), kIdentity);
      if (!any_uvs_) {
        mesh_.uvs.clear();
        mesh_.face_uvs.clear();
      }
      if (mesh_.materials.empty()) mesh_.materials.emplace_back();
      out.meshes.push_back(std::move(mesh_));
    }
    if (skipped_primitives_ > 0)
      Note(path_, std::to_string(skipped_primitives_) +
                      " primitive(s) of mode points/lines/strips/fans skipped");
    if (degenerate_ > 0)
      Note(path_, std::to_string(degenerate_) + " degenerate triangle(s) dropped");
    const int count = static_cast<int>(model_.nodes.size());
    for (const tinygltf::Node& node : model_.nodes) {
      GltfNode n;
      n.name = node.name;
      n.matrix = NodeMatrix(node);
      n.mesh = node.mesh;
      n.camera = node.camera;
      if (n.mesh >= static_cast<int>(model_.meshes.size()))
        Fail(path_, "node '" + node.name + "' has a mesh index out of range");
      for (int child : node.children) {
        if (child < 0 || child >= count)
          Fail(path_, "node '" + node.name + "' has a child index out of range");
        n.children.push_back(child);
      }
      out.nodes.push_back(std::move(n));
    }
    int scene = model_.defaultScene;
    if (scene < 0 && !model_.scenes.empty()) scene = 0;
    if (scene >= static_cast<int>(model_.scenes.size())) Fail(path_, "default scene out of range");
    if (scene >= 0) {
      for (int node : model_.scenes[static_cast<std::size_t>(scene)].nodes) {
        if (node < 0 || node >= count) Fail(path_, "scene node index out of range");
        out.roots.push_back(node);
      }
    } else {  // no scene: every node without a parent is a root
      std::vector<bool> child(static_cast<std::size_t>(count), false);
      for (const GltfNode& n : out.nodes)
        for (int c : n.children) child[static_cast<std::size_t>(c)] = true;
      for (int i = 0; i < count; ++i)
        if (!child[static_cast<std::size_t>(i)]) out.roots.push_back(i);
    }
    for (const tinygltf::Camera& c : model_.cameras) {
      GltfCamera camera;
      camera.name = c.name;
      camera.perspective = c.type == "perspective";
      if (camera.perspective) {
        camera.yfov = c.perspective.yfov;
        camera.aspect_ratio = c.perspective.aspectRatio;
      }
      out.cameras.push_back(camera);
    }
    return out;
  }

 private:
  void VisitNode(int index, const Matrix& parent, int depth) {
    if (index < 0 || index >= static_cast<int>(model_.nodes.size()))
      Fail(path_, "node index " + std::to_string(index) + " out of range");
    // A valid hierarchy is a forest (glTF 2.0, 3.5.1), whose walk visits each node once: more
    // visits mean a node with two parents or a cycle, and shared subtrees would multiply
    // without bound (node i with children [i+1, i+1]). The recursion's depth is bounded too.
    if (++visited_nodes_ > model_.nodes.size())
      Fail(path_, "a node is reached twice (two parents or a cycle)");
    if (depth > kMaxNodeDepth)
      Fail(path_, "the node hierarchy is deeper than " + std::to_string(kMaxNodeDepth) + " levels");
    const tinygltf::Node& node = model_.nodes[static_cast<std::size_t>(index)];
    const Matrix world = Multiply(parent, NodeMatrix(node));
    if (node.mesh >= 0) AddMesh(node.mesh, world);
    for (int child : node.children) VisitNode(child, world, depth + 1);
  }

  void AddMesh(int index, const Matrix& world) {
    if (index >= static_cast<int>(model_.meshes.size()))
      Fail(path_, "mesh index " + std::to_string(index) + " out of range");
    for (const tinygltf::Primitive& p : model_.meshes[static_cast<std::size_t>(index)].primitives) {
      if (p.mode != TINYGLTF_MODE_TRIANGLES && p.mode != -1) {
        ++skipped_primitives_;
        continue;
      }
      const auto draco = p.extensions.find("KHR_draco_mesh_compression");
      Primitive prim =
          draco != p.extensions.end() ? ReadDracoPrimitive(p, draco->second) : ReadPrimitive(p);
      Append(prim, world, MaterialSlot(p.material));
    }
  }

  // --- accessors -------------------------------------------------------------------------------

  // Bytes of element `i` of an accessor, bounds-checked against its buffer view and buffer.
  struct AccessorData {
    const unsigned char* base = nullptr;
    std::size_t stride = 0, count = 0;
    int component_type = 0, components = 0;
    bool normalized = false;
  };

  // The view lies within its buffer, checked without overflow.
  static bool ViewFits(const tinygltf::BufferView& view, const tinygltf::Buffer& buffer) {
    return view.byteOffset <= buffer.data.size() &&
           view.byteLength <= buffer.data.size() - view.byteOffset;
  }

  AccessorData Access(int index, const char* what) const {
    if (index < 0 || index >= static_cast<int>(model_.accessors.size()))
      Fail(path_, std::string(what) + " accessor index out of range");
    const tinygltf::Accessor& a = model_.accessors[static_cast<std::size_t>(index)];
    if (a.sparse.isSparse) Fail(path_, std::string(what) + " uses a sparse accessor (unsupported)");
    if (a.bufferView < 0 || a.bufferView >= static_cast<int>(model_.bufferViews.size()))
      Fail(path_, std::string(what) + " accessor has no buffer view");
    const tinygltf::BufferView& view = model_.bufferViews[static_cast<std::size_t>(a.bufferView)];
    if (view.buffer < 0 || view.buffer >= static_cast<int>(model_.buffers.size()))
      Fail(path_, std::string(what) + " buffer index out of range");
    const tinygltf::Buffer& buffer = model_.buffers[static_cast<std::size_t>(view.buffer)];
    const int stride = a.ByteStride(view);
    const int component_size =
        tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(a.componentType));
    const int components = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type));
    if (stride <= 0 || component_size <= 0 || components <= 0)
      Fail(path_, std::string(what) + " accessor has an invalid type or stride");
    const std::size_t element =
        static_cast<std::size_t>(component_size) * static_cast<std::size_t>(components);
    // Every bound without overflow: offsets near 2^64 must not wrap round into range.
    if (!ViewFits(view, buffer) || a.byteOffset > view.byteLength)
      Fail(path_, std::string(what) + " accessor reaches past its buffer");
    const std::size_t room = view.byteLength - a.byteOffset;
    if (a.count > 0 &&
        (element > room || (a.count - 1) > (room - element) / static_cast<std::size_t>(stride)))
      Fail(path_, std::string(what) + " accessor reaches past its buffer");
    AccessorData d;
    d.base = buffer.data.data() + view.byteOffset + a.byteOffset;
    d.stride = static_cast<std::size_t>(stride);
    d.count = a.count;
    d.component_type = a.componentType;
    d.components = components;
    d.normalized = a.normalized;
    return d;
  }

  // Component k of element i as float (glTF 2.0 Section 3.11: normalized integers).
  static float ReadFloat(const AccessorData& d, std::size_t i, int k) {
    const unsigned char* p = d.base + i * d.stride;
    const auto read = [&](auto zero) {
      decltype(zero) v;
      std::memcpy(&v, p + static_cast<std::size_t>(k) * sizeof(v), sizeof(v));
      return v;
    };
    switch (d.component_type) {
      case TINYGLTF_COMPONENT_TYPE_FLOAT:
        return read(0.0f);
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
        const float v = read(std::uint8_t{});
        return d.normalized ? v / 255.0f : v;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        const float v = read(std::uint16_t{});
        return d.normalized ? v / 65535.0f : v;
      }
      case TINYGLTF_COMPONENT_TYPE_BYTE: {
        const float v = read(std::int8_t{});
        return d.normalized ? std::max(v / 127.0f, -1.0f) : v;
      }
      case TINYGLTF_COMPONENT_TYPE_SHORT: {
        const float v = read(std::int16_t{});
        return d.normalized ? std::max(v / 32767.0f, -1.0f) : v;
      }
      default:
        return 0;  // rejected by the callers
    }
  }

  // An accessor of N-component vectors (POSITION: 3, TEXCOORD_0: 2) as floats.
  template <std::size_t N>
  std::vector<std::array<float, N>> ReadVectors(int accessor, const char* attribute) const {
    const AccessorData d = Access(accessor, attribute);
    if (d.components != static_cast<int>(N) || d.component_type == TINYGLTF_COMPONENT_TYPE_INT ||
        d.component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT ||
        d.component_type == TINYGLTF_COMPONENT_TYPE_DOUBLE)
      Fail(path_, std::string(attribute) + " is not a VEC" + std::to_string(N) +
                      " of floats or normalized integers");
    std::vector<std::array<float, N>> out(d.count);
    for (std::size_t i = 0; i < d.count; ++i)
      for (std::size_t k = 0; k < N; ++k) out[i][k] = ReadFloat(d, i, static_cast<int>(k));
    return out;
  }

  std::vector<std::uint32_t> ReadIndices(int accessor) const {
    const AccessorData d = Access(accessor, "indices");
    if (d.components != 1) Fail(path_, "indices accessor is not SCALAR");
    std::vector<std::uint32_t> out(d.count);
    for (std::size_t i = 0; i < d.count; ++i) {
      const unsigned char* p = d.base + i * d.stride;
      switch (d.component_type) {
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
          out[i] = *p;
          break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
          std::uint16_t v;
          std::memcpy(&v, p, sizeof(v));
          out[i] = v;
          break;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
          std::memcpy(&out[i], p, sizeof(out[i]));
          break;
        default:
          Fail(path_, "indices are not unsigned integers");
      }
    }
    return out;
  }

  static int AttributeAccessor(const tinygltf::Primitive& p, const char* name) {
    const auto it = p.attributes.find(name);
    return it == p.attributes.end() ? -1 : it->second;
  }

  Primitive ReadPrimitive(const tinygltf::Primitive& p) const {
    Primitive prim;
    const int position = AttributeAccessor(p, "POSITION");
    if (position < 0) Fail(path_, "a primitive has no POSITION");
    prim.positions = ReadVectors<3>(position, "POSITION");
    if (const int uv = AttributeAccessor(p, "TEXCOORD_0"); uv >= 0) {
      prim.uvs = ReadVectors<2>(uv, "TEXCOORD_0");
      if (prim.uvs.size() != prim.positions.size())
        Fail(path_, "TEXCOORD_0 and POSITION counts differ");
    }
    if (p.indices >= 0) {
      prim.indices = ReadIndices(p.indices);
    } else {  // non-indexed: consecutive vertex triples
      prim.indices.resize(prim.positions.size());
      for (std::size_t i = 0; i < prim.indices.size(); ++i)
        prim.indices[i] = static_cast<std::uint32_t>(i);
    }
    return prim;
  }

  // KHR_draco_mesh_compression: {"bufferView": n, "attributes": {"POSITION": draco id, ...}}.
  Primitive ReadDracoPrimitive(const tinygltf::Primitive&, const tinygltf::Value& ext) const {
    if (!ext.IsObject() || !ext.Has("bufferView") || !ext.Get("bufferView").IsNumber() ||
        !ext.Has("attributes") || !ext.Get("attributes").IsObject())
      Fail(path_, "malformed KHR_draco_mesh_compression extension");
    const int view_index = ext.Get("bufferView").GetNumberAsInt();
    if (view_index < 0 || view_index >= static_cast<int>(model_.bufferViews.size()))
      Fail(path_, "KHR_draco_mesh_compression buffer view out of range");
    const tinygltf::BufferView& view = model_.bufferViews[static_cast<std::size_t>(view_index)];
    if (view.buffer < 0 || view.buffer >= static_cast<int>(model_.buffers.size()) ||
        !ViewFits(view, model_.buffers[static_cast<std::size_t>(view.buffer)]))
      Fail(path_, "KHR_draco_mesh_compression buffer view reaches past its buffer");
    const auto* bytes = reinterpret_cast<const char*>(
        model_.buffers[static_cast<std::size_t>(view.buffer)].data.data() + view.byteOffset);
    const std::unique_ptr<draco::Mesh> dmesh = DecodeDracoMesh(path_, bytes, view.byteLength);

    const tinygltf::Value& attributes = ext.Get("attributes");
    const auto attribute = [&](const char* name,
                               int min_components) -> const draco::PointAttribute* {
      if (!attributes.Has(name) || !attributes.Get(name).IsNumber()) return nullptr;
      const int id = attributes.Get(name).GetNumberAsInt();
      const draco::PointAttribute* a =
          id < 0 ? nullptr : dmesh->GetAttributeByUniqueId(static_cast<std::uint32_t>(id));
      if (!a || a->num_components() < min_components)
        Fail(path_, std::string("Draco attribute for ") + name + " missing or too small");
      return a;
    };
    const draco::PointAttribute* position = attribute("POSITION", 3);
    if (!position) Fail(path_, "a Draco primitive has no POSITION");
    const draco::PointAttribute* texcoord = attribute("TEXCOORD_0", 2);

    // glTF vertices are Draco points (every attribute indexed alike).
    Primitive prim;
    const std::size_t points = dmesh->num_points();
    prim.positions.resize(points);
    if (texcoord) prim.uvs.resize(points);
    for (draco::PointIndex i(0); i < dmesh->num_points(); ++i) {
      if (!position->ConvertValue<float>(position->mapped_index(i), 3,
                                         prim.positions[i.value()].data()))
        Fail(path_, "Draco POSITION values cannot be read as floats");
      if (texcoord &&
          !texcoord->ConvertValue<float>(texcoord->mapped_index(i), 2, prim.uvs[i.value()].data()))
        Fail(path_, "Draco TEXCOORD_0 values cannot be read as floats");
    }
    prim.indices.reserve(3 * std::size_t{dmesh->num_faces()});
    for (draco::FaceIndex f(0); f < dmesh->num_faces(); ++f)
      for (int c = 0; c < 3; ++c) prim.indices.push_back(dmesh->face(f)[c].value());
    return prim;
  }

  // --- flattening ------------------------------------------------------------------------------

  std::uint32_t MaterialSlot(int gltf_material) {
    const auto found = material_slots_.find(gltf_material);
    if (found != material_slots_.end()) return found->second;
    Material m;
    if (gltf_material >= static_cast<int>(model_.materials.size()))
      Fail(path_, "material index out of range");
    if (gltf_material >= 0) m = ConvertMaterial(gltf_material);
    // Names must be unique for ApplyMaterials; glTF names are optional and free.
    for (const Material& other : mesh_.materials)
      if (other.name == m.name) m.name.append("_").append(std::to_string(gltf_material));
    const auto slot = static_cast<std::uint32_t>(mesh_.materials.size());
    mesh_.materials.push_back(std::move(m));
    material_slots_.emplace(gltf_material, slot);
    return slot;
  }

  std::string TexturePath(int texture_index, int tex_coord, const char* what) {
    if (texture_index < 0) return {};
    if (texture_index >= static_cast<int>(model_.textures.size()))
      Fail(path_, std::string(what) + " texture index out of range");
    if (tex_coord != 0)
      Note(path_, std::string(what) + " uses TEXCOORD_" + std::to_string(tex_coord) +
                      "; only TEXCOORD_0 is imported");
    const int source = model_.textures[static_cast<std::size_t>(texture_index)].source;
    if (source < 0 || source >= static_cast<int>(model_.images.size())) {
      Note(path_, std::string(what) + " texture has no image; skipped");
      return {};
    }
    const std::string& uri = model_.images[static_cast<std::size_t>(source)].uri;
    if (uri.empty() || uri.rfind("data:", 0) == 0) {
      Note(path_, std::string(what) +
                      " image is embedded in the file; skipped (textures are read "
                      "from files)");
      return {};
    }
    return ResolveTexturePath(dir_, uri);
  }

  Material ConvertMaterial(int index) {
    const tinygltf::Material& g = model_.materials[static_cast<std::size_t>(index)];
    const tinygltf::PbrMetallicRoughness& pbr = g.pbrMetallicRoughness;
    Material m;
    m.name = g.name.empty() ? "material_" + std::to_string(index) : g.name;
    const auto unit = [](double x) { return static_cast<float>(std::clamp(x, 0.0, 1.0)); };
    for (std::size_t c = 0; c < 3 && c < pbr.baseColorFactor.size(); ++c)
      m.params.base_color[c] = unit(pbr.baseColorFactor[c]);
    m.params.metallic = unit(pbr.metallicFactor);
    m.params.roughness = unit(pbr.roughnessFactor);
    m.params.specular = 0.5f;  // glTF's dielectric F0 of 0.04 is Disney's specular 0.5
    m.textures.base_color =
        TexturePath(pbr.baseColorTexture.index, pbr.baseColorTexture.texCoord, "baseColorTexture");
    m.textures.metallic_roughness =
        TexturePath(pbr.metallicRoughnessTexture.index, pbr.metallicRoughnessTexture.texCoord,
                    "metallicRoughnessTexture");
    m.textures.normal =
        TexturePath(g.normalTexture.index, g.normalTexture.texCoord, "normalTexture");
    double strength = 1;
    if (const auto ext = g.extensions.find("KHR_materials_emissive_strength");
        ext != g.extensions.end() && ext->second.Has("emissiveStrength") &&
        ext->second.Get("emissiveStrength").IsNumber())
      strength = ext->second.Get("emissiveStrength").GetNumberAsDouble();
    for (std::size_t c = 0; c < 3 && c < g.emissiveFactor.size(); ++c) {
      const double e = g.emissiveFactor[c] * strength;
      m.emission[c] = std::isfinite(e) && e > 0 ? static_cast<float>(e) : 0.0f;
    }
    m.textures.emission =
        TexturePath(g.emissiveTexture.index, g.emissiveTexture.texCoord, "emissiveTexture");
    if (g.alphaMode == "MASK" || g.alphaMode == "BLEND") {
      m.alpha_mode = g.alphaMode == "MASK" ? AlphaMode::kMask : AlphaMode::kBlend;
      m.alpha = pbr.baseColorFactor.size() == 4 ? unit(pbr.baseColorFactor[3]) : 1.0f;
      m.alpha_cutoff = unit(g.alphaCutoff);
      m.textures.alpha = m.textures.base_color;
    } else if (!g.alphaMode.empty() && g.alphaMode != "OPAQUE") {
      Note(path_, "material '" + m.name + "' has alphaMode '" + g.alphaMode +
                      "', which glTF does not define; rendered opaque");
    }
    return m;
  }

  Vec3f Transform(const Matrix& m, const std::array<float, 3>& p) {
    const auto row = [&](std::size_t r) {
      return static_cast<float>(m[r] * p[0] + m[4 + r] * p[1] + m[8 + r] * p[2] + m[12 + r]);
    };
    return {row(0), row(1), row(2)};
  }

  void Append(const Primitive& prim, const Matrix& world, std::uint32_t material) {
    if (prim.indices.size() % 3 != 0)
      Fail(path_, "a TRIANGLES primitive's index count is not a multiple of 3");
    // glTF splits vertices wherever any attribute differs (normals, UVs); bitwise-equal positions
    // and UVs are merged again within the primitive so that the cage is connected and
    // face-varying UV seams are where the UVs really differ.
    std::unordered_map<std::array<std::uint32_t, 3>, std::uint32_t, BitsHash> position_slot;
    std::unordered_map<std::uint64_t, std::uint32_t> uv_slot;
    std::vector<std::uint32_t> vertex(prim.positions.size()), uv(prim.positions.size());
    for (std::size_t i = 0; i < prim.positions.size(); ++i) {
      std::array<std::uint32_t, 3> bits;
      std::memcpy(bits.data(), prim.positions[i].data(), sizeof(bits));
      const auto [it, inserted] =
          position_slot.try_emplace(bits, static_cast<std::uint32_t>(mesh_.positions.size()));
      if (inserted) mesh_.positions.push_back(Transform(world, prim.positions[i]));
      vertex[i] = it->second;
      if (prim.uvs.empty()) {
        uv[i] = NoUvSlot();
        continue;
      }
      std::uint64_t uv_bits;
      std::memcpy(&uv_bits, prim.uvs[i].data(), sizeof(uv_bits));
      const auto [uv_it, uv_inserted] =
          uv_slot.try_emplace(uv_bits, static_cast<std::uint32_t>(mesh_.uvs.size()));
      // glTF puts v = 0 at the image's top, OBJ (and PolyMesh) at its bottom.
      if (uv_inserted) mesh_.uvs.push_back({prim.uvs[i][0], 1.0f - prim.uvs[i][1]});
      uv[i] = uv_it->second;
      any_uvs_ = true;
    }
    // A mirroring transform turns counter-clockwise triangles clockwise (glTF 2.0 Section 3.7.4).
    const bool mirrored = Determinant3(world) < 0;
    for (std::size_t t = 0; t < prim.indices.size(); t += 3) {
      std::uint32_t corner[3];
      for (std::size_t c = 0; c < 3; ++c) {
        corner[c] = prim.indices[t + c];
        if (corner[c] >= prim.positions.size()) Fail(path_, "a triangle index is out of range");
      }
      if (mirrored) std::swap(corner[1], corner[2]);
      const std::uint32_t a = vertex[corner[0]], b = vertex[corner[1]], c = vertex[corner[2]];
      if (a == b || b == c || c == a) {
        ++degenerate_;
        continue;
      }
      mesh_.face_sizes.push_back(3);
      mesh_.face_vertices.insert(mesh_.face_vertices.end(), {a, b, c});
      mesh_.face_uvs.insert(mesh_.face_uvs.end(), {uv[corner[0]], uv[corner[1]], uv[corner[2]]});
      mesh_.face_materials.push_back(material);
    }
  }

  // Corners of primitives without TEXCOORD_0 share one (0, 0) entry when other primitives have
  // UVs (face_uvs is all or nothing); Run() drops the table when no primitive has any.
  std::uint32_t NoUvSlot() {
    if (no_uv_slot_ == kNone) {
      no_uv_slot_ = static_cast<std::uint32_t>(mesh_.uvs.size());
      mesh_.uvs.push_back({0, 0});
    }
    return no_uv_slot_;
  }

  struct BitsHash {
    std::size_t operator()(const std::array<std::uint32_t, 3>& b) const {
      std::uint64_t h = b[0];
      h = h * 0x9E3779B97F4A7C15ull ^ b[1];
      h = h * 0x9E3779B97F4A7C15ull ^ b[2];
      return static_cast<std::size_t>(h ^ (h >> 29));
    }
  };
  static constexpr std::uint32_t kNone = 0xffffffffu;

  const std::filesystem::path& path_;
  const std::filesystem::path dir_;
  const tinygltf::Model& model_;
  PolyMesh mesh_;
  std::unordered_map<int, std::uint32_t> material_slots_;
  std::uint32_t no_uv_slot_ = kNone;
  std::size_t skipped_primitives_ = 0, degenerate_ = 0;
  std::size_t visited_nodes_ = 0;
  static constexpr int kMaxNodeDepth = 4096;
  bool any_uvs_ = false;
};

// Images are read by TextureCache when baking, not here: decoding a 2k PNG per texture at import
// would only cost time.
bool SkipImage(tinygltf::Image*, const int, std::string*, std::string*, int, int,
               const unsigned char*, int, void*) {
  return true;
}

// Debian's libdraco.so.7 exports its own, differently laid out copy of tinygltf; when it comes
// first in the link order the loader would read our TinyGLTF object with the wrong layout
// (sources.cmake keeps libtinygltf first). Refuse cleanly rather than run into that.
void CheckTinygltfBinding(const std::filesystem::path& path) {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&tinygltf::ReadWholeFile), &info) != 0 &&
      info.dli_fname != nullptr && std::strstr(info.dli_fname, "libdraco") != nullptr)
    Fail(path, "tinygltf is bound to libdraco's private copy (link libtinygltf before libdraco)");
}

// tinygltf 2.7 built without TINYGLTF_ENABLE_DRACO refuses a Draco primitive outright: its
// "indices" accessor has no bufferView, as KHR_draco_mesh_compression specifies. Draco's faces
// replace those indices anyway, so they are dropped from the JSON before tinygltf parses it.
// Returns false (leave the file to tinygltf, which reports what is wrong) on unparsable JSON.
bool DropDracoIndices(std::string& json_text) {
  nlohmann::json gltf = nlohmann::json::parse(json_text, nullptr, /*allow_exceptions=*/false);
  if (gltf.is_discarded() || !gltf.is_object() || !gltf.contains("meshes") ||
      !gltf["meshes"].is_array())
    return false;
  bool changed = false;
  for (auto& mesh : gltf["meshes"]) {
    if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array())
      continue;
    for (auto& primitive : mesh["primitives"]) {
      if (primitive.is_object() && primitive.contains("extensions") &&
          primitive["extensions"].is_object() &&
          primitive["extensions"].contains("KHR_draco_mesh_compression") &&
          primitive.contains("indices")) {
        primitive.erase("indices");
        changed = true;
      }
    }
  }
  if (changed) json_text = gltf.dump();
  return changed;
}

std::uint32_t ReadU32(const std::vector<unsigned char>& bytes, std::size_t offset) {
  std::uint32_t v;
  std::memcpy(&v, bytes.data() + offset, sizeof(v));
  return v;
}

void WriteU32(std::vector<unsigned char>& bytes, std::size_t offset, std::uint32_t v) {
  std::memcpy(bytes.data() + offset, &v, sizeof(v));
}

// The same for a GLB (glTF 2.0 Section 4.4): its first chunk is the JSON, re-padded with blanks
// to 4 bytes; the BIN chunk after it is copied as it is.
void DropDracoIndicesGlb(std::vector<unsigned char>& glb) {
  constexpr std::uint32_t kMagic = 0x46546C67, kJsonChunk = 0x4E4F534A;
  if (glb.size() < 20 || ReadU32(glb, 0) != kMagic || ReadU32(glb, 16) != kJsonChunk) return;
  const std::size_t json_length = ReadU32(glb, 12);
  if (20 + json_length > glb.size()) return;
  std::string json_text(glb.begin() + 20,
                        glb.begin() + 20 + static_cast<std::ptrdiff_t>(json_length));
  if (!DropDracoIndices(json_text)) return;
  while (json_text.size() % 4 != 0) json_text += ' ';
  std::vector<unsigned char> rebuilt(glb.begin(), glb.begin() + 20);
  rebuilt.insert(rebuilt.end(), json_text.begin(), json_text.end());
  rebuilt.insert(rebuilt.end(), glb.begin() + 20 + static_cast<std::ptrdiff_t>(json_length),
                 glb.end());
  WriteU32(rebuilt, 8, static_cast<std::uint32_t>(rebuilt.size()));
  WriteU32(rebuilt, 12, static_cast<std::uint32_t>(json_text.size()));
  glb = std::move(rebuilt);
}

// Reads the file into a model: tinygltf with images skipped and the Draco workaround above.
tinygltf::Model LoadModel(const std::filesystem::path& path) {
  CheckTinygltfBinding(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail(path, "cannot open");
  std::vector<unsigned char> bytes{std::istreambuf_iterator<char>(in), {}};
  if (bytes.empty()) Fail(path, "empty file");
  if (bytes.size() > 0x7fffffffu) Fail(path, "larger than 2 GiB (tinygltf's limit)");
  // The JSON (a .glb's first chunk) must be nested no deeper than any real file before tinygltf
  // parses it recursively.
  std::string_view json_text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  if (bytes.size() >= 20 && std::equal(bytes.begin(), bytes.begin() + 4, "glTF")) {
    const std::uint32_t length =
        static_cast<std::uint32_t>(bytes[12]) | static_cast<std::uint32_t>(bytes[13]) << 8 |
        static_cast<std::uint32_t>(bytes[14]) << 16 | static_cast<std::uint32_t>(bytes[15]) << 24;
    json_text = json_text.substr(20, std::min<std::size_t>(length, bytes.size() - 20));
  }
  if (const std::size_t depth = JsonNestingDepth(json_text); depth > kMaxJsonDepth)
    Fail(path, "JSON nested " + std::to_string(depth) + " levels deep, beyond the " +
                   std::to_string(kMaxJsonDepth) + " any real file needs");
  static constexpr char kDraco[] = "KHR_draco_mesh_compression";
  const bool has_draco =
      std::search(bytes.begin(), bytes.end(), kDraco, kDraco + sizeof(kDraco) - 1) != bytes.end();

  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(SkipImage, nullptr);
  tinygltf::Model model;
  std::string error, warning;
  // tinygltf resolves external buffers and images against base_dir.
  const std::string base_dir = path.parent_path().string();
  bool ok = false;
  if (ext == ".glb") {
    if (has_draco) DropDracoIndicesGlb(bytes);
    ok = loader.LoadBinaryFromMemory(&model, &error, &warning, bytes.data(),
                                     static_cast<unsigned int>(bytes.size()), base_dir);
  } else {
    std::string text(bytes.begin(), bytes.end());
    if (has_draco) DropDracoIndices(text);
    ok = loader.LoadASCIIFromString(&model, &error, &warning, text.data(),
                                    static_cast<unsigned int>(text.size()), base_dir);
  }
  if (!ok) Fail(path, "tinygltf cannot read it (" + (error.empty() ? warning : error) + ")");
  if (!warning.empty()) Note(path, warning);
  return model;
}

}  // namespace

PolyMesh ImportGltf(const std::filesystem::path& path) {
  const tinygltf::Model model = LoadModel(path);
  return GltfImporter(path, model).Run();
}

GltfScene ImportGltfSceneFile(const std::filesystem::path& path) {
  const tinygltf::Model model = LoadModel(path);
  return GltfImporter(path, model).RunScene();
}

}  // namespace svolod::baker::import
