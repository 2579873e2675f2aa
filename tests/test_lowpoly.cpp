// The low-poly baseline: meshoptimizer simplification to a triangle count, each face keeping its
// material with the border between materials where it was, its OBJ/MTL read back by the
// importers, and `svolod lowpoly --bytes` landing on the memory render reports for it.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "support/cli.h"
#include "support/shapes.h"
#include "svolod/baker/import.h"
#include "svolod/baker/simplify.h"
#include "svolod/baker/write_obj.h"

namespace svolod::baker {
namespace {

using test_support::TempDir;

// A UV sphere whose upper half (z > 0) is material 1, "red".
TriangleMesh TwoMaterialSphere() {
  TriangleMesh mesh = test_support::UvSphere(1, 64, 128);
  // sin(pi) is 1.2e-16, not 0: snapped, the south pole's copies weld into one vertex instead of
  // leaving a tiny open border, which simplification would keep.
  for (Vec3f& p : mesh.positions)
    for (int a = 0; a < 3; ++a) p[a] = std::round(p[a] * 1e6f) / 1e6f;
  Material red;
  red.name = "red";
  red.params.base_color[0] = 0.9f, red.params.base_color[1] = 0.1f, red.params.base_color[2] = 0.1f;
  red.params.roughness = 0.25f;
  red.params.clearcoat = 0.5f;
  mesh.materials.at(0).name = "grey";
  mesh.materials.push_back(red);
  mesh.triangle_materials.resize(mesh.triangles.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    float z = 0;
    for (const std::uint32_t v : mesh.triangles[t]) z += mesh.positions[v][2];
    mesh.triangle_materials[t] = z > 0 ? 1 : 0;
  }
  return mesh;
}

void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

TEST(SimplifyMesh, ReachesTheTargetKeepsVerticesOnTheSurfaceAndEachFaceItsMaterial) {
  const TriangleMesh sphere = TwoMaterialSphere();
  SimplifyOptions o;
  o.target_triangles = sphere.triangles.size() / 20;
  SimplifyReport r;
  const TriangleMesh low = SimplifyMesh(sphere, o, &r);
  EXPECT_EQ(r.triangles_in, sphere.triangles.size());
  EXPECT_EQ(r.triangles_out, low.triangles.size());
  EXPECT_LE(low.triangles.size(), o.target_triangles * 105 / 100);
  EXPECT_GE(low.triangles.size(), o.target_triangles * 80 / 100);
  EXPECT_EQ(r.sloppy_materials, 0u);
  EXPECT_GT(r.relative_error, 0);
  EXPECT_LT(r.relative_error, 0.02f);
  // Kept vertices are original ones: on the unit sphere, with their normals.
  ASSERT_EQ(low.normals.size(), low.positions.size());
  for (std::size_t v = 0; v < low.positions.size(); ++v) {
    const Vec3f& p = low.positions[v];
    EXPECT_NEAR(std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]), 1.0f, 1e-5f);
    EXPECT_NEAR(low.normals[v][2], p[2], 1e-4f);
  }
  // Both materials are there, each on its own side of the locked border z = 0.
  ASSERT_EQ(low.triangle_materials.size(), low.triangles.size());
  std::set<std::uint32_t> used(low.triangle_materials.begin(), low.triangle_materials.end());
  EXPECT_EQ(used, (std::set<std::uint32_t>{0, 1}));
  for (std::size_t t = 0; t < low.triangles.size(); ++t)
    for (const std::uint32_t v : low.triangles[t]) {
      const float z = low.positions[v][2];
      if (low.triangle_materials[t] == 1)
        EXPECT_GE(z, -1e-5f);
      else
        EXPECT_LE(z, 1e-5f);
    }
  ASSERT_EQ(low.corner_uvs.size(), 3 * low.triangles.size());
  // A target above the mesh keeps it whole.
  o.target_triangles = 10 * sphere.triangles.size();
  EXPECT_EQ(SimplifyMesh(sphere, o).triangles.size(), sphere.triangles.size());
}

// Leaves: many small open pieces, each two sheets a hair apart of 4x4 quads, so that every piece
// is mostly border and locked borders stall simplification early. Every target from a fifth to four
// fifths of the mesh is still reached within a few percent, not left to sloppy simplification's
// grid, which jumps by whole leaves.
TEST(SimplifyMesh, PiecesOfAllBorderReachEveryTarget) {
  TriangleMesh leaves;
  constexpr int kPieces = 40, kQuads = 4;
  for (int piece = 0; piece < kPieces; ++piece) {
    const float a = 0.7f * static_cast<float>(piece), y = 0.05f * static_cast<float>(piece);
    const Vec3f origin{std::cos(a), y, std::sin(a)}, u{-std::sin(a), 0.2f, std::cos(a)},
        v{0.3f * std::cos(a), 0.1f, 0.3f * std::sin(a)};
    for (const float sheet : {0.001f, -0.001f}) {  // two faces a hair apart, as a leaf's
      const auto first = static_cast<std::uint32_t>(leaves.positions.size());
      for (int j = 0; j <= kQuads; ++j)
        for (int i = 0; i <= kQuads; ++i) {
          const float s = 0.1f * static_cast<float>(i), t = 0.1f * static_cast<float>(j);
          leaves.positions.push_back({origin[0] + s * u[0] + t * v[0],
                                      origin[1] + s * u[1] + t * v[1] + sheet,
                                      origin[2] + s * u[2] + t * v[2]});
        }
      for (int j = 0; j < kQuads; ++j)
        for (int i = 0; i < kQuads; ++i) {
          const auto c = first + static_cast<std::uint32_t>(j * (kQuads + 1) + i);
          const std::uint32_t row = kQuads + 1;
          leaves.triangles.push_back({c, c + 1, c + row + 1});
          leaves.triangles.push_back({c, c + row + 1, c + row});
        }
    }
  }
  leaves.materials.resize(1);
  leaves.triangle_materials.assign(leaves.triangles.size(), 0);
  const std::size_t n = leaves.triangles.size();
  for (std::size_t fifths = 1; fifths <= 4; ++fifths) {
    SimplifyOptions o;
    o.target_triangles = n * fifths / 5;
    const std::size_t got = SimplifyMesh(leaves, o).triangles.size();
    EXPECT_LE(got, o.target_triangles * 105 / 100) << fifths << " fifths";
    EXPECT_GE(got, o.target_triangles * 90 / 100) << fifths << " fifths";
  }
}

