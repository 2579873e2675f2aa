// The built-in example city (svolod/example_city/example_city.h): the scene file follows
// scene/SCHEMA.md, every asset imports and tessellates to a heavy scene (>= 5 million triangles
// at the stated subdivision levels), the hierarchy is deep and instanced, the camera sees the
// displaced monument up close while the bounce wall stays off-screen, and writing is
// deterministic and idempotent.
#include "svolod/example_city/example_city.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/file_bytes.h"
#include "svolod/baker/import.h"
#include "svolod/baker/tessellate.h"
#include "svolod/format/error.h"

namespace svolod::scene {
namespace {

namespace fs = std::filesystem;
using example_city::ExampleCityOptions;
using example_city::ExampleCityReport;
using example_city::WriteExampleCity;
using nlohmann::json;
using test_support::TempDir;

json ReadJson(const fs::path& path) {
  std::ifstream in(path);
  return json::parse(in);  // throws on malformed JSON, failing the test
}

// Every regular file under dir, relative path -> bytes.
std::map<std::string, test_support::Bytes> ReadTree(const fs::path& dir) {
  std::map<std::string, test_support::Bytes> files;
  for (const auto& entry : fs::recursive_directory_iterator(dir))
    if (entry.is_regular_file())
      files[fs::relative(entry.path(), dir).generic_string()] =
          test_support::ReadFile(entry.path());
  return files;
}

struct Walk {
  std::map<std::string, std::size_t> instances;  // mesh name -> nodes instancing it
  std::size_t nodes = 0, instance_count = 0;
  int depth = 0;
  std::map<std::string, json> by_path;  // "city/block_2_0/building_3" -> node
};

void WalkNodes(const json& nodes, const std::string& parent, int depth, Walk& walk) {
  for (const json& node : nodes) {
    ++walk.nodes;
    walk.depth = std::max(walk.depth, depth);
    const std::string path =
        parent.empty() ? node.value("name", "") : parent + "/" + node.value("name", "");
    walk.by_path[path] = node;
    if (node.contains("mesh"))
      ++walk.instances[node["mesh"].get<std::string>()], ++walk.instance_count;
    if (node.contains("children")) WalkNodes(node["children"], path, depth + 1, walk);
  }
}

// One city for the suite: writing and tessellating it is the expensive part.
class ExampleCityTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    report_ = WriteExampleCity(dir_->path(), ExampleCityOptions{});
    scene_ = new json(ReadJson(report_.scene_file));
    walk_ = new Walk;
    WalkNodes((*scene_)["nodes"], "", 1, *walk_);
  }
  static void TearDownTestSuite() {
    delete walk_;
    delete scene_;
    delete dir_;
  }
  static const json& scene() { return *scene_; }
  static const fs::path& dir() { return dir_->path(); }

  static TempDir* dir_;
  static ExampleCityReport report_;
  static json* scene_;
  static Walk* walk_;
};
TempDir* ExampleCityTest::dir_ = nullptr;
ExampleCityReport ExampleCityTest::report_;
json* ExampleCityTest::scene_ = nullptr;
Walk* ExampleCityTest::walk_ = nullptr;

TEST_F(ExampleCityTest, SceneFileHasExactlyTheSchemaTopLevelKeys) {
  EXPECT_EQ(report_.scene_file, dir() / "city.json");
  const std::set<std::string> expected = {"svolod_scene", "camera",    "environment", "sun",
                                          "lod",          "materials", "meshes",      "nodes"};
  std::set<std::string> keys;
  for (const auto& [key, value] : scene().items()) keys.insert(key);
  EXPECT_EQ(keys, expected);
  EXPECT_EQ(scene()["svolod_scene"], 1);
  EXPECT_EQ(scene()["camera"]["width"], 960);
  EXPECT_EQ(scene()["camera"]["height"], 540);
  EXPECT_TRUE(scene()["environment"].contains("color"));
  EXPECT_EQ(scene()["sun"]["direction"].size(), 3u);
}

// What the loader checks (SCHEMA.md): unique names, references that resolve, no dangling
// material map entries, integer subdivision levels for every mesh (a deterministic count).
TEST_F(ExampleCityTest, ReferencesResolve) {
  std::set<std::string> materials, meshes;
  bool emissive = false;
  for (const json& m : scene()["materials"]) {
    EXPECT_TRUE(materials.insert(m["name"].get<std::string>()).second) << m["name"];
    emissive |= m.contains("emission");
  }
  EXPECT_TRUE(emissive) << "street lamps";
  bool displaced = false;
  for (const json& m : scene()["meshes"]) {
    EXPECT_TRUE(meshes.insert(m["name"].get<std::string>()).second) << m["name"];
    ASSERT_TRUE(m["subdiv"].is_number_integer()) << m["name"];
    if (m.contains("material")) {
      EXPECT_TRUE(materials.count(m["material"].get<std::string>())) << m["name"];
    }
    if (m.contains("materials")) {
      for (const auto& [from, to] : m["materials"].items()) {
        EXPECT_TRUE(materials.count(to.get<std::string>())) << m["name"] << ": " << from;
      }
    }
    EXPECT_TRUE(m.contains("material") || m.contains("materials")) << m["name"];
    if (m.contains("displace")) {
      displaced = true;
      EXPECT_GE(m["subdiv"].get<int>(), 5);
      EXPECT_TRUE(fs::is_regular_file(dir() / m["displace"]["map"].get<std::string>()));
    }
  }
  EXPECT_TRUE(displaced) << "the monument";
  for (const auto& [mesh, count] : walk_->instances) EXPECT_TRUE(meshes.count(mesh)) << mesh;
}

