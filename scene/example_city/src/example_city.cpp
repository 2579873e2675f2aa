// WriteExampleCity: the city of example_city_layout.cpp as a scene file (scene/SCHEMA.md), its
// Disney materials, camera and lights, and the idempotent writing of every file.
#include "svolod/example_city/example_city.h"

#include <algorithm>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <system_error>

#include "example_city_internal.h"
#include "svolod/format/atomic_file.h"
#include "svolod/format/error.h"

namespace svolod::example_city {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;  // keys in the order written: "name" first, readable

// A Disney material (Burley 2012); only the parameters that differ from the defaults are written.
struct MaterialSpec {
  const char* name;
  double r, g, b;
  double roughness;
  double metallic = 0;
  double clearcoat = 0;
  double sheen = 0;
  double emission = 0;  // scales the base colour into the emitted radiance
};

// Colours are linear (sRGB albedos decoded): brick ~0.3, concrete ~0.5, fresh white paint ~0.9.
const MaterialSpec kMaterials[] = {
    {"asphalt", 0.05, 0.05, 0.055, 0.92},
    {"sidewalk", 0.42, 0.41, 0.39, 0.85},
    {"road_paint", 0.85, 0.83, 0.75, 0.55},
    {"grass", 0.09, 0.22, 0.05, 0.95, 0, 0, 0.3},
    {"brick_red", 0.40, 0.15, 0.10, 0.85},
    {"brick_brown", 0.30, 0.19, 0.13, 0.85},
    {"concrete", 0.52, 0.50, 0.47, 0.8},
    {"plaster_cream", 0.72, 0.64, 0.50, 0.75},
    {"stone_grey", 0.44, 0.44, 0.42, 0.7},
    {"white_paint", 0.92, 0.92, 0.90, 0.6},  // the off-screen bounce wall
    {"trim_light", 0.78, 0.76, 0.72, 0.6},
    {"trim_dark", 0.16, 0.16, 0.17, 0.5},
    {"window_glass", 0.04, 0.05, 0.06, 0.06, 1},  // glass as a dark mirror: no transmission
    {"shop_glass", 0.06, 0.07, 0.07, 0.04, 0.9},
    {"door_wood", 0.22, 0.12, 0.06, 0.6},
    {"roof_tar", 0.10, 0.10, 0.10, 0.95},
    {"metal_grey", 0.55, 0.56, 0.58, 0.35, 1},
    {"tank_wood", 0.33, 0.22, 0.13, 0.85},
    {"awning_red", 0.55, 0.07, 0.05, 0.8, 0, 0, 0.6},
    {"awning_green", 0.08, 0.30, 0.14, 0.8, 0, 0, 0.6},
    {"awning_blue", 0.06, 0.15, 0.40, 0.8, 0, 0, 0.6},
    {"paint_red", 0.55, 0.03, 0.03, 0.3, 0.2, 1},
    {"paint_blue", 0.04, 0.10, 0.40, 0.3, 0.2, 1},
    {"paint_white", 0.85, 0.85, 0.83, 0.3, 0, 1},
    {"paint_black", 0.02, 0.02, 0.02, 0.25, 0, 1},
    {"paint_silver", 0.62, 0.63, 0.64, 0.3, 0.9, 1},
    {"paint_yellow", 0.80, 0.60, 0.05, 0.3, 0, 1},
    {"car_glass", 0.02, 0.02, 0.025, 0.03, 1},
    {"rubber", 0.03, 0.03, 0.03, 0.85},
    {"chrome", 0.85, 0.85, 0.85, 0.12, 1},
    {"headlight", 0.9, 0.9, 0.85, 0.1},
    {"taillight", 0.6, 0.02, 0.02, 0.2},
    {"pole_paint", 0.14, 0.16, 0.15, 0.45, 0.6},
    {"lamp", 1.0, 0.8, 0.55, 0.5, 0, 0, 0, 14},  // street-lamp heads: area lights
    {"bark", 0.20, 0.14, 0.09, 0.9},
    {"leaves", 0.07, 0.18, 0.04, 0.75, 0, 0, 0.4},
    {"bench_wood", 0.35, 0.22, 0.12, 0.7},
    {"rock", 0.42, 0.39, 0.35, 0.85},
    {"plinth_stone", 0.55, 0.53, 0.50, 0.6},
};

Json Array3(double x, double y, double z) {
  return Json::array({x, y, z});
}

Json MaterialsJson() {
  Json list = Json::array();
  for (const MaterialSpec& m : kMaterials) {
    Json j;
    j["name"] = m.name;
    j["base_color"] = Array3(m.r, m.g, m.b);
    j["roughness"] = m.roughness;
    if (m.metallic > 0) j["metallic"] = m.metallic;
    if (m.clearcoat > 0) j["clearcoat"] = m.clearcoat, j["clearcoat_gloss"] = 0.9;
    if (m.sheen > 0) j["sheen"] = m.sheen;
    if (m.emission > 0)
      j["emission"] = Array3(m.emission * m.r, m.emission * m.g, m.emission * m.b);
    list.push_back(std::move(j));
  }
  return list;
}

Json MeshJson(const detail::MeshAsset& mesh) {
  static const std::set<std::string> known = [] {
    std::set<std::string> names;
    for (const MaterialSpec& m : kMaterials) names.insert(m.name);
    return names;
  }();
  const auto check = [&](const std::string& name) {
    if (!known.count(name)) throw std::logic_error("example city: unknown material " + name);
    return name;
  };
  Json j;
  j["name"] = mesh.name;
  j["path"] = mesh.path;
  j["subdiv"] = mesh.subdiv;
  if (!mesh.displace_map.empty())
    j["displace"] = {
        {"map", mesh.displace_map}, {"scale", mesh.displace_scale}, {"bias", mesh.displace_bias}};
  if (!mesh.material.empty()) j["material"] = check(mesh.material);
  if (!mesh.materials.empty()) {
    Json map = Json::object();
    for (const auto& [from, to] : mesh.materials) map[from] = check(to);
    j["materials"] = std::move(map);
  }
  return j;
}

Json NodeJson(const detail::Node& node, std::size_t& nodes, std::size_t& instances) {
  ++nodes;
  Json j;
  j["name"] = node.name;
  if (!node.mesh.empty()) j["mesh"] = node.mesh, ++instances;
  if (node.translate != Vec3d{0, 0, 0})
    j["translate"] = Array3(node.translate[0], node.translate[1], node.translate[2]);
  if (node.yaw_degrees != 0) j["rotate"] = Json::array({0, 1, 0, node.yaw_degrees});
  if (node.lambda >= 0) j["lambda"] = node.lambda;
  if (!node.children.empty()) {
    Json children = Json::array();
    for (const detail::Node& child : node.children)
      children.push_back(NodeJson(child, nodes, instances));
    j["children"] = std::move(children);
  }
  return j;
}

// Writes `bytes` to `path` unless the file already holds exactly them; returns whether it wrote.
bool WriteIfChanged(const fs::path& path, const std::vector<std::byte>& bytes) {
  std::error_code error;
  if (fs::is_regular_file(path, error) && fs::file_size(path, error) == bytes.size() && !error) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw format::IoError(path.string() + ": cannot open for reading");
    std::vector<char> existing((std::istreambuf_iterator<char>(in)),
                               std::istreambuf_iterator<char>());
    if (in.bad()) throw format::IoError(path.string() + ": read error");
    if (existing.size() == bytes.size() &&
        std::equal(existing.begin(), existing.end(), bytes.begin(),
                   [](char a, std::byte b) { return static_cast<std::byte>(a) == b; }))
      return false;
  }
  format::WriteFileAtomically(path, bytes);
  return true;
}

}  // namespace

