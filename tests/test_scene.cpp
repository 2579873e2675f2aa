// Scenes: the JSON reader (hierarchy, transforms, materials, overrides, and each refusal naming
// the file and the JSON path), glTF scenes (hierarchy, instances, materials), and preparing a
// scene: groups baked lazily through the content-addressed cache, hits, misses and invalidation
// when one asset changes, and `svolod render SCENE` as a user runs it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <thread>

#include <OpenImageIO/imageio.h>

#include "support/cli.h"
#include "svolod/baker/error.h"
#include "svolod/baker/tessellate.h"
#include "svolod/format/reader.h"
#include "svolod/scene/bake_cache.h"
#include "svolod/scene/group_bake.h"
#include "svolod/scene/prepare.h"
#include "svolod/scene/resource_estimate.h"
#include "svolod/scene/scene.h"

namespace {

using namespace svolod;
using test_support::CliResult;
using test_support::Quote;
using test_support::TempDir;

void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// A unit cube cage (quads), offset by `shift` along x so two files differ.
std::string CubeObj(float shift = 0) {
  std::string s;
  for (int i = 0; i < 8; ++i)
    s += "v " + std::to_string((i & 1 ? 0.5f : -0.5f) + shift) + " " +
         std::to_string(i & 2 ? 0.5f : -0.5f) + " " + std::to_string(i & 4 ? 0.5f : -0.5f) + "\n";
  s += "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n";
  return s;
}

// Camera at the origin looking down -z; two far blocks (separate groups at lambda 1), one near
// box that stays triangles, one emissive lamp.
std::string StreetScene() {
  return R"({"svolod_scene": 1,
    "camera": {"eye": [0, 0, 0], "target": [0, 0, -1], "up": [0, 1, 0], "fov": 60,
               "width": 64, "height": 48},
    "environment": {"color": [0.5, 0.5, 0.5]},
    "materials": [{"name": "red", "base_color": [0.9, 0.1, 0.1], "roughness": 0.3},
                  {"name": "lamp", "emission": [5, 5, 5]}],
    "meshes": [{"name": "a", "path": "a.obj", "subdiv": 1},
               {"name": "b", "path": "b.obj", "subdiv": 1, "material": "red"},
               {"name": "lamp", "path": "a.obj", "subdiv": 0, "material": "lamp"}],
    "nodes": [
      {"name": "near", "mesh": "a", "translate": [0, -1, -10], "scale": [40, 0.1, 40]},
      {"name": "lamp", "mesh": "lamp", "translate": [2, 1, -300]},
      {"name": "block_a", "translate": [-40, 0, -300], "children": [
        {"name": "a0", "mesh": "a"}, {"name": "a1", "mesh": "a", "translate": [2, 0, 0]}]},
      {"name": "block_b", "translate": [40, 0, -300], "children": [
        {"name": "b0", "mesh": "b", "rotate": [0, 1, 0, 90]},
        {"name": "b1", "mesh": "b", "translate": [0, 2, 0], "scale": [1, 2, 1]}]}
    ]})";
}

struct Street {
  TempDir dir;
  std::filesystem::path scene_file;
  Street() {
    WriteText(dir.path() / "a.obj", CubeObj());
    WriteText(dir.path() / "b.obj", CubeObj(0.25f));
    scene_file = dir.path() / "street.json";
    WriteText(scene_file, StreetScene());
  }
};

TEST(SceneJson, ReadsHierarchyTransformsMaterialsAndOverrides) {
  Street street;
  const scene::Scene s = scene::LoadScene(street.scene_file);
  ASSERT_EQ(s.meshes.size(), 3u);
  ASSERT_TRUE(s.camera);
  EXPECT_EQ(s.camera->width, 64);
  EXPECT_EQ(s.roots.size(), 4u);
  EXPECT_EQ(s.nodes.size(), 8u);
  EXPECT_FLOAT_EQ(s.meshes[1].cage.Get()->materials.at(0).params.base_color[0], 0.9f);
  EXPECT_TRUE(s.meshes[2].emissive());
  EXPECT_FALSE(s.meshes[0].emissive());
  const std::vector<scene::Instance> inst = scene::FlattenInstances(s);
  ASSERT_EQ(inst.size(), 6u);
  // block_a/a1: parent translate (-40, 0, -300) then own (2, 0, 0).
  const auto a1 = std::find_if(inst.begin(), inst.end(),
                               [](const scene::Instance& i) { return i.path == "block_a/a1"; });
  ASSERT_NE(a1, inst.end());
  const svolod::Vec3f p = a1->to_world.Point({0, 0, 0});
  EXPECT_FLOAT_EQ(p.x, -38);
  EXPECT_FLOAT_EQ(p.z, -300);
  // block_b/b1: scale y by 2 then translate: the unit cube's box is 1 x 2 x 1 around y = 2.
  const auto b1 = std::find_if(inst.begin(), inst.end(),
                               [](const scene::Instance& i) { return i.path == "block_b/b1"; });
  ASSERT_NE(b1, inst.end());
  EXPECT_NEAR(b1->world_bounds.max[1] - b1->world_bounds.min[1], 2, 1e-5);
  EXPECT_NEAR(b1->world_bounds.min[1], 1, 1e-5);
  // Rotation of 90 degrees about +y maps +x to -z.
  const auto b0 = std::find_if(inst.begin(), inst.end(),
                               [](const scene::Instance& i) { return i.path == "block_b/b0"; });
  const svolod::Vec3f x = b0->to_world.Vector({1, 0, 0});
  EXPECT_NEAR(x.x, 0, 1e-6);
  EXPECT_NEAR(x.z, -1, 1e-6);
}