TEST(WriteObj, TheImportersReadBackTheTrianglesAndMaterials) {
  const TempDir dir;
  SimplifyOptions o;
  o.target_triangles = 500;
  const TriangleMesh low = SimplifyMesh(TwoMaterialSphere(), o);
  WriteText(dir.path() / "low.obj", ObjText(low, "low.mtl"));
  WriteText(dir.path() / "low.mtl", MtlText(low.materials));
  const PolyMesh back = ImportMesh(dir.path() / "low.obj");
  ASSERT_EQ(back.face_count(), low.triangles.size());
  ASSERT_EQ(back.positions.size(), low.positions.size());
  for (std::size_t v = 0; v < low.positions.size(); ++v)
    for (int a = 0; a < 3; ++a) EXPECT_FLOAT_EQ(back.positions[v][a], low.positions[v][a]);
  ASSERT_EQ(back.materials.size(), 2u);
  std::map<std::string, const Material*> by_name;
  for (const Material& m : back.materials) by_name[m.name] = &m;
  ASSERT_TRUE(by_name.count("red"));
  EXPECT_FLOAT_EQ(by_name["red"]->params.base_color[0], 0.9f);
  EXPECT_FLOAT_EQ(by_name["red"]->params.roughness, 0.25f);
  EXPECT_FLOAT_EQ(by_name["red"]->params.clearcoat, 0.5f);
  std::size_t red_faces = 0, red_before = 0;
  for (std::size_t f = 0; f < back.face_count(); ++f)
    red_faces += back.materials[back.face_materials[f]].name == "red";
  for (const std::uint32_t m : low.triangle_materials) red_before += m == 1;
  EXPECT_EQ(red_faces, red_before);
}

// `svolod lowpoly --bytes B` lands within a few percent under B, as `render --stats-json`
// counts it; bad arguments are refused with exit 2 and no output.
TEST(LowpolyCli, BytesTargetIsTheRenderersTriangleBytes) {
  const TempDir dir;
  const TriangleMesh sphere = TwoMaterialSphere();
  WriteText(dir.path() / "sphere.obj", ObjText(sphere, "sphere.mtl"));
  WriteText(dir.path() / "sphere.mtl", MtlText(sphere.materials));
  const std::string in = test_support::Quote(dir.path() / "sphere.obj");
  const std::string out = test_support::Quote(dir.path() / "low.obj");
  const auto run = test_support::RunCli(
      SVOLOD_BIN, "lowpoly " + in + " -o " + out + " --subdiv 0 --bytes 200000 --json", dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json j = nlohmann::json::parse(run.out);
  EXPECT_LE(j["triangle_bytes"].get<double>(), 200000);
  EXPECT_GE(j["triangle_bytes"].get<double>(), 0.9 * 200000);
  EXPECT_LT(j["triangles"].get<double>(), j["triangles_in"].get<double>());
  const auto render =
      test_support::RunCli(SVOLOD_BIN,
                           "render " + out + " -o " + test_support::Quote(dir.path() / "r.exr") +
                               " --subdiv 0 --width 16 --height 16 --spp 1 --stats-json " +
                               test_support::Quote(dir.path() / "r.json"),
                           dir);
  ASSERT_EQ(render.exit_code, 0) << render.err;
  std::ifstream stats(dir.path() / "r.json");
  EXPECT_EQ(nlohmann::json::parse(stats)["memory"]["triangle_bytes"], j["triangle_bytes"]);

  for (const std::string& bad :
       {std::string(" -o ") + out, " -o " + out + " --ratio 0.5 --triangles 10",
        " -o " + test_support::Quote(dir.path() / "low.ply") + " --ratio 0.5",
        " -o " + in + " --ratio 0.5", " -o " + out + " --ratio 0.5 --subdiv 9"}) {
    std::filesystem::remove(dir.path() / "low.obj");
    const auto refused = test_support::RunCli(SVOLOD_BIN, "lowpoly " + in + bad, dir);
    EXPECT_EQ(refused.exit_code, 2) << bad;
    EXPECT_FALSE(std::filesystem::exists(dir.path() / "low.obj")) << bad;
    EXPECT_EQ(std::count(refused.err.begin(), refused.err.end(), '\n'), 1) << refused.err;
  }
}

}  // namespace
}  // namespace svolod::baker
