// Hybrid selection (scene/lowpoly_group.h): a group renders as its SVO, a meshoptimizer low-poly,
// or its triangles, whichever takes the least memory within the error lambda allows. Known
// answers of the choice; the low-poly cache file's round trip and every refusal; a finely
// gridded box (flat faces: its low-poly is 12 triangles and exact) that renders as a low-poly,
// matches its triangles' image, is found in the cache the second time and remade when corrupt;
// a smooth sphere whose low-poly cannot be simplified within a tiny bound, which stays an SVO;
// parts smaller than the bound, which a low-poly would lose; and the group view's hatching.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <tuple>

#include "support/file_bytes.h"
#include "support/shapes.h"
#include "svolod/format/error.h"
#include "svolod/runtime/group_view.h"
#include "svolod/runtime/image_error.h"
#include "svolod/scene/bake_cache.h"
#include "svolod/scene/group_bake.h"
#include "svolod/scene/lowpoly_group.h"
#include "svolod/scene/prepare.h"
#include "svolod/scene/scene.h"

namespace {

using namespace svolod;
using scene::GroupKind;
using test_support::TempDir;

TEST(ChooseGroupKind, TheLeastMemoryWithinTheFractionElseTriangles) {
  const auto choose = [](std::optional<std::uint64_t> svo, std::optional<std::uint64_t> low,
                         bool forced = false) {
    return scene::ChooseGroupKind({svo, low, /*triangle_bytes=*/1000, 0.5, forced});
  };
  EXPECT_EQ(choose(100, 200), GroupKind::kSvo);
  EXPECT_EQ(choose(200, 100), GroupKind::kLowpoly);
  EXPECT_EQ(choose(100, 100), GroupKind::kSvo);  // a tie: the paper's LOD
  EXPECT_EQ(choose(600, 400), GroupKind::kLowpoly);
  EXPECT_EQ(choose(400, 600), GroupKind::kSvo);
  EXPECT_EQ(choose(600, 700), GroupKind::kTriangles);  // neither saves half
  EXPECT_EQ(choose(std::nullopt, 400), GroupKind::kLowpoly);
  EXPECT_EQ(choose(400, std::nullopt), GroupKind::kSvo);
  EXPECT_EQ(choose(std::nullopt, std::nullopt), GroupKind::kTriangles);
  EXPECT_EQ(choose(900, 10, /*forced=*/true), GroupKind::kSvo);  // "always": its SVO
  EXPECT_EQ(choose(std::nullopt, 10, /*forced=*/true), GroupKind::kTriangles);
}

baker::TriangleMesh TwoTriangles() {
  baker::TriangleMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  m.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  m.triangles = {{0, 1, 2}, {1, 3, 2}};
  m.triangle_materials = {0, 1};
  m.corner_uvs = {{0, 0}, {1, 0}, {0, 1}, {1, 0}, {1, 1}, {0, 1}};
  m.materials.resize(2);
  return m;
}

std::string ErrorOf(const std::vector<std::byte>& bytes, std::size_t materials) {
  try {
    scene::DecodeLowpoly(bytes, std::vector<baker::Material>(materials), "x.lowpoly");
  } catch (const format::FormatError& e) {
    return e.what();
  }
  return "";
}

TEST(LowpolyFile, RoundTripsAndRefusesEveryCorruptionNamingTheFile) {
  const baker::TriangleMesh m = TwoTriangles();
  const std::vector<std::byte> bytes = scene::EncodeLowpoly(m, 0.125f);
  EXPECT_EQ(bytes.size(), 72 + 4 * 24 + 2 * (12 + 4 + 24));
  const scene::LowpolyInfo info = scene::CheckLowpoly(bytes, "x.lowpoly");
  EXPECT_EQ(info.vertices, 4u);
  EXPECT_EQ(info.triangles, 2u);
  EXPECT_EQ(info.materials, 2u);
  EXPECT_EQ(info.error, 0.125f);
  const baker::TriangleMesh back =
      scene::DecodeLowpoly(bytes, std::vector<baker::Material>(2), "x.lowpoly");
  EXPECT_EQ(back.positions, m.positions);
  EXPECT_EQ(back.normals, m.normals);
  EXPECT_EQ(back.triangles, m.triangles);
  EXPECT_EQ(back.triangle_materials, m.triangle_materials);
  EXPECT_EQ(back.corner_uvs, m.corner_uvs);

  std::vector<std::byte> truncated(bytes.begin(), bytes.end() - 1);
  EXPECT_NE(ErrorOf(truncated, 2).find("bytes where its counts need"), std::string::npos);
  std::vector<std::byte> flipped = bytes;
  flipped[100] ^= std::byte{1};
  EXPECT_NE(ErrorOf(flipped, 2).find("checksum"), std::string::npos);
  std::vector<std::byte> magic = bytes;
  magic[0] = std::byte{'X'};
  EXPECT_NE(ErrorOf(magic, 2).find("bad magic"), std::string::npos);
  EXPECT_NE(ErrorOf(bytes, 3).find("2 materials where its group has 3"), std::string::npos);
  EXPECT_NE(ErrorOf({}, 2).find("shorter than its header"), std::string::npos);
  // A well-formed file whose indices are out of range: written so, its checksum matches.
  baker::TriangleMesh bad = m;
  bad.triangles[1][2] = 9;
  EXPECT_NE(ErrorOf(scene::EncodeLowpoly(bad, 0), 2).find("names vertex 9 of 4"),
            std::string::npos);
  bad = m;
  bad.triangle_materials[1] = 5;
  EXPECT_NE(ErrorOf(scene::EncodeLowpoly(bad, 0), 2).find("names material 5 of 2"),
            std::string::npos);
  for (const std::string& e : {ErrorOf(truncated, 2), ErrorOf(flipped, 2)})
    EXPECT_EQ(e.rfind("x.lowpoly: ", 0), 0u) << e;
}

// A unit cube whose faces are n x n grids of quads sharing their vertices: flat, closed, and
// 12 n^2 triangles.
std::string GriddedBoxObj(int n) {
  std::map<std::tuple<int, int, int>, int> index;
  std::string vertices, faces;
  const auto vertex = [&](int i, int j, int k) {
    const auto [it, added] = index.try_emplace({i, j, k}, static_cast<int>(index.size()) + 1);
    if (added)
      vertices += "v " + std::to_string(-0.5 + double(i) / n) + " " +
                  std::to_string(-0.5 + double(j) / n) + " " +
                  std::to_string(-0.5 + double(k) / n) + "\n";
    return it->second;
  };
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side <= n; side += n)
      for (int u = 0; u < n; ++u)
        for (int v = 0; v < n; ++v) {
          int q[4];
          const int du[4] = {0, 1, 1, 0}, dv[4] = {0, 0, 1, 1};
          for (int c = 0; c < 4; ++c) {
            int p[3];
            p[axis] = side;
            p[(axis + 1) % 3] = u + du[c];
            p[(axis + 2) % 3] = v + dv[c];
            q[c] = vertex(p[0], p[1], p[2]);
          }
          // Outward: counter-clockwise seen from outside.
          if (side == n)
            faces += "f " + std::to_string(q[0]) + " " + std::to_string(q[1]) + " " +
                     std::to_string(q[2]) + " " + std::to_string(q[3]) + "\n";
          else
            faces += "f " + std::to_string(q[3]) + " " + std::to_string(q[2]) + " " +
                     std::to_string(q[1]) + " " + std::to_string(q[0]) + "\n";
        }
  return vertices + faces;
}