TEST_F(ExampleCityTest, EveryMeshPathExists) {
  std::set<std::string> paths;
  for (const json& m : scene()["meshes"]) {
    const std::string path = m["path"];
    EXPECT_TRUE(fs::is_regular_file(dir() / path)) << path;
    paths.insert(path);
  }
  EXPECT_EQ(paths.size(), report_.mesh_files);
}

TEST_F(ExampleCityTest, HierarchyIsDeepAndInstanced) {
  EXPECT_GE(walk_->depth, 3);  // city -> block -> building (-> street props -> car)
  EXPECT_GE(walk_->instance_count, 100u);
  EXPECT_EQ(walk_->nodes, report_.nodes);
  EXPECT_EQ(walk_->instance_count, report_.instances);
  EXPECT_TRUE(walk_->by_path.count("city/block_2_3/building_0"));
  EXPECT_TRUE(walk_->by_path.count("city/monument/rock"));
  // Shared props: a few car cages instanced many times under different materials.
  std::size_t cars = 0;
  std::set<std::string> car_files;
  for (const json& m : scene()["meshes"])
    if (m["name"].get<std::string>().rfind("car_", 0) == 0) {
      cars += walk_->instances[m["name"].get<std::string>()];
      car_files.insert(m["path"].get<std::string>());
    }
  EXPECT_GE(cars, 50u);
  EXPECT_LE(car_files.size(), 4u);
}

// The acceptance number: triangles after tessellation at each mesh's subdiv, times instances.
TEST_F(ExampleCityTest, TessellatesToAtLeastFiveMillionTriangles) {
  std::map<std::pair<std::string, int>, std::size_t> triangles;  // (path, level) -> count
  double total = 0;
  for (const json& m : scene()["meshes"]) {
    const std::pair key{m["path"].get<std::string>(), m["subdiv"].get<int>()};
    if (!triangles.count(key)) {
      const baker::PolyMesh cage = baker::ImportMesh(dir() / key.first);
      EXPECT_FALSE(baker::CountNonManifold(cage).any()) << key.first;
      baker::TessellateOptions options;
      options.level = key.second;
      options.max_level = 8;
      baker::TessellateReport tessellated;
      triangles[key] = baker::Tessellate(cage, options, nullptr, &tessellated).triangles.size();
      EXPECT_EQ(tessellated.level, key.second) << key.first;
    }
    total += static_cast<double>(triangles[key]) *
             static_cast<double>(walk_->instances[m["name"].get<std::string>()]);
  }
  EXPECT_GE(total, 5e6);
}

// The camera looks down the main street: the displaced monument is in the frame and near, the
// bright bounce wall (the mesh mapping "blank" to white paint) is entirely outside it.
TEST_F(ExampleCityTest, CameraSeesTheMonumentButNotTheBounceWall) {
  const json& camera = scene()["camera"];
  const auto vec = [](const json& a) {
    return Vec3d{a[0].get<double>(), a[1].get<double>(), a[2].get<double>()};
  };
  const Vec3d eye = vec(camera["eye"]), target = vec(camera["target"]);
  const Vec3d forward = Normalize(target - eye);
  // Right vector of a camera with +y up: forward x up.
  const Vec3d right = Normalize(Vec3d{-forward.z, 0, forward.x});
  const double half_width = std::tan(camera["fov"].get<double>() * std::numbers::pi / 360) *
                            camera["width"].get<double>() / camera["height"].get<double>();
  // Horizontal image coordinate of a point (-1..1 is in the frame), and its depth.
  const auto project = [&](Vec3d p, double& depth) {
    const Vec3d d = p - eye;
    depth = Dot(d, forward);
    return Dot(d, right) / (depth * half_width);
  };

  const json& monument = walk_->by_path.at("city/monument");
  double depth = 0;
  const double x = project(vec(monument["translate"]), depth);
  EXPECT_GT(depth, 3);
  EXPECT_LT(depth, 15);
  EXPECT_LT(std::abs(x), 0.8);

  std::string wall_mesh;
  for (const json& m : scene()["meshes"])
    if (m.contains("materials") && m["materials"].contains("blank")) wall_mesh = m["name"];
  ASSERT_FALSE(wall_mesh.empty());
  const auto node = std::find_if(walk_->by_path.begin(), walk_->by_path.end(), [&](const auto& e) {
    return e.second.value("mesh", "") == wall_mesh;
  });
  ASSERT_NE(node, walk_->by_path.end());
  // World bounds: block translate + building translate (neither rotates).
  const std::string block = node->first.substr(0, node->first.rfind('/'));
  const auto offset = vec(walk_->by_path.at(block)["translate"]);
  const auto local = vec(node->second["translate"]);
  const baker::PolyMesh cage = baker::ImportMesh(dir() / ("meshes/" + wall_mesh + ".obj"));
  const Box3f bounds = baker::ComputeBounds(cage.positions);
  for (int corner = 0; corner < 8; ++corner) {
    Vec3d p;
    for (int axis = 0; axis < 3; ++axis)
      p[axis] =
          offset[axis] + local[axis] + ((corner >> axis) & 1 ? bounds.max[axis] : bounds.min[axis]);
    const double h = project(p, depth);
    EXPECT_TRUE(depth <= 0 || std::abs(h) > 1) << "corner " << corner << " at x " << h;
  }
}