// Each bad scene gives one InputError naming the file and where in it.
TEST(SceneJson, RefusesBadScenesNamingTheFileAndThePath) {
  Street street;
  const struct {
    const char* edit_from;
    const char* edit_to;
    const char* expect;
  } cases[] = {
      {R"("svolod_scene": 1,)", R"("svolod_scene": 1, "lights": [],)", "lights: unknown key"},
      {R"("svolod_scene": 1,)", R"("svolod_scene": 1, "lod": {"max_svo_fraction": 0},)",
       "lod.max_svo_fraction"},
      {R"("path": "b.obj")", R"("path": "missing.obj")", "meshes[1].path"},
      {R"("material": "red")", R"("material": "blue")", "no material named 'blue'"},
      {R"({"name": "a0", "mesh": "a"})", R"({"name": "a0", "mesh": "zz"})",
       "nodes[2].children[0].mesh"},
      {R"("scale": [1, 2, 1])", R"("scale": [1, 0, 1])", "singular"},
      {R"("roughness": 0.3)", R"("roughness": 3)", "outside [0, 1]"},
      {R"("fov": 60)", R"("fov": 200)", "camera.fov"},
      {R"("scale": [40, 0.1, 40]})", R"("scale": [40, 0.1, 40], "lod": "sometimes"})",
       "nodes[0].lod"},
  };
  for (const auto& c : cases) {
    std::string text = StreetScene();
    const auto at = text.find(c.edit_from);
    ASSERT_NE(at, std::string::npos) << c.edit_from;
    text.replace(at, std::string(c.edit_from).size(), c.edit_to);
    const auto bad = street.dir.path() / "bad.json";
    WriteText(bad, text);
    try {
      scene::LoadScene(bad);
      ADD_FAILURE() << "accepted: " << c.edit_to;
    } catch (const baker::InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("bad.json"), std::string::npos) << what;
      EXPECT_NE(what.find(c.expect), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  }
  WriteText(street.dir.path() / "bad.json", "{\"svolod_scene\": 1, \"nodes\": [");
  EXPECT_THROW(scene::LoadScene(street.dir.path() / "bad.json"), baker::InputError);
}

// Meshes are imported in parallel, yet a scene with several broken meshes always reports the
// first in file order, as a sequential load would.
TEST(SceneJson, OfSeveralBrokenMeshesTheFirstIsReported) {
  Street street;
  WriteText(street.dir.path() / "a.obj", "v 0 0 0\nv 1 0 0\nf 1 2 9\n");
  WriteText(street.dir.path() / "b.obj", "v 0 0 0\nf 1 5 6\n");
  for (int round = 0; round < 8; ++round) {
    try {
      scene::LoadScene(street.scene_file);
      ADD_FAILURE() << "a broken mesh was accepted";
    } catch (const baker::InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("a.obj"), std::string::npos) << what;
      EXPECT_EQ(what.find("b.obj"), std::string::npos) << what;
    }
  }
}

std::filesystem::path SharedData(const char* relative) {
  return std::filesystem::path(SVOLOD_SHARED_DATA) / relative;
}

// The manifest's counts: 29 meshes, 82 nodes, 67 mesh instances, 121,496 instanced triangles.
TEST(SceneGltf, KeepsTheHierarchyAndInstancesOfTheEngine) {
  const auto path = SharedData("pbr/2CylinderEngine/2CylinderEngine.gltf");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << path;
  const scene::Scene s = scene::LoadScene(path);
  EXPECT_EQ(s.nodes.size(), 82u);
  EXPECT_EQ(s.meshes.size(), 29u);
  for (const auto& m : s.meshes) EXPECT_EQ(m.subdiv, 0);  // final surfaces, not cages
  const auto inst = scene::FlattenInstances(s);
  EXPECT_EQ(inst.size(), 67u);
  std::uint64_t triangles = 0;
  for (const auto& i : inst)
    triangles += s.meshes[static_cast<std::size_t>(i.mesh)].cage.Get()->face_count();
  // The manifest counts glTF's triangles; the importer drops those with a repeated vertex.
  EXPECT_LE(triangles, 121496u);
  EXPECT_GT(triangles, 121496u * 9 / 10) << triangles;
  // Instancing: fewer distinct meshes than instances, and the hierarchy is deeper than one.
  int depth_two = 0;
  for (const auto& i : inst) depth_two += i.path.find('/') != std::string::npos;
  EXPECT_GT(depth_two, 0);
}

TEST(SceneGltf, MapsMetallicRoughnessMaterials) {
  const auto path = SharedData("pbr/CesiumMilkTruck/CesiumMilkTruck.gltf");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << path;
  const scene::Scene s = scene::LoadScene(path);
  EXPECT_EQ(s.nodes.size(), 5u);
  EXPECT_EQ(scene::FlattenInstances(s).size(), 3u);  // the two wheels share one mesh
  bool textured = false;
  for (const auto& m : s.meshes)
    for (const auto& mat : m.cage.Get()->materials) {
      EXPECT_FLOAT_EQ(mat.params.specular, 0.5f);  // glTF's F0 of 4%
      textured =
          textured || mat.textures.base_color.find("CesiumMilkTruck.png") != std::string::npos;
    }
  EXPECT_TRUE(textured);
}

scene::PrepareOptions StreetOptions(const scene::Scene& s, const std::filesystem::path& cache) {
  scene::PrepareOptions o;
  o.camera = s.camera->camera;
  o.width = s.camera->width;
  o.height = s.camera->height;
  o.cache_dir = cache;
  o.lod.lambda = 1;
  return o;
}