// One node of `obj` (subdiv 0) seen from (2, 1.5, 3) at 64 x 64, lambda 1, cached in dir/cache.
struct OneObject {
  TempDir dir;
  scene::Scene scene;
  scene::PrepareOptions options;
  explicit OneObject(const std::string& obj) {
    std::ofstream(dir.path() / "m.obj") << obj;
    std::ofstream(dir.path() / "s.json") << R"({"svolod_scene": 1,
      "camera": {"eye": [2, 1.5, 3], "target": [0, 0, 0], "fov": 30, "width": 64, "height": 64},
      "meshes": [{"name": "m", "path": "m.obj", "subdiv": 0}],
      "nodes": [{"name": "m", "mesh": "m"}]})";
    scene = scene::LoadScene(dir.path() / "s.json");
    options.camera = scene.camera->camera;
    options.width = options.height = 64;
    options.cache_dir = dir.path() / "cache";
    options.lod.lambda = 1;
    options.hybrid = true;
  }
  runtime::Image Render(const scene::PreparedScene& p, std::uint64_t seed = 0) const {
    runtime::RenderSettings settings;
    settings.seed = seed;
    settings.width = settings.height = 64;
    settings.spp = 4;
    const runtime::Sun sun{{0.4f, 0.8f, 0.5f}, {2, 2, 2}};
    return runtime::RenderImage(*p.render, options.camera,
                                runtime::Environment::Constant({0.5f, 0.6f, 0.8f}), sun, settings);
  }
};