TEST_F(ExampleCityTest, SecondCallRewritesNothing) {
  const auto before = ReadTree(dir());
  // Back-date every file: an unchanged file keeps that time, whatever the clock resolution.
  const auto old_time = fs::file_time_type::clock::now() - std::chrono::hours(24);
  for (const auto& [path, bytes] : before) fs::last_write_time(dir() / path, old_time);
  const ExampleCityReport again = WriteExampleCity(dir(), ExampleCityOptions{});
  EXPECT_EQ(again.files_written, 0u);
  EXPECT_EQ(ReadTree(dir()), before);
  for (const auto& [path, bytes] : before)
    EXPECT_EQ(fs::last_write_time(dir() / path), old_time) << path;
}

TEST_F(ExampleCityTest, SameOptionsGiveByteIdenticalFilesAnywhere) {
  const TempDir other;
  const ExampleCityReport report = WriteExampleCity(other.path(), ExampleCityOptions{});
  EXPECT_EQ(report.files_written, report.mesh_files + 2);  // the OBJs, the PNG and city.json
  EXPECT_EQ(ReadTree(other.path()), ReadTree(dir()));
}

TEST_F(ExampleCityTest, AnotherSeedChangesTheBuildings) {
  const TempDir other;
  ExampleCityOptions options;
  options.seed = 2;
  WriteExampleCity(other.path(), options);
  const auto mine = ReadTree(dir()), theirs = ReadTree(other.path());
  std::size_t common = 0, different = 0;
  for (const auto& [path, bytes] : theirs)
    if (path.rfind("meshes/building_", 0) == 0 && mine.count(path))
      ++common, different += mine.at(path) != bytes;
  EXPECT_GT(common, 10u);
  EXPECT_EQ(different, common);
  EXPECT_NE(mine.at("city.json"), theirs.at("city.json"));
}

// A run that fails part way (on a full disk, or here a path taken by a directory) leaves none of
// the files it created.
TEST(ExampleCity, AFailedRunLeavesNothingItCreated) {
  const TempDir first, second;
  ExampleCityOptions options;
  options.blocks_x = 1;
  options.blocks_z = 1;
  WriteExampleCity(first.path(), options);
  // The last mesh file in name order, as a directory in a fresh output: most others are
  // written before the write to it fails.
  std::string last;
  for (const auto& [path, bytes] : ReadTree(first.path()))
    if (path.rfind("meshes/", 0) == 0) last = path;
  ASSERT_FALSE(last.empty());
  fs::create_directories(second.path() / last);
  EXPECT_THROW(WriteExampleCity(second.path(), options), format::IoError);
  std::size_t left = 0;
  for (const auto& entry : fs::recursive_directory_iterator(second.path()))
    left += entry.is_regular_file();
  EXPECT_EQ(left, 0u);
  EXPECT_TRUE(fs::is_directory(second.path() / last));  // what was there before stays
}

TEST(ExampleCity, SmallCityAndOptionErrors) {
  const TempDir dir;
  ExampleCityOptions options;
  options.blocks_x = 1;
  options.blocks_z = 1;
  const ExampleCityReport report = WriteExampleCity(dir.path(), options);
  EXPECT_GT(report.instances, 10u);
  EXPECT_TRUE(fs::is_regular_file(report.scene_file));

  options.blocks_x = 0;
  EXPECT_THROW(WriteExampleCity(dir.path(), options), std::invalid_argument);
  options.blocks_x = 2;
  options.height = 0;
  EXPECT_THROW(WriteExampleCity(dir.path(), options), std::invalid_argument);
}

TEST(ExampleCity, UnwritableDirectoryIsAnIoError) {
  const TempDir dir;
  const fs::path file = dir.path() / "not_a_directory";
  test_support::WriteFile(file, test_support::Bytes(4));
  ExampleCityOptions options;
  options.blocks_x = 1;
  options.blocks_z = 1;
  EXPECT_THROW(WriteExampleCity(file / "city", options), format::IoError);
}

}  // namespace
}  // namespace svolod::scene