TEST(ScenePrepare, BakesGroupsOnceAndRebakesOnlyWhatChanged) {
  Street street;
  const auto cache = street.dir.path() / "cache";
  scene::Scene s = scene::LoadScene(street.scene_file);
  scene::PreparedScene first = scene::PrepareScene(s, StreetOptions(s, cache));
  // The two far blocks pass apart from the near box; the lamp is emissive and stays triangles.
  ASSERT_GE(first.groups.size(), 2u);
  EXPECT_EQ(first.cache_misses, first.groups.size());
  EXPECT_EQ(first.cache_hits, 0u);
  EXPECT_GT(first.triangles, 0u);  // the near box and the lamp
  std::uint64_t replaced = 0;
  for (const auto& g : first.groups) {
    EXPECT_TRUE(std::filesystem::exists(g.file)) << g.name;
    // Verified as it was stored: its first hit need not read it whole.
    EXPECT_TRUE(
        std::filesystem::exists(std::filesystem::path(g.file).replace_extension(".verified")))
        << g.name;
    EXPECT_LE(g.bake_vres, 256u);
    replaced += g.triangles_replaced;
  }
  EXPECT_EQ(replaced, first.triangles_replaced);
  // Four far cubes at level 1: 6 quads -> 24 quads -> 48 triangles each.
  EXPECT_EQ(first.triangles_replaced, 4u * 48u);

  scene::PreparedScene second = scene::PrepareScene(s, StreetOptions(s, cache));
  EXPECT_EQ(second.cache_hits, first.groups.size());
  EXPECT_EQ(second.cache_misses, 0u);
  for (std::size_t g = 0; g < first.groups.size(); ++g)
    EXPECT_EQ(first.groups[g].key, second.groups[g].key);

  // Change b.obj only: block_b re-bakes, block_a hits.
  WriteText(street.dir.path() / "b.obj", CubeObj(0.3f));
  s = scene::LoadScene(street.scene_file);
  scene::PreparedScene third = scene::PrepareScene(s, StreetOptions(s, cache));
  EXPECT_EQ(third.cache_misses, 1u);
  EXPECT_EQ(third.cache_hits, first.groups.size() - 1);
  for (const auto& g : third.groups)
    EXPECT_EQ(g.cache_hit, g.name.find("block_b") == std::string::npos) << g.name;

  // A corrupt cache file is a miss, baked again, not an error.
  std::filesystem::resize_file(third.groups[0].file, 100);
  scene::PreparedScene fourth = scene::PrepareScene(s, StreetOptions(s, cache));
  EXPECT_EQ(fourth.cache_misses, 1u);

  // So is one byte flipped inside an entry (its size unchanged): a hit is verified, checksums
  // and all, and a corrupt one is baked again and replaced, with a warning. Verified entries
  // are recorded beside the file and not verified again while unchanged.
  const std::filesystem::path victim = fourth.groups[1].file;
  EXPECT_TRUE(
      std::filesystem::exists(std::filesystem::path(victim).replace_extension(".verified")));
  {
    std::fstream f(victim, std::ios::in | std::ios::out | std::ios::binary);
    const auto middle = static_cast<std::streamoff>(std::filesystem::file_size(victim) / 2);
    f.seekg(middle);
    const char c = static_cast<char>(f.get());
    f.seekp(middle);
    f.put(static_cast<char>(c ^ 0x10));
  }
  scene::PreparedScene fifth = scene::PrepareScene(s, StreetOptions(s, cache));
  EXPECT_EQ(fifth.cache_misses, 1u);
  EXPECT_FALSE(fifth.groups[1].cache_hit);
  const bool warned = std::any_of(fifth.warnings.begin(), fifth.warnings.end(), [&](const auto& w) {
    return w.find(victim.filename().string()) != std::string::npos &&
           w.find("baked again") != std::string::npos;
  });
  EXPECT_TRUE(warned);
  EXPECT_NO_THROW(format::SvoFile::Open(victim).Verify());
  EXPECT_EQ(scene::PrepareScene(s, StreetOptions(s, cache)).cache_misses, 0u);

  // Bake parameters are part of the key.
  scene::PrepareOptions ellipse = StreetOptions(s, cache);
  ellipse.bake.distribution = format::Distribution::kEllipse;
  EXPECT_EQ(scene::PrepareScene(s, ellipse).cache_misses, first.groups.size());

  // lambda 0: no groups, every cube as triangles.
  scene::PrepareOptions truth = StreetOptions(s, cache);
  truth.lod.lambda = 0;
  const scene::PreparedScene all = scene::PrepareScene(s, truth);
  EXPECT_TRUE(all.groups.empty());
  EXPECT_EQ(all.triangles, first.triangles + first.triangles_replaced);
}