TEST(HybridSelection, AFlatBoxRendersAsItsExactLowpolyCachedAndRemadeWhenCorrupt) {
  constexpr int kGrid = 24;
  OneObject box(GriddedBoxObj(kGrid));
  const scene::PreparedScene p = scene::PrepareScene(box.scene, box.options);
  ASSERT_EQ(p.groups.size(), 1u);
  const scene::GroupReport& g = p.groups[0];
  EXPECT_EQ(g.kind, GroupKind::kLowpoly);
  EXPECT_FALSE(g.kept_as_triangles);
  EXPECT_EQ(g.triangles_replaced, 12u * kGrid * kGrid);
  EXPECT_GE(g.lowpoly_triangles, 12u);
  EXPECT_LE(g.lowpoly_triangles, 48u);                 // flat faces collapse to their corners
  EXPECT_LE(g.lowpoly_error, 0.01 * g.voxel_extent);   // flat: nothing moved off the faces
  EXPECT_GT(g.file_bytes, g.lowpoly_triangles * 100);  // its SVO was baked, and is larger
  EXPECT_EQ(p.lowpoly_groups, 1u);
  EXPECT_EQ(p.triangles, g.lowpoly_triangles);
  EXPECT_EQ(p.triangles_replaced, g.triangles_replaced);

  // The same image as the triangles (lambda 0), which is not the background alone.
  scene::PrepareOptions truth = box.options;
  truth.lod.lambda = 0;
  const runtime::Image lod = box.Render(p);
  const scene::PreparedScene triangles = scene::PrepareScene(box.scene, truth);
  const runtime::Image reference = box.Render(triangles);
  const double floor = runtime::CompareImages(box.Render(triangles, 1), reference).rmse_srgb;
  scene::PrepareOptions paper0 = box.options;
  paper0.hybrid = false;
  const double svo_error =
      runtime::CompareImages(box.Render(scene::PrepareScene(box.scene, paper0)), reference)
          .rmse_srgb;
  const double lod_error = runtime::CompareImages(lod, reference).rmse_srgb;
  // Same random numbers: below the noise between two seeds of the triangles, and below the SVO.
  EXPECT_LT(lod_error, floor);
  EXPECT_LT(lod_error, svo_error);
  std::size_t object = 0;
  for (std::size_t i = 0; i < reference.rgb.size(); i += 3)
    object += std::abs(reference.rgb[i + 2] - 0.8f) > 0.02f;
  EXPECT_GT(object, reference.rgb.size() / 3 / 10);

  // Warm: both found in the cache, nothing merged or baked.
  const scene::PreparedScene warm = scene::PrepareScene(box.scene, box.options);
  EXPECT_TRUE(warm.groups[0].lowpoly_cache_hit);
  EXPECT_TRUE(warm.groups[0].cache_hit);
  EXPECT_EQ(warm.cache_misses, 0u);
  EXPECT_EQ(warm.groups[0].kind, GroupKind::kLowpoly);
  EXPECT_EQ(warm.triangles, p.triangles);

  // A corrupt low-poly is reported and made again, never rendered.
  {
    std::fstream f(g.lowpoly_file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(80);
    f.put('\x7f');
  }
  const scene::PreparedScene remade = scene::PrepareScene(box.scene, box.options);
  EXPECT_FALSE(remade.groups[0].lowpoly_cache_hit);
  EXPECT_EQ(remade.groups[0].kind, GroupKind::kLowpoly);
  bool warned = false;
  for (const std::string& w : remade.warnings)
    warned = warned || (w.find("checksum") != std::string::npos &&
                        w.find(g.lowpoly_file.string()) != std::string::npos);
  EXPECT_TRUE(warned);
  std::ifstream in(g.lowpoly_file, std::ios::binary);
  const std::vector<char> text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NO_THROW(scene::CheckLowpoly(std::as_bytes(std::span(text)), g.lowpoly_file));

  // `cache clean` lists the low-poly as an entry, and with --verify removes it when corrupt.
  {
    std::fstream f(g.lowpoly_file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(80);
    f.put('\x7e');
  }
  scene::CacheCleanOptions verify;
  verify.verify = true;
  const scene::CacheCleanReport cleaned = scene::CleanBakeCache(box.options.cache_dir, verify);
  EXPECT_EQ(cleaned.entries, 2u);  // the SVO and the low-poly
  EXPECT_EQ(cleaned.corrupt, 1u);
  EXPECT_FALSE(std::filesystem::exists(g.lowpoly_file));
  EXPECT_TRUE(std::filesystem::exists(g.file));

  // Without hybrid selection, the paper's: the SVO.
  scene::PrepareOptions paper = box.options;
  paper.hybrid = false;
  const scene::PreparedScene svo = scene::PrepareScene(box.scene, paper);
  EXPECT_EQ(svo.groups[0].kind, GroupKind::kSvo);
  EXPECT_EQ(svo.groups[0].svo_index, 0);
  EXPECT_EQ(svo.lowpoly_groups, 0u);

  // The group view hatches the low-poly (stripes a third as bright beside full ones on a flat
  // face) and not the SVO.
  const auto striped_pairs = [&](const scene::PreparedScene& prepared) {
    const runtime::Image v = runtime::RenderGroupView(*prepared.render, box.options.camera, 64, 64);
    std::size_t striped = 0, pairs = 0;
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x + 3 < 64; ++x) {
        const auto lum = [&](int px) {
          const float* c = &v.rgb[3 * (static_cast<std::size_t>(y) * 64 + px)];
          return c[0] + c[1] + c[2];
        };
        const float a = lum(x), b = lum(x + 3);
        if (a < 0.5f && b < 0.5f) continue;  // background (0.26) on both
        ++pairs;
        striped += std::min(a, b) < 0.4f * std::max(a, b);
      }
    return static_cast<double>(striped) / static_cast<double>(std::max<std::size_t>(pairs, 1));
  };
  const double lowpoly_stripes = striped_pairs(p), svo_stripes = striped_pairs(svo);
  EXPECT_GT(lowpoly_stripes, 0.3);
  EXPECT_GT(lowpoly_stripes, 3 * svo_stripes);
}

std::string ObjOf(const baker::TriangleMesh& m) {
  std::string text;
  for (const Vec3f& p : m.positions)
    text +=
        "v " + std::to_string(p.x) + " " + std::to_string(p.y) + " " + std::to_string(p.z) + "\n";
  for (const auto& t : m.triangles)
    text += "f " + std::to_string(t[0] + 1) + " " + std::to_string(t[1] + 1) + " " +
            std::to_string(t[2] + 1) + "\n";
  return text;
}

TEST(HybridSelection, ASmoothSphereWithinATinyBoundStaysAnSvo) {
  OneObject sphere(ObjOf(test_support::UvSphere(0.7f, 48, 96)));
  sphere.options.lowpoly_voxel_error = 1e-4;
  const scene::PreparedScene p = scene::PrepareScene(sphere.scene, sphere.options);
  ASSERT_EQ(p.groups.size(), 1u);
  EXPECT_EQ(p.groups[0].kind, GroupKind::kSvo);
  EXPECT_GT(p.groups[0].lowpoly_triangles * 100, p.groups[0].file_bytes);
}

// Cubes smaller than the error bound: meshoptimizer may collapse them to nothing at no error of
// its own, and the image would lose them. No low-poly.
TEST(HybridSelection, PartsThatWouldVanishGiveNoLowpoly) {
  baker::TriangleMesh parts;
  parts.materials.resize(1);
  for (int c = 0; c < 64; ++c) {
    const baker::TriangleMesh cube = test_support::UvSphere(0.01f, 4, 8);
    const auto base = static_cast<std::uint32_t>(parts.positions.size());
    for (const Vec3f& p : cube.positions)
      parts.positions.push_back(
          p + Vec3f{0.1f * static_cast<float>(c % 8), 0.1f * static_cast<float>(c / 8), 0});
    for (auto t : cube.triangles)
      parts.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  }
  float error = 0;
  EXPECT_TRUE(scene::SimplifyGroup(parts, 0.05, &error).triangles.empty());
  // Within a bound they do not fit under, they stay.
  EXPECT_FALSE(scene::SimplifyGroup(parts, 1e-5, &error).triangles.empty());
}

}  // namespace
