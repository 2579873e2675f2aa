// svolod's JSON scene files (scene/SCHEMA.md): strict reading, every refusal naming the file and
// the JSON path of the offending value.
#include <oneapi/tbb/parallel_for.h>
#include <algorithm>
#include <cmath>
#include <exception>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "scene_internal.h"
#include "svolod/baker/error.h"
#include "svolod/baker/import.h"
#include "svolod/baker/json_input.h"
#include "svolod/baker/memory_budget.h"

namespace svolod::scene {

namespace {

using nlohmann::json;

class SceneJsonReader {
 public:
  SceneJsonReader(const std::filesystem::path& path, const SceneLoadOptions& options)
      : path_(path), dir_(path.parent_path()), options_(options) {}

  Scene Run() {
    const std::string text = baker::ReadJsonFile(path_);
    json root;
    try {
      root = json::parse(text);
    } catch (const json::exception& e) {
      Fail("", std::string("not valid JSON: ") + e.what());
    }
    if (!root.is_object()) Fail("", "a scene is a JSON object");
    CheckKeys(
        root,
        {"svolod_scene", "camera", "environment", "sun", "lod", "materials", "meshes", "nodes"},
        "");
    if (!root.contains("svolod_scene") || root["svolod_scene"] != 1)
      Fail("svolod_scene", "must be 1 (the format version this svolod reads)");
    Scene scene;
    scene.source = path_;
    if (root.contains("camera")) scene.camera = ReadCamera(root["camera"]);
    if (root.contains("environment")) scene.environment = ReadEnvironment(root["environment"]);
    if (root.contains("sun")) scene.sun = ReadSun(root["sun"]);
    if (root.contains("lod")) scene.lod = ReadLod(root["lod"]);
    if (root.contains("materials")) ReadMaterials(Array(root["materials"], "materials"));
    if (root.contains("meshes")) {
      const json& meshes = Array(root["meshes"], "meshes");
      std::vector<MeshEntry> entries;
      for (std::size_t i = 0; i < meshes.size(); ++i)
        entries.push_back(ReadMesh(meshes[i], "meshes[" + std::to_string(i) + "]", i));
      ImportMeshes(entries, scene);
    }
    if (!root.contains("nodes")) Fail("nodes", "missing (the scene's root nodes)");
    const json& nodes = Array(root["nodes"], "nodes");
    for (std::size_t i = 0; i < nodes.size(); ++i)
      scene.roots.push_back(ReadNode(nodes[i], "nodes[" + std::to_string(i) + "]", scene, 0));
    return scene;
  }

 private:
  [[noreturn]] void Fail(const std::string& where, const std::string& problem) const {
    throw baker::InputError(path_.string() + ": " +
                            (where.empty() ? "" : ShortForMessage(where) + ": ") + problem);
  }

  void CheckKeys(const json& object, std::initializer_list<const char*> allowed,
                 const std::string& where) const {
    for (const auto& item : object.items())
      if (std::none_of(allowed.begin(), allowed.end(),
                       [&](const char* k) { return item.key() == k; }))
        Fail(where.empty() ? item.key() : where + "." + item.key(), "unknown key");
  }