// Cages loaded on demand: the load keeps none, the selection, keys and memory prediction need
// none, PrepareScene imports only what bakes or renders as triangles and drops it again, and the
// result is the held load's. A file changed after the load fails its import, naming the file.
TEST(ScenePrepare, CagesLoadedOnDemandGiveTheSameRenderAndAreDroppedAfter) {
  Street street;
  const auto cache = street.dir.path() / "cache";
  const scene::Scene held = scene::LoadScene(street.scene_file);
  scene::SceneLoadOptions load;
  load.cages = scene::SceneLoadOptions::Cages::kOnDemand;
  const scene::Scene lazy = scene::LoadScene(street.scene_file, load);
  ASSERT_EQ(lazy.meshes.size(), held.meshes.size());
  for (std::size_t m = 0; m < lazy.meshes.size(); ++m) {
    const scene::MeshAsset& a = lazy.meshes[m];
    const scene::MeshAsset& b = held.meshes[m];
    EXPECT_TRUE(a.cage.on_demand());
    EXPECT_FALSE(a.cage.resident()) << a.name;
    EXPECT_TRUE(b.cage.resident());
    EXPECT_EQ(a.cage_hash, b.cage_hash);
    EXPECT_EQ(a.cage_hash.size(), 32u);
    EXPECT_EQ(a.face_counts.faces, 6u);
    EXPECT_EQ(a.face_counts.corners, 24u);
    EXPECT_EQ(a.cage_bytes, scene::CageBytes(*b.cage.Get()));
    EXPECT_GT(a.cage_bytes, 8u * 12u);
  }
  EXPECT_NE(lazy.meshes[0].cage_hash, lazy.meshes[1].cage_hash);  // b.obj differs

  // The prediction counts the cages it must import: all three (bakes and triangles) while the
  // cache is cold, and none of the baked meshes' once it is warm.
  const scene::PrepareOptions options = StreetOptions(lazy, cache);
  const scene::RenderMemoryEstimate cold =
      scene::EstimateRenderMemory(lazy, scene::PlanGroupBakes(lazy, options), options);
  EXPECT_EQ(cold.cage_bytes,
            lazy.meshes[0].cage_bytes + lazy.meshes[1].cage_bytes + lazy.meshes[2].cage_bytes);
  EXPECT_EQ(
      scene::EstimateRenderMemory(held, scene::PlanGroupBakes(held, options), options).cage_bytes,
      0u);

  const scene::PreparedScene from_held = scene::PrepareScene(held, options);
  const scene::PreparedScene from_lazy = scene::PrepareScene(lazy, options);
  ASSERT_EQ(from_lazy.groups.size(), from_held.groups.size());
  EXPECT_EQ(from_lazy.cache_hits, from_held.groups.size());  // the same keys
  EXPECT_EQ(from_lazy.triangles, from_held.triangles);
  EXPECT_EQ(from_lazy.triangles_replaced, from_held.triangles_replaced);
  for (std::size_t g = 0; g < from_held.groups.size(); ++g)
    EXPECT_EQ(from_lazy.groups[g].key, from_held.groups[g].key);
  for (const scene::MeshAsset& a : lazy.meshes) EXPECT_FALSE(a.cage.resident()) << a.name;
  for (const scene::MeshAsset& b : held.meshes) EXPECT_TRUE(b.cage.resident()) << b.name;
  // Warm: only the near box and the lamp (mesh a's file, as triangles) are imported.
  const scene::RenderMemoryEstimate warm =
      scene::EstimateRenderMemory(lazy, scene::PlanGroupBakes(lazy, options), options);
  EXPECT_EQ(warm.cage_bytes, lazy.meshes[0].cage_bytes + lazy.meshes[2].cage_bytes);

  // Imported again, the cage is the held load's; its file changed after the load, an import
  // fails and says so.
  EXPECT_EQ(lazy.meshes[1].cage.Get()->positions, held.meshes[1].cage.Get()->positions);
  EXPECT_TRUE(lazy.meshes[1].cage.resident());
  lazy.meshes[1].cage.Release();
  EXPECT_FALSE(lazy.meshes[1].cage.resident());
  held.meshes[1].cage.Release();  // held for good
  EXPECT_TRUE(held.meshes[1].cage.resident());
  WriteText(street.dir.path() / "b.obj", CubeObj(0.5f));
  try {
    lazy.meshes[1].cage.Get();
    ADD_FAILURE() << "a changed file was imported";
  } catch (const baker::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("b.obj"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("changed"), std::string::npos) << e.what();
  }
}

// max_svo_fraction: a group whose SVO takes more than that fraction of its triangles' memory
// renders as triangles, from the same cached bake; a huge fraction is the paper's selection.
TEST(ScenePrepare, AGroupThatSavesTooLittleMemoryStaysTriangles) {
  Street street;
  const auto cache = street.dir.path() / "cache";
  const scene::Scene s = scene::LoadScene(street.scene_file);
  scene::PrepareOptions paper = StreetOptions(s, cache);
  paper.max_svo_fraction = 1e30;
  const scene::PreparedScene all = scene::PrepareScene(s, paper);
  ASSERT_GE(all.groups.size(), 2u);
  for (const auto& g : all.groups) EXPECT_FALSE(g.kept_as_triangles) << g.name;
  // Each group's SVO against its triangles, at the 100 B a triangle the selection counts.
  double highest = 0;
  for (const auto& g : all.groups)
    highest = std::max(highest, static_cast<double>(g.file_bytes) /
                                    (100.0 * static_cast<double>(g.triangles_replaced)));
  ASSERT_GT(highest, 0);

  scene::PrepareOptions at = paper;  // every SVO within the fraction: the same groups
  at.max_svo_fraction = highest;
  const scene::PreparedScene same = scene::PrepareScene(s, at);
  for (const auto& g : same.groups) EXPECT_FALSE(g.kept_as_triangles) << g.name;
  EXPECT_EQ(same.triangles_replaced, all.triangles_replaced);

  scene::PrepareOptions below = paper;  // every SVO too large: all triangles, nothing re-baked
  below.max_svo_fraction = 0.99 * highest;
  const scene::PreparedScene none = scene::PrepareScene(s, below);
  EXPECT_EQ(none.cache_misses, 0u);
  ASSERT_EQ(none.groups.size(), all.groups.size());
  std::uint64_t kept_triangles = 0;
  for (const auto& g : none.groups)
    if (g.kept_as_triangles) kept_triangles += g.triangles_replaced;
  EXPECT_GT(kept_triangles, 0u);
  EXPECT_EQ(none.triangles_replaced, all.triangles_replaced - kept_triangles);
  EXPECT_EQ(none.triangles, all.triangles + kept_triangles);
}

// A scene of one node of one mesh (subdiv 0) with `lod`, seen by a 32 x 32 camera on +z at
// eye_z, looking at the origin.
scene::Scene OneNodeScene(const TempDir& dir, const std::string& obj, float eye_z,
                          const std::string& lod) {
  WriteText(dir.path() / "m.obj", obj);
  WriteText(dir.path() / "s.json", R"({"svolod_scene": 1, "camera": {"eye": [0, 0, )" +
                                       std::to_string(eye_z) +
                                       R"(], "target": [0, 0, 0], "width": 32, "height": 32},
    "meshes": [{"name": "m", "path": "m.obj", "subdiv": 0}],
    "nodes": [{"name": "m", "mesh": "m", "lod": ")" +
                                       lod + R"("}]})");
  return scene::LoadScene(dir.path() / "s.json");
}