ExampleCityReport WriteExampleCity(const fs::path& dir, const ExampleCityOptions& options) {
  if (options.width < 1 || options.height < 1)
    throw std::invalid_argument("example city: width and height must be positive");
  if (options.tiles_x < 1 || options.tiles_z < 1 || options.tiles_x > 64 || options.tiles_z > 64)
    throw std::invalid_argument("example city: tiles_x and tiles_z must be in [1, 64]");
  detail::City city = detail::BuildCity(options.blocks_x, options.blocks_z, options.seed);
  if (options.tiles_x * options.tiles_z > 1) {
    detail::Node tiles;
    tiles.name = "city";
    for (int tz = 0; tz < options.tiles_z; ++tz)
      for (int tx = 0; tx < options.tiles_x; ++tx) {
        detail::Node tile = city.root;
        tile.name = "tile_" + std::to_string(tx) + "_" + std::to_string(tz);
        // The first tile in the middle of the row across the street, the rest up the street.
        tile.translate = {(tx - options.tiles_x / 2) * city.ground_size[0], 0,
                          -tz * city.ground_size[2]};
        tiles.children.push_back(std::move(tile));
      }
    city.root = std::move(tiles);
  }

  ExampleCityReport report;
  Json scene;
  scene["svolod_scene"] = 1;
  scene["camera"] = {{"eye", Array3(city.eye[0], city.eye[1], city.eye[2])},
                     {"target", Array3(city.target[0], city.target[1], city.target[2])},
                     {"up", Array3(0, 1, 0)},
                     {"fov", 50},
                     {"width", options.width},
                     {"height", options.height},
                     {"aperture", 0},
                     {"focus_distance", 0}};
  // A clear late afternoon: a bluish sky (about 1 W/m^2 on the ground) and a warm sun 29 degrees
  // high from the west, slightly behind the camera: it shines down the first cross street onto
  // the monument, while the off-screen blocks beside and behind the camera shadow the street in
  // front of it and their sunlit white wall on the right bounces light back in.
  scene["environment"] = {{"color", Array3(0.25, 0.32, 0.48)}};
  scene["sun"] = {{"direction", Array3(-0.78, 0.45, 0.2)}, {"irradiance", Array3(5.0, 4.3, 3.4)}};
  scene["lod"] = {{"lambda", 1}, {"vmax", 256}, {"offscreen_multiplier", 4}};
  scene["materials"] = MaterialsJson();
  Json meshes = Json::array();
  for (const detail::MeshAsset& mesh : city.meshes) meshes.push_back(MeshJson(mesh));
  scene["meshes"] = std::move(meshes);
  scene["nodes"] = Json::array({NodeJson(city.root, report.nodes, report.instances)});
  const std::string text = scene.dump(1) + "\n";

  // A run that fails part way (a full disk) removes the files it created, so that it leaves
  // either the city or nothing new; files it replaced were replaced whole (atomically).
  std::vector<fs::path> created;
  const auto write = [&](const fs::path& path, const std::vector<std::byte>& file) {
    std::error_code exists_error;
    const bool existed = fs::exists(path, exists_error);
    const bool wrote = WriteIfChanged(path, file);
    if (wrote && !existed) created.push_back(path);
    return wrote;
  };
  try {
    std::error_code error;
    for (const char* sub : {"meshes", "textures"}) {
      if (!fs::exists(dir / sub, error)) created.push_back(dir / sub);
      fs::create_directories(dir / sub, error);
      if (error) throw format::IoError((dir / sub).string() + ": " + error.message());
    }
    for (const detail::OutputFile& file : city.files) {
      report.files_written += write(dir / file.path, file.bytes);
      if (fs::path(file.path).extension() == ".obj") ++report.mesh_files;
    }
    report.scene_file = dir / "city.json";
    std::vector<std::byte> bytes(text.size());
    for (std::size_t k = 0; k < text.size(); ++k) bytes[k] = static_cast<std::byte>(text[k]);
    report.files_written += write(report.scene_file, bytes);
  } catch (const format::IoError&) {
    for (auto p = created.rbegin(); p != created.rend(); ++p) {
      std::error_code ignored;
      fs::remove(*p, ignored);  // a directory only once it is empty
    }
    throw;
  }
  return report;
}

}  // namespace svolod::example_city