  const json& Object(const json& j, const std::string& where) const {
    if (!j.is_object()) Fail(where, "must be an object");
    return j;
  }
  const json& Array(const json& j, const std::string& where) const {
    if (!j.is_array()) Fail(where, "must be an array");
    return j;
  }
  double Number(const json& j, const std::string& where) const {
    if (!j.is_number() || !std::isfinite(j.get<double>())) Fail(where, "must be a finite number");
    return j.get<double>();
  }
  double NonNegative(const json& j, const std::string& where) const {
    const double x = Number(j, where);
    if (x < 0) Fail(where, "must not be negative");
    return x;
  }
  std::string String(const json& j, const std::string& where) const {
    if (!j.is_string() || j.get<std::string>().empty()) Fail(where, "must be a non-empty string");
    return j.get<std::string>();
  }
  std::vector<double> Numbers(const json& j, std::size_t count, const std::string& where) const {
    if (!j.is_array() || j.size() != count)
      Fail(where, "must be an array of " + std::to_string(count) + " numbers");
    std::vector<double> out;
    for (std::size_t i = 0; i < count; ++i) out.push_back(Number(j[i], where));
    return out;
  }
  Vec3f Vector(const json& j, const std::string& where) const {
    const auto v = Numbers(j, 3, where);
    return {static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])};
  }
  Vec3f Colour(const json& j, const std::string& where) const {
    const Vec3f c = Vector(j, where);
    if (c.x < 0 || c.y < 0 || c.z < 0) Fail(where, "colours must not be negative");
    return c;
  }
  int Integer(const json& j, int lo, int hi, const std::string& where) const {
    if (!j.is_number_integer() || j.get<long long>() < lo || j.get<long long>() > hi)
      Fail(where, "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return j.get<int>();
  }
  std::filesystem::path File(const json& j, const std::string& where) const {
    const std::filesystem::path p = String(j, where);
    const std::filesystem::path resolved = p.is_absolute() ? p : (dir_ / p).lexically_normal();
    if (!std::filesystem::is_regular_file(resolved))
      Fail(where, "'" + resolved.string() + "': no such file");
    return resolved;
  }

  CameraSpec ReadCamera(const json& j) const {
    Object(j, "camera");
    CheckKeys(j, {"eye", "target", "up", "fov", "width", "height", "aperture", "focus_distance"},
              "camera");
    CameraSpec c;
    if (j.contains("eye")) c.camera.eye = Vector(j["eye"], "camera.eye");
    if (j.contains("target")) c.camera.target = Vector(j["target"], "camera.target");
    if (j.contains("up")) c.camera.up = Vector(j["up"], "camera.up");
    if (j.contains("fov")) {
      const double fov = Number(j["fov"], "camera.fov");
      if (!(fov > 0 && fov < 180)) Fail("camera.fov", "must be in (0, 180) degrees");
      c.camera.vertical_fov_degrees = static_cast<float>(fov);
    }
    if (j.contains("width")) c.width = Integer(j["width"], 1, 1 << 15, "camera.width");
    if (j.contains("height")) c.height = Integer(j["height"], 1, 1 << 15, "camera.height");
    if (j.contains("aperture"))
      c.camera.aperture_radius = static_cast<float>(NonNegative(j["aperture"], "camera.aperture"));
    if (j.contains("focus_distance"))
      c.camera.focus_distance =
          static_cast<float>(NonNegative(j["focus_distance"], "camera.focus_distance"));
    const Vec3f forward = c.camera.target - c.camera.eye;
    if (!(Dot(forward, forward) > 0)) Fail("camera", "eye and target coincide");
    if (!(Length(Cross(forward, c.camera.up)) > 1e-6f * Length(forward) * Length(c.camera.up)))
      Fail("camera.up", "must not be parallel to the view direction");
    return c;
  }

  EnvironmentSpec ReadEnvironment(const json& j) const {
    Object(j, "environment");
    CheckKeys(j, {"color", "map", "intensity", "rotation"}, "environment");
    EnvironmentSpec e;
    if (j.contains("color") && j.contains("map"))
      Fail("environment", "give either \"color\" or \"map\", not both");
    if (j.contains("color")) e.color = Colour(j["color"], "environment.color");
    if (j.contains("map")) e.map = File(j["map"], "environment.map");
    if (j.contains("intensity"))
      e.intensity = static_cast<float>(NonNegative(j["intensity"], "environment.intensity"));
    if (j.contains("rotation"))
      e.rotation_degrees = static_cast<float>(Number(j["rotation"], "environment.rotation"));
    return e;
  }

  runtime::Sun ReadSun(const json& j) const {
    Object(j, "sun");
    CheckKeys(j, {"direction", "irradiance"}, "sun");
    if (!j.contains("direction") || !j.contains("irradiance"))
      Fail("sun", "needs \"direction\" and \"irradiance\"");
    runtime::Sun s;
    s.towards_sun = Vector(j["direction"], "sun.direction");
    if (!(Dot(s.towards_sun, s.towards_sun) > 0)) Fail("sun.direction", "must not be zero");
    s.irradiance = Colour(j["irradiance"], "sun.irradiance");
    return s;
  }

  LodDefaults ReadLod(const json& j) const {
    Object(j, "lod");
    CheckKeys(j, {"lambda", "vmax", "offscreen_multiplier", "max_svo_fraction"}, "lod");
    LodDefaults d;
    if (j.contains("lambda")) d.lambda = NonNegative(j["lambda"], "lod.lambda");
    if (j.contains("vmax")) d.vmax = Integer(j["vmax"], 1, 1 << 16, "lod.vmax");
    if (j.contains("offscreen_multiplier")) {
      d.offscreen_multiplier = Number(j["offscreen_multiplier"], "lod.offscreen_multiplier");
      if (d.offscreen_multiplier < 1) Fail("lod.offscreen_multiplier", "must be at least 1");
    }
    if (j.contains("max_svo_fraction")) {
      d.max_svo_fraction = Number(j["max_svo_fraction"], "lod.max_svo_fraction");
      if (!(d.max_svo_fraction > 0)) Fail("lod.max_svo_fraction", "must be positive");
    }
    return d;
  }

  void ReadMaterials(const json& materials) {
    for (std::size_t i = 0; i < materials.size(); ++i) {
      const std::string where = "materials[" + std::to_string(i) + "]";
      json m = Object(materials[i], where);
      Vec3f emission{0, 0, 0};
      if (m.contains("emission")) {
        emission = Colour(m["emission"], where + ".emission");
        m.erase("emission");
      }
      if (!m.contains("name")) Fail(where, "needs a \"name\"");
      baker::Material material = baker::ParseMaterialJson(m.dump(), path_, where);
      if (materials_.count(material.name))
        Fail(where, "a second material named '" + material.name + "'");
      const std::string name = material.name;  // before the move below
      materials_.emplace(name, MaterialEntry{std::move(material), emission});
    }
  }

  const MaterialEntry& Material(const json& j, const std::string& where) const {
    const std::string name = String(j, where);
    const auto it = materials_.find(name);
    if (it == materials_.end()) Fail(where, "no material named '" + name + "' in \"materials\"");
    return it->second;
  }

  // A mesh entry as read: imported with the others once all are read (ImportMeshes).
  struct MeshEntry {
    std::string name;
    std::filesystem::path file;  // empty: not imported (SceneLoadOptions::import_mesh)
    MeshOverrides o;
    std::map<std::string, std::string> material_paths;  // "materials" keys: their JSON paths
  };

  MeshEntry ReadMesh(const json& j, const std::string& where, std::size_t index) {
    Object(j, where);
    CheckKeys(j, {"name", "path", "subdiv", "max_subdiv", "displace", "material", "materials"},
              where);
    if (!j.contains("name") || !j.contains("path")) Fail(where, "needs \"name\" and \"path\"");
    MeshEntry entry;
    entry.name = String(j["name"], where + ".name");
    if (mesh_index_.count(entry.name))
      Fail(where + ".name", "a second mesh named '" + entry.name + "'");
    mesh_index_.emplace(entry.name, index);
    if (options_.import_mesh && !options_.import_mesh(index)) return entry;
    entry.file = File(j["path"], where + ".path");
    MeshOverrides& o = entry.o;
    if (j.contains("subdiv")) {
      if (j["subdiv"] == "auto")
        o.subdiv = -1;
      else
        o.subdiv = Integer(j["subdiv"], 0, 8, where + ".subdiv");
    }
    if (j.contains("max_subdiv"))
      o.max_subdiv = Integer(j["max_subdiv"], 0, 8, where + ".max_subdiv");
    if (j.contains("displace")) {
      const json& d = Object(j["displace"], where + ".displace");
      CheckKeys(d, {"map", "scale", "bias"}, where + ".displace");
      if (!d.contains("map")) Fail(where + ".displace", "needs a \"map\"");
      o.displace_map = File(d["map"], where + ".displace.map").string();
      if (d.contains("scale"))
        o.displace_scale = static_cast<float>(Number(d["scale"], where + ".displace.scale"));
      if (d.contains("bias"))
        o.displace_bias = static_cast<float>(Number(d["bias"], where + ".displace.bias"));
    }
    if (j.contains("material") && j.contains("materials"))
      Fail(where, "give either \"material\" or \"materials\", not both");
    if (j.contains("material")) o.all_faces = Material(j["material"], where + ".material");
    if (j.contains("materials")) {
      const json& table = Object(j["materials"], where + ".materials");
      for (const auto& item : table.items()) {
        const std::string at = where + ".materials." + item.key();
        o.by_name.emplace(item.key(), Material(item.value(), at));
        entry.material_paths.emplace(item.key(), at);
      }
    }
    return entry;
  }

  // The entry's cage, imported, its overrides applied (MakeAsset); held, or dropped and imported
  // again on demand (SceneLoadOptions::cages).
  MeshAsset ImportMesh(const MeshEntry& entry, std::vector<std::string>& warnings) const {
    baker::PolyMesh cage = baker::ImportMesh(entry.file);
    warnings = cage.warnings;
    for (const auto& [material, at] : entry.material_paths)
      if (std::none_of(cage.materials.begin(), cage.materials.end(),
                       [&](const baker::Material& m) { return m.name == material; }))
        Fail(at, "the mesh has no material named '" + material + "'");
    MeshAsset asset = MakeAsset(entry.name, std::move(cage), entry.o);
    if (options_.cages == SceneLoadOptions::Cages::kOnDemand)
      asset.cage = OnDemandCage(entry.file, entry.name, entry.o, asset.cage_hash);
    return asset;
  }

  // Every mesh imported, on every core: a city of thousands of mesh files spent most of its
  // load parsing them one after another. Every entry's JSON is checked before any import; of the
  // imports that fail, the first in file order is reported, whatever the threads did, and the
  // importers' warnings keep that order too.
  void ImportMeshes(const std::vector<MeshEntry>& entries, Scene& scene) const {
    scene.meshes.resize(entries.size());
    std::vector<std::exception_ptr> failures(entries.size());
    std::vector<std::vector<std::string>> warnings(entries.size());
    oneapi::tbb::parallel_for(std::size_t{0}, entries.size(), [&](std::size_t m) {
      MeshAsset& asset = scene.meshes[m];
      asset.name = entries[m].name;
      if (entries[m].file.empty()) return;
      try {
        asset = ImportMesh(entries[m], warnings[m]);
      } catch (...) {
        failures[m] = std::current_exception();
      }
    });
    for (const std::exception_ptr& failure : failures)
      if (failure) std::rethrow_exception(failure);
    for (const std::vector<std::string>& w : warnings)
      scene.warnings.insert(scene.warnings.end(), w.begin(), w.end());
  }

  int ReadNode(const json& j, const std::string& where, Scene& scene, int depth) {
    Object(j, where);
    CheckKeys(
        j, {"name", "mesh", "translate", "rotate", "scale", "matrix", "children", "lod", "lambda"},
        where);
    // JSON nesting is a tree by construction; the bound only stops a pathological file.
    if (depth > 256) Fail(where, "the node hierarchy is deeper than 256");
    SceneNode node;
    const int index = static_cast<int>(scene.nodes.size());
    node.name =
        j.contains("name") ? String(j["name"], where + ".name") : "node_" + std::to_string(index);
    if (j.contains("mesh")) {
      const std::string mesh = String(j["mesh"], where + ".mesh");
      const auto it = mesh_index_.find(mesh);
      if (it == mesh_index_.end()) Fail(where + ".mesh", "no mesh named '" + mesh + "'");
      node.mesh = static_cast<int>(it->second);
    }
    if (j.contains("matrix")) {
      if (j.contains("translate") || j.contains("rotate") || j.contains("scale"))
        Fail(where, "give \"matrix\" or translate/rotate/scale, not both");
      const json& m = j["matrix"];
      if (!m.is_array() || (m.size() != 12 && m.size() != 16))
        Fail(where + ".matrix", "must be 12 or 16 numbers (row-major)");
      const auto v = Numbers(m, m.size(), where + ".matrix");
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) node.local.m[r][c] = static_cast<float>(v[r * 4 + c]);
    } else {
      Vec3f t{0, 0, 0}, s{1, 1, 1};
      std::vector<double> rotate = {0, 1, 0, 0};
      if (j.contains("translate")) t = Vector(j["translate"], where + ".translate");
      if (j.contains("scale")) s = Vector(j["scale"], where + ".scale");
      if (j.contains("rotate")) rotate = Numbers(j["rotate"], 4, where + ".rotate");
      node.local = TranslateRotateScale(t, rotate, s);
    }
    if (!(std::abs(Determinant(node.local)) > 0)) Fail(where, "the transform is singular");
    if (j.contains("lod")) {
      const std::string mode = j["lod"].is_string() ? j["lod"].get<std::string>() : "";
      if (mode == "auto")
        node.lod = LodMode::kAuto;
      else if (mode == "never")
        node.lod = LodMode::kNever;
      else if (mode == "always")
        node.lod = LodMode::kAlways;
      else
        Fail(where + ".lod", "must be \"auto\", \"never\" or \"always\"");
    }
    if (j.contains("lambda")) node.lambda = NonNegative(j["lambda"], where + ".lambda");
    scene.nodes.push_back(node);
    if (j.contains("children")) {
      const json& children = Array(j["children"], where + ".children");
      std::vector<int> ids;
      for (std::size_t i = 0; i < children.size(); ++i)
        ids.push_back(ReadNode(children[i], where + ".children[" + std::to_string(i) + "]", scene,
                               depth + 1));
      scene.nodes[static_cast<std::size_t>(index)].children = std::move(ids);
    }
    return index;
  }

  const std::filesystem::path& path_;
  const std::filesystem::path dir_;
  const SceneLoadOptions& options_;
  std::map<std::string, MaterialEntry> materials_;
  std::map<std::string, std::size_t> mesh_index_;
};

}  // namespace

Scene LoadJsonScene(const std::filesystem::path& path, const SceneLoadOptions& options) {
  Scene scene = SceneJsonReader(path, options).Run();
  if (options.cages == SceneLoadOptions::Cages::kOnDemand) baker::ReleaseFreedMemory();
  return scene;
}

}  // namespace svolod::scene