// A bake is tessellated for half a voxel but never finer than the triangles it stands in for at
// that view: a subdivision cube seen from near and far (lambda 1, a 64 px image) never bakes more
// triangles than it replaces. Half a voxel alone is one level finer than the pixel at most of
// these distances, where the two must now be equal.
TEST(ScenePrepare, ABakeIsNeverTessellatedFinerThanTheTrianglesItReplaces) {
  TempDir dir;
  WriteText(dir.path() / "m.obj", CubeObj());
  int capped = 0;
  for (const int eye_z : {2, 4, 8, 16, 32}) {
    WriteText(dir.path() / "s.json", R"({"svolod_scene": 1, "camera": {"eye": [0, 0, )" +
                                         std::to_string(eye_z) +
                                         R"(], "target": [0, 0, 0], "width": 64, "height": 64},
      "meshes": [{"name": "m", "path": "m.obj", "subdiv": "auto"}],
      "nodes": [{"name": "m", "mesh": "m", "lod": "always"}]})");
    const scene::Scene s = scene::LoadScene(dir.path() / "s.json");
    const scene::BakePlan plan = scene::PlanGroupBakes(s, StreetOptions(s, dir.path() / "cache"));
    ASSERT_EQ(plan.groups.size(), 1u) << eye_z;
    const scene::GroupBake& g = plan.groups[0];
    EXPECT_GT(g.triangles_baked, 0u) << eye_z;
    EXPECT_LE(g.triangles_baked, g.triangles_replaced) << "eye at z " << eye_z;
    capped += g.triangles_baked == g.triangles_replaced;
  }
  EXPECT_GE(capped, 3);
}

// A box of 12 triangles a tenth of a pixel wide, at a tiny lambda, asks for a bake whose voxels
// would outweigh its triangles many times over: it is not baked at all (nothing in the cache) and
// renders as triangles, exactly as if it had been baked and then thrown away.
TEST(ScenePrepare, AGroupWhoseVoxelsMustOutweighItsTrianglesIsNotBaked) {
  TempDir dir;
  const scene::Scene s = OneNodeScene(dir, CubeObj(), 500, "auto");
  scene::PrepareOptions o = StreetOptions(s, dir.path() / "cache");
  o.lod.lambda = 0.001;
  const scene::PreparedScene p = scene::PrepareScene(s, o);
  ASSERT_EQ(p.groups.size(), 1u);
  EXPECT_TRUE(p.groups[0].bake_skipped);
  EXPECT_TRUE(p.groups[0].kept_as_triangles);
  EXPECT_EQ(p.bakes_skipped, 1u);
  EXPECT_EQ(p.cache_misses, 0u);
  EXPECT_EQ(p.triangles, 12u);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "cache") &&
               std::any_of(std::filesystem::directory_iterator(dir.path() / "cache"),
                           std::filesystem::directory_iterator(),
                           [](const auto& e) { return e.path().extension() == ".svo"; }));
  // "always" still bakes it.
  const scene::PreparedScene forced =
      scene::PrepareScene(OneNodeScene(dir, CubeObj(), 500, "always"), o);
  ASSERT_EQ(forced.groups.size(), 1u);
  EXPECT_FALSE(forced.groups[0].bake_skipped);
  EXPECT_FALSE(forced.groups[0].kept_as_triangles);
}

// svolod cache clean: stale temporaries and orphaned records go, other files stay; --verify
// removes a corrupt entry; eviction goes least recently used first (a hit renews an entry); a
// dry run removes nothing.
TEST(BakeCacheClean, RemovesWhatIsStaleOrCorruptAndEvictsTheLeastRecentlyUsed) {
  Street street;
  const auto cache = street.dir.path() / "cache";
  const scene::Scene s = scene::LoadScene(street.scene_file);
  const scene::PreparedScene p = scene::PrepareScene(s, StreetOptions(s, cache));
  ASSERT_GE(p.groups.size(), 2u);
  const auto count = [&](const char* extension) {
    return std::count_if(std::filesystem::directory_iterator(cache),
                         std::filesystem::directory_iterator(),
                         [&](const auto& e) { return e.path().extension() == extension; });
  };
  const auto entries = static_cast<std::size_t>(count(".svo"));
  // A temporary of a writer that is gone (no process has pid 2^22 + 1 > pid_max), an orphaned
  // record, and a file that is not the cache's.
  const std::string host = [] {
    char h[256] = {};
    gethostname(h, sizeof h - 1);
    return std::string(h);
  }();
  WriteText(cache / (".x.svo.tmp." + host + ".4194305.abcdef"), "partial");
  WriteText(cache / "0123456789abcdef0123456789abcdef.verified", "orphan");
  WriteText(cache / "notes.txt", "mine");

  scene::CacheCleanOptions dry;
  dry.dry_run = true;
  dry.max_bytes = 0;
  const scene::CacheCleanReport would = scene::CleanBakeCache(cache, dry);
  EXPECT_EQ(would.stale_temporaries, 1u);
  EXPECT_EQ(would.orphan_records, 1u);
  EXPECT_EQ(would.evicted, entries);
  EXPECT_EQ(static_cast<std::size_t>(count(".svo")), entries);  // nothing removed

  // Corrupt the first group's file; the second is used again (a hit) and so is the most recent.
  const std::filesystem::path corrupt = p.groups[0].file;
  {
    std::fstream f(corrupt, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(std::filesystem::file_size(corrupt) / 2));
    f.put('\x55');
  }
  scene::CacheCleanOptions verify;
  verify.verify = true;
  const scene::CacheCleanReport cleaned = scene::CleanBakeCache(cache, verify);
  EXPECT_EQ(cleaned.stale_temporaries, 1u);
  EXPECT_EQ(cleaned.orphan_records, 1u);
  EXPECT_EQ(cleaned.corrupt, 1u);
  EXPECT_FALSE(std::filesystem::exists(corrupt));
  EXPECT_TRUE(std::filesystem::exists(cache / "notes.txt"));
  EXPECT_EQ(cleaned.entries_left, entries - 1);

  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const scene::BakeCache store(cache);
  ASSERT_TRUE(store.Find(p.groups[1].key).has_value());
  scene::CacheCleanOptions bound;
  bound.max_bytes = std::filesystem::file_size(p.groups[1].file);
  const scene::CacheCleanReport evicted = scene::CleanBakeCache(cache, bound);
  EXPECT_EQ(evicted.entries_left, 1u);
  EXPECT_EQ(evicted.evicted, entries - 2);
  EXPECT_TRUE(std::filesystem::exists(p.groups[1].file));
  EXPECT_LE(evicted.bytes_left, bound.max_bytes);
}

