// svolod's JSON material file (format in import.h) and its application to an imported mesh.
// Strict on purpose: a misspelt key or a value outside [0, 1] would otherwise bake silently wrong.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>

#include "import_internal.h"
#include "svolod/baker/import.h"
#include "svolod/baker/json_input.h"

namespace svolod::baker {
namespace {

using nlohmann::json;

class MaterialFileReader {
 public:
  explicit MaterialFileReader(const std::filesystem::path& path)
      : path_(path), dir_(path.parent_path()) {}

  std::vector<Material> Run() {
    const std::string text = ReadJsonFile(path_);
    json root;
    try {
      root = json::parse(text);
    } catch (const json::exception& e) {
      import::Fail(path_, std::string("not valid JSON: ") + e.what());
    }
    if (!root.is_object()) import::Fail(path_, "expected an object with a \"materials\" array");
    CheckKeys(root, {"materials"}, "");
    if (!root.contains("materials") || !root["materials"].is_array())
      import::Fail(path_, "expected an object with a \"materials\" array");
    std::vector<Material> materials;
    std::set<std::string> names;
    for (std::size_t i = 0; i < root["materials"].size(); ++i) {
      Material m = ReadMaterial(root["materials"][i], "materials[" + std::to_string(i) + "]");
      if (!names.insert(m.name).second)
        import::Fail(path_, "two materials are named '" + m.name + "'");
      materials.push_back(std::move(m));
    }
    return materials;
  }

  Material ReadMaterial(const json& j, const std::string& where) const;

 private:
  void CheckKeys(const json& object, std::initializer_list<const char*> allowed,
                 const std::string& where) const {
    for (const auto& item : object.items()) {
      const bool known = std::any_of(allowed.begin(), allowed.end(),
                                     [&](const char* k) { return item.key() == k; });
      if (!known)
        import::Fail(path_,
                     "unknown key '" + where + (where.empty() ? "" : ".") + item.key() + "'");
    }
  }

  float Number(const json& value, const std::string& where) const {
    if (!value.is_number()) import::Fail(path_, where + " must be a number");
    const double x = value.get<double>();
    if (!std::isfinite(x)) import::Fail(path_, where + " must be finite");
    return static_cast<float>(x);
  }

  float UnitNumber(const json& value, const std::string& where) const {
    const float x = Number(value, where);
    if (x < 0 || x > 1) import::Fail(path_, where + " = " + value.dump() + " is outside [0, 1]");
    return x;
  }

  std::string Texture(const json& value, const std::string& where) const {
    if (!value.is_string()) import::Fail(path_, where + " must be a file name");
    return import::ResolveTexturePath(dir_, value.get<std::string>());
  }

  const std::filesystem::path& path_;
  const std::filesystem::path dir_;
};

Material MaterialFileReader::ReadMaterial(const json& j, const std::string& where) const {
  if (!j.is_object()) import::Fail(path_, where + " must be an object");
  CheckKeys(j,
            {"name", "base_color", "metallic", "subsurface", "specular", "specular_tint",
             "roughness", "anisotropic", "sheen", "sheen_tint", "clearcoat", "clearcoat_gloss",
             "textures", "displacement"},
            where);
  Material m;
  if (j.contains("name")) {
    if (!j["name"].is_string() || j["name"].get<std::string>().empty())
      import::Fail(path_, where + ".name must be a non-empty string");
    m.name = j["name"].get<std::string>();
  }
  const std::string at = "material '" + m.name + "' ";
  DisneyParams& p = m.params;
  if (j.contains("base_color")) {
    const json& c = j["base_color"];
    if (!c.is_array() || c.size() != 3) import::Fail(path_, at + "base_color must be [r, g, b]");
    for (std::size_t k = 0; k < 3; ++k) p.base_color[k] = UnitNumber(c[k], at + "base_color");
  }
  for (const format::DisneyScalar& s : format::kDisneyScalars) {
    if (s.name.starts_with("base_color")) continue;  // the array above
    const std::string key(s.name);
    if (j.contains(key)) format::Scalar(p, s) = UnitNumber(j[key], at + key);
  }
  if (j.contains("textures")) {
    const json& t = j["textures"];
    if (!t.is_object()) import::Fail(path_, at + "textures must be an object");
    CheckKeys(
        t, {"base_color", "roughness", "metallic", "metallic_roughness", "normal", "displacement"},
        where + ".textures");
    const std::pair<const char*, std::string*> maps[] = {
        {"base_color", &m.textures.base_color},
        {"roughness", &m.textures.roughness},
        {"metallic", &m.textures.metallic},
        {"metallic_roughness", &m.textures.metallic_roughness},
        {"normal", &m.textures.normal},
        {"displacement", &m.textures.displacement}};
    for (const auto& [key, field] : maps)
      if (t.contains(key)) *field = Texture(t[key], at + "textures." + key);
  }
  if (j.contains("displacement")) {
    const json& d = j["displacement"];
    if (!d.is_object()) import::Fail(path_, at + "displacement must be an object");
    CheckKeys(d, {"scale", "bias"}, where + ".displacement");
    if (d.contains("scale")) m.displacement.scale = Number(d["scale"], at + "displacement.scale");
    if (d.contains("bias")) m.displacement.bias = Number(d["bias"], at + "displacement.bias");
  }
  return m;
}

}  // namespace

std::vector<Material> LoadMaterialFile(const std::filesystem::path& json_path) {
  return MaterialFileReader(json_path).Run();
}

Material ParseMaterialJson(const std::string& json_object, const std::filesystem::path& file,
                           const std::string& where) {
  if (JsonNestingDepth(json_object) > kMaxJsonDepth)
    import::Fail(file, where + " is nested beyond " + std::to_string(kMaxJsonDepth) + " levels");
  json j;
  try {
    j = json::parse(json_object);
  } catch (const json::exception& e) {
    import::Fail(file, where + " is not valid JSON: " + e.what());
  }
  return MaterialFileReader(file).ReadMaterial(j, where);
}

void ApplyMaterials(PolyMesh& mesh, const std::vector<Material>& materials) {
  if (materials.empty()) return;
  const auto slot_of = [&](const std::string& name) {
    return std::find_if(mesh.materials.begin(), mesh.materials.end(),
                        [&](const Material& m) { return m.name == name; });
  };
  const bool any_match = std::any_of(materials.begin(), materials.end(), [&](const Material& m) {
    return slot_of(m.name) != mesh.materials.end();
  });
  if (materials.size() == 1 && !any_match) {
    mesh.materials = materials;
    mesh.face_materials.clear();
    return;
  }
  for (const Material& m : materials) {
    const auto slot = slot_of(m.name);
    if (slot == mesh.materials.end()) {
      std::string known;
      for (const Material& x : mesh.materials) known += (known.empty() ? "" : ", ") + x.name;
      import::Fail(mesh.source, "material '" + m.name +
                                    "' of the material file matches no "
                                    "material of the mesh (it has: " +
                                    known + ")");
    }
    *slot = m;
  }
}

}  // namespace svolod::baker