// A group the bake refuses (a needle no sampling ray hits) renders as triangles with a warning
// naming it; the render goes on.
TEST(ScenePrepare, AGroupThatCannotBeBakedStaysTriangles) {
  TempDir dir;
  const scene::Scene s =
      OneNodeScene(dir, "v 0 0 0\nv 1 0 0\nv 1 0.0000001 0\nf 1 2 3\n", 5, "always");
  scene::PrepareOptions o = StreetOptions(s, dir.path() / "cache");
  const scene::PreparedScene p = scene::PrepareScene(s, o);
  ASSERT_EQ(p.groups.size(), 1u);
  EXPECT_TRUE(p.groups[0].bake_failed);
  EXPECT_TRUE(p.groups[0].kept_as_triangles);
  EXPECT_EQ(p.triangles, 1u);
  EXPECT_EQ(p.triangles_replaced, 0u);
  const bool warned = std::any_of(p.warnings.begin(), p.warnings.end(), [](const std::string& w) {
    return w.find("'m'") != std::string::npos &&
           w.find("rendered as triangles") != std::string::npos;
  });
  EXPECT_TRUE(warned);
  // The refusal is kept by key: the next render neither bakes nor tessellates for it again, and
  // still says why.
  const scene::PreparedScene again = scene::PrepareScene(s, o);
  EXPECT_TRUE(again.groups[0].bake_failed);
  EXPECT_TRUE(again.groups[0].kept_as_triangles);
  EXPECT_EQ(again.cache_misses, 0u);
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "cache" / (p.groups[0].key + ".refused")));
  EXPECT_TRUE(std::any_of(again.warnings.begin(), again.warnings.end(), [](const std::string& w) {
    return w.find("rendered as triangles") != std::string::npos;
  }));
}

// A quad from (-1, -1, 0) to (1, 1, 0) facing +z, with glTF UVs (v down: (0, 0) at the top
// left), in dir/quad.bin; `body` holds the glTF's materials, nodes, cameras and textures. Mesh i
// is the quad with material i for i < materials; with none, mesh 0 has no material.
std::filesystem::path WriteGltfQuad(const std::filesystem::path& dir, const std::string& name,
                                    const std::string& body, int materials) {
  std::string bin;
  const auto put = [&](const auto& values) {
    bin.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(values[0]));
  };
  put(std::vector<float>{-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0});
  put(std::vector<float>{0, 1, 1, 1, 1, 0, 0, 0});
  put(std::vector<std::uint16_t>{0, 1, 2, 0, 2, 3});
  WriteText(dir / "quad.bin", bin);
  std::string meshes;
  for (int m = 0; m < std::max(materials, 1); ++m)
    meshes += std::string(m ? ", " : "") +
              R"({"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2)" +
              (materials ? R"(, "material": )" + std::to_string(m) : "") + "}]}";
  const std::string gltf = R"({"asset": {"version": "2.0"}, "scene": 0,
    "buffers": [{"uri": "quad.bin", "byteLength": 92}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48},
                    {"buffer": 0, "byteOffset": 48, "byteLength": 32},
                    {"buffer": 0, "byteOffset": 80, "byteLength": 12}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
                   "min": [-1, -1, 0], "max": [1, 1, 0]},
                  {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"},
                  {"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}],
    "meshes": [)" + meshes +
                           "],\n" + body + "}";
  WriteText(dir / name, gltf);
  return dir / name;
}

// Three camera nodes: "inside" first (the default), "front" 5 units in front of the quad, and
// "side" (camera 2) on +x looking down -x.
constexpr const char* kThreeCameras = R"(
    "scenes": [{"nodes": [0, 1, 2, 3]}],
    "nodes": [{"name": "quad", "mesh": 0},
              {"name": "inside", "camera": 0, "translation": [0, 0, 0.01]},
              {"name": "front", "camera": 1, "translation": [0, 0, 5]},
              {"name": "side", "camera": 2, "translation": [5, 0, 0],
               "rotation": [0, 0.70710678, 0, 0.70710678]}],
    "cameras": [{"type": "perspective", "perspective": {"yfov": 0.5, "znear": 0.1}},
                {"name": "hero", "type": "perspective", "perspective": {"yfov": 0.6, "znear": 0.1}},
                {"type": "perspective", "perspective": {"yfov": 0.7, "znear": 0.1}}])";

TEST(SceneGltf, CameraNodesByNameOrIndex) {
  const TempDir dir;
  const auto file = WriteGltfQuad(dir.path(), "cameras.gltf", kThreeCameras, 0);
  const scene::Scene s = scene::LoadScene(file);
  ASSERT_EQ(s.cameras.size(), 3u);
  EXPECT_EQ(s.cameras[0].node_name, "inside");
  EXPECT_EQ(s.cameras[1].node_name, "front");
  EXPECT_EQ(s.cameras[1].camera_name, "hero");
  EXPECT_EQ(s.cameras[2].node_name, "side");
  ASSERT_TRUE(s.camera.has_value());
  EXPECT_FLOAT_EQ(s.camera->camera.eye.z, 0.01f);  // the first is the default
  const runtime::Camera& front = scene::FindCamera(s, "front").spec.camera;
  EXPECT_FLOAT_EQ(front.eye.z, 5.0f);
  EXPECT_NEAR(front.vertical_fov_degrees, 0.6 * 180 / M_PI, 1e-4);
  const scene::NamedCamera& side = scene::FindCamera(s, "2");  // an index into cameras
  EXPECT_EQ(side.node_name, "side");
  EXPECT_NEAR(side.spec.camera.target.x - side.spec.camera.eye.x, -1.0f, 1e-5f);
  try {
    scene::FindCamera(s, "nope");
    ADD_FAILURE() << "no InputError";
  } catch (const baker::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("cameras.gltf"), std::string::npos) << m;
    EXPECT_NE(m.find("'front' (camera 1)"), std::string::npos) << m;
  }
}

TEST(SceneRender, CliPicksTheCameraNodeAndReportsIt) {
  const TempDir dir;
  const auto file = WriteGltfQuad(dir.path(), "cameras.gltf", kThreeCameras, 0);
  const auto stats = dir.path() / "stats.json";
  const std::string base = "render " + Quote(file) + " -o " + Quote(dir.path() / "img.exr") +
                           " --spp 1 --bounces 0 --width 8 --height 8 --lambda 0 --stats-json " +
                           Quote(stats);
  const auto camera_of = [&]() {
    std::ifstream in(stats);
    return nlohmann::json::parse(in)["camera"];
  };
  CliResult r = test_support::RunCli(SVOLOD_BIN, base, dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("3 cameras, rendering the first, 'inside'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("'side' (2)"), std::string::npos) << r.err;
  EXPECT_EQ(camera_of()["source"]["node"], "inside");

  r = test_support::RunCli(SVOLOD_BIN, base + " --camera-node front", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("cameras, rendering the first"), std::string::npos) << r.err;
  nlohmann::json camera = camera_of();
  EXPECT_EQ(camera["source"]["node"], "front");
  EXPECT_EQ(camera["source"]["name"], "hero");
  EXPECT_FLOAT_EQ(camera["eye"][2].get<float>(), 5.0f);

  r = test_support::RunCli(SVOLOD_BIN, base + " --camera-node 2", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(camera_of()["source"]["node"], "side");

  r = test_support::RunCli(SVOLOD_BIN, base + " --camera-node nope", dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("cameras.gltf: no camera node named 'nope'"), std::string::npos) << r.err;
}

// The linear RGB of pixel (x, y) of an EXR.
std::array<float, 3> Pixel(const std::filesystem::path& exr, int x, int y) {
  auto in = OIIO::ImageInput::open(exr.string());
  EXPECT_TRUE(in) << exr;
  if (!in) return {};
  const OIIO::ImageSpec& spec = in->spec();
  std::vector<float> rgb(static_cast<std::size_t>(spec.width * spec.height * spec.nchannels));
  EXPECT_TRUE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, rgb.data()));
  const std::size_t i = static_cast<std::size_t>((y * spec.width + x) * spec.nchannels);
  return {rgb[i], rgb[i + 1], rgb[i + 2]};
}

// glTF emission lights a scene (a sky box that emits no longer renders black), from behind too
// when the material is single-sided; a MASK leaf in front of it is a hole where its texture's
// alpha is below the cutoff.
TEST(SceneRender, GltfEmissionAndMaskedLeaves) {
  const TempDir dir;
  // The leaf's texture: RGBA, alpha 0 on the left half (u < 0.5), 1 on the right.
  {
    std::vector<unsigned char> rgba;
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 16; ++x)
        rgba.insert(rgba.end(), {20, 20, 20, static_cast<unsigned char>(x < 8 ? 0 : 255)});
    auto out = OIIO::ImageOutput::create((dir.path() / "leaf.png").string());
    ASSERT_TRUE(out);
    ASSERT_TRUE(out->open((dir.path() / "leaf.png").string(),
                          OIIO::ImageSpec(16, 16, 4, OIIO::TypeDesc::UINT8)));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, rgba.data()));
    ASSERT_TRUE(out->close());
  }
  const auto file = WriteGltfQuad(dir.path(), "sky.gltf", R"(
    "extensionsUsed": ["KHR_materials_emissive_strength"],
    "materials": [
      {"name": "sky", "doubleSided": false, "emissiveFactor": [1, 0.5, 0.25],
       "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 4}},
       "pbrMetallicRoughness": {"baseColorFactor": [0, 0, 0, 1]}},
      {"name": "leaf", "alphaMode": "MASK", "alphaCutoff": 0.5,
       "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}],
    "textures": [{"source": 0}], "images": [{"uri": "leaf.png"}],
    "scenes": [{"nodes": [0, 1, 2, 3]}],
    "nodes": [{"name": "sky", "mesh": 0, "scale": [10, 10, 1]},
              {"name": "leaf", "mesh": 1, "translation": [0, 0, 1]},
              {"name": "front", "camera": 0, "translation": [0, 0, 3]},
              {"name": "back", "camera": 0, "translation": [0, 0, -3],
               "rotation": [0, 1, 0, 0]}],
    "cameras": [{"type": "perspective", "perspective": {"yfov": 0.5, "znear": 0.1}}])",
                                  2);
  const auto render = [&](const std::string& camera, const std::string& name) {
    const auto out = dir.path() / name;
    const CliResult r = test_support::RunCli(
        SVOLOD_BIN,
        "render " + Quote(file) + " -o " + Quote(out) + " --camera-node " + camera +
            " --width 16 --height 16 --spp 4 --bounces 0 --lambda 0 --env-color 0,0,0",
        dir);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return out;
  };
  // From the front, through the leaf: its left half is a hole onto the sky, its right half
  // (lit from behind only) is dark.
  const auto front = render("front", "front.exr");
  const auto left = Pixel(front, 4, 8), right = Pixel(front, 11, 8);
  EXPECT_NEAR(left[0], 4.0f, 1e-3f);
  EXPECT_NEAR(left[1], 2.0f, 1e-3f);
  EXPECT_NEAR(left[2], 1.0f, 1e-3f);
  EXPECT_LT(right[0], 0.05f);
  // From behind: the single-sided sky is not culled, and emits both ways.
  const auto back = Pixel(render("back", "back.exr"), 8, 8);
  EXPECT_NEAR(back[0], 4.0f, 1e-3f);
}

// "Model no more than the image needs" for meshes given on the command line: a cage is
// tessellated to about a pixel at its nearest point, so a small image gets a coarser level than a
// large one; a mesh already finer renders as it is; --subdiv N overrides.
TEST(SceneRender, MeshInputsAreTessellatedToThePixel) {
  const TempDir dir;
  const auto cube = dir.path() / "cube.obj";
  WriteText(cube, CubeObj());
  // A 64 x 64 grid of quads: edges of 1/64, finer than a pixel of a 32-pixel image.
  std::string grid;
  for (int j = 0; j <= 64; ++j)
    for (int i = 0; i <= 64; ++i)
      grid += "v " + std::to_string(i / 64.0) + " " + std::to_string(j / 64.0) + " 0\n";
  for (int j = 0; j < 64; ++j)
    for (int i = 0; i < 64; ++i) {
      const int a = j * 65 + i + 1;
      grid += "f " + std::to_string(a) + " " + std::to_string(a + 1) + " " +
              std::to_string(a + 66) + " " + std::to_string(a + 65) + "\n";
    }
  const auto fine = dir.path() / "grid.obj";
  WriteText(fine, grid);
  const auto stats = dir.path() / "stats.json";
  const auto render = [&](const std::filesystem::path& mesh, int size, const std::string& extra) {
    const CliResult r = test_support::RunCli(
        SVOLOD_BIN,
        "render " + Quote(mesh) + " -o " + Quote(dir.path() / "img.exr") +
            " --spp 1 --bounces 0 --width " + std::to_string(size) + " --height " +
            std::to_string(size) + " --stats-json " + Quote(stats) + extra,
        dir);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    std::ifstream in(stats);
    const auto j = nlohmann::json::parse(in);
    return std::make_pair(j["mesh_subdiv_levels"][0].get<int>(),
                          j["memory"]["triangle_bytes"].get<std::uint64_t>());
  };
  const auto [small_level, small_bytes] = render(cube, 16, "");
  const auto [large_level, large_bytes] = render(cube, 1024, "");
  EXPECT_LT(small_level, large_level);
  EXPECT_LT(small_bytes, large_bytes);
  EXPECT_GE(small_level, 1);  // a cube cage is coarser than 16 pixels
  EXPECT_EQ(render(cube, 1024, " --subdiv 1").first, 1);
  EXPECT_EQ(render(fine, 32, "").first, 0);
  const CliResult bad = test_support::RunCli(
      SVOLOD_BIN, "render " + Quote(cube) + " -o " + Quote(dir.path() / "x.exr") + " --subdiv x",
      dir);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--subdiv"), std::string::npos) << bad.err;
}

TEST(SceneRender, CliRendersTheSceneWithGroupsAndStats) {
  Street street;
  const auto out = street.dir.path() / "img.exr";
  const auto stats = street.dir.path() / "stats.json";
  const auto groups = street.dir.path() / "groups.png";
  const std::string base = "render " + Quote(street.scene_file) + " -o " + Quote(out) +
                           " --spp 2 --cache " + Quote(street.dir.path() / "cache") +
                           " --stats-json " + Quote(stats);
  CliResult r = test_support::RunCli(
      SVOLOD_BIN, base + " --lambda 1 --show-groups " + Quote(groups), street.dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(out));
  EXPECT_TRUE(std::filesystem::exists(groups));
  std::ifstream in(stats);
  const auto j = nlohmann::json::parse(in);
  EXPECT_GE(j["lod"]["groups"].get<int>(), 2);
  EXPECT_GT(j["lod"]["triangles_replaced"].get<std::uint64_t>(), 0u);
  EXPECT_GT(j["memory"]["svo_bytes"].get<std::uint64_t>(), 0u);
  EXPECT_GT(j["time"]["bake_s"].get<double>(), 0);
  EXPECT_EQ(j["image"]["width"], 64);  // the scene's camera size

  // svolod compare: an image against itself has no error; the lambda 0 render differs from the
  // lambda 1 render, and a size mismatch is bad input naming both files.
  const auto truth = street.dir.path() / "truth.exr";
  ASSERT_EQ(test_support::RunCli(SVOLOD_BIN,
                                 "render " + Quote(street.scene_file) + " -o " + Quote(truth) +
                                     " --spp 2 --lambda 0",
                                 street.dir)
                .exit_code,
            0);
  CliResult same = test_support::RunCli(
      SVOLOD_BIN, "compare " + Quote(out) + " " + Quote(out) + " --json", street.dir);
  ASSERT_EQ(same.exit_code, 0) << same.err;
  EXPECT_EQ(nlohmann::json::parse(same.out)["rmse"].get<double>(), 0.0);
  const auto diff = street.dir.path() / "diff.png";
  CliResult lod = test_support::RunCli(
      SVOLOD_BIN, "compare " + Quote(out) + " " + Quote(truth) + " --json --diff " + Quote(diff),
      street.dir);
  ASSERT_EQ(lod.exit_code, 0) << lod.err;
  const double rmse = nlohmann::json::parse(lod.out)["rmse"].get<double>();
  EXPECT_GT(rmse, 0.0);
  EXPECT_LT(rmse, 0.5);
  EXPECT_TRUE(std::filesystem::exists(diff));
  const auto small = street.dir.path() / "small.exr";
  ASSERT_EQ(test_support::RunCli(SVOLOD_BIN,
                                 "render " + Quote(street.scene_file) + " -o " + Quote(small) +
                                     " --spp 1 --width 16 --height 8",
                                 street.dir)
                .exit_code,
            0);
  CliResult mismatch =
      test_support::RunCli(SVOLOD_BIN, "compare " + Quote(small) + " " + Quote(truth), street.dir);
  EXPECT_EQ(mismatch.exit_code, 2);
  EXPECT_NE(mismatch.err.find("small.exr"), std::string::npos) << mismatch.err;
  EXPECT_NE(mismatch.err.find("does not match"), std::string::npos) << mismatch.err;

  // Bad input: one line naming the file, exit 2.
  WriteText(street.dir.path() / "bad.json", R"({"svolod_scene": 2, "nodes": []})");
  CliResult bad = test_support::RunCli(SVOLOD_BIN,
                                       "render " + Quote(street.dir.path() / "bad.json") + " -o " +
                                           Quote(street.dir.path() / "bad.exr"),
                                       street.dir);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("bad.json: svolod_scene"), std::string::npos) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(street.dir.path() / "bad.exr"));
}

}  // namespace
