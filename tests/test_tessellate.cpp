// Tessellation and displacement (baker/include/svolod/baker/tessellate.h) on procedural cages
// with known answers: triangle counts, planar and spherical limits, sharp creases, displaced
// heights and tilted normals, the errors and the non-manifold policy.
#include "svolod/baker/tessellate.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <oneapi/tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <string>

#include "svolod/baker/error.h"
#include "svolod/baker/texture_cache.h"

namespace svolod::baker {
namespace {

namespace fs = std::filesystem;

// A unit cube centred on the origin, 6 quads wound counter-clockwise seen from outside.
PolyMesh Cube() {
  PolyMesh m;
  m.source = "cube.obj";
  m.positions = {{-0.5f, -0.5f, -0.5f}, {0.5f, -0.5f, -0.5f}, {0.5f, 0.5f, -0.5f},
                 {-0.5f, 0.5f, -0.5f},  {-0.5f, -0.5f, 0.5f}, {0.5f, -0.5f, 0.5f},
                 {0.5f, 0.5f, 0.5f},    {-0.5f, 0.5f, 0.5f}};
  m.face_sizes = {4, 4, 4, 4, 4, 4};
  m.face_vertices = {0, 3, 2, 1, 4, 5, 6, 7, 0, 1, 5, 4, 2, 3, 7, 6, 0, 4, 7, 3, 1, 2, 6, 5};
  m.materials = {Material{}};
  return m;
}

// The cube with every face carrying its own copy of the unit UV square (seams on every edge).
PolyMesh CubeWithUvs() {
  PolyMesh m = Cube();
  m.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (int f = 0; f < 6; ++f)
    for (std::uint32_t c = 0; c < 4; ++c) m.face_uvs.push_back(c);
  return m;
}

// The cube with all 12 edges infinitely sharp (sharpness 10, Sdc::Crease::SHARPNESS_INFINITE).
PolyMesh CreasedCube() {
  PolyMesh m = Cube();
  m.source = "creased_cube.obj";
  for (std::size_t f = 0; f < 6; ++f)
    for (std::size_t i = 0; i < 4; ++i) {
      const std::uint32_t a = m.face_vertices[4 * f + i], b = m.face_vertices[4 * f + (i + 1) % 4];
      if (a < b) m.creases.push_back({a, b, 10.0f});  // each edge once
    }
  EXPECT_EQ(m.creases.size(), 12u);
  return m;
}

// n x n quads over [0, 1]^2 at z = 0, facing +z, with UVs equal to (x, y).
PolyMesh Grid(int n) {
  PolyMesh m;
  m.source = "grid.obj";
  const auto index = [n](int i, int j) { return static_cast<std::uint32_t>(j * (n + 1) + i); };
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const float x = static_cast<float>(i) / static_cast<float>(n);
      const float y = static_cast<float>(j) / static_cast<float>(n);
      m.positions.push_back({x, y, 0});
      m.uvs.push_back({x, y});
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.face_sizes.push_back(4);
      for (std::uint32_t v : {index(i, j), index(i + 1, j), index(i + 1, j + 1), index(i, j + 1)})
        m.face_vertices.push_back(v);
    }
  m.face_uvs = m.face_vertices;
  m.materials = {Material{}};
  return m;
}

PolyMesh Tetrahedron() {
  PolyMesh m;
  m.source = "tetra.obj";
  m.positions = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
  m.face_sizes = {3, 3, 3, 3};
  m.face_vertices = {0, 1, 2, 0, 3, 1, 0, 2, 3, 1, 3, 2};
  m.materials = {Material{}};
  return m;
}

// Three quads sharing the edge (0, 1).
PolyMesh ThreeQuadsOnOneEdge() {
  PolyMesh m;
  m.source = "fin.obj";
  m.positions = {{0, 0, 0},  {1, 0, 0},  {1, 1, 0}, {0, 1, 0},
                 {1, -1, 0}, {0, -1, 0}, {1, 0, 1}, {0, 0, 1}};
  m.face_sizes = {4, 4, 4};
  m.face_vertices = {0, 1, 2, 3, 1, 0, 5, 4, 0, 1, 6, 7};
  m.materials = {Material{}};
  return m;
}

TriangleMesh Tess(const PolyMesh& cage, int level, TessellateReport* report = nullptr,
                  TextureCache* textures = nullptr) {
  TessellateOptions options;
  options.level = level;
  return Tessellate(cage, options, textures, report);
}

void ExpectUnitNormals(const TriangleMesh& mesh) {
  ASSERT_EQ(mesh.normals.size(), mesh.positions.size());
  for (const Vec3f& n : mesh.normals) EXPECT_NEAR(Length(n), 1.0f, 1e-4f);
}

// A single-channel float image in a fresh temporary directory.
class TempTextures : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("svolod_test_tessellate_" +
            std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string WriteImage(const std::string& name, int w, int h,
                         const std::function<float(int, int)>& value) {
    const std::string path = (dir_ / name).string();
    std::vector<float> pixels(static_cast<std::size_t>(w * h));
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) pixels[static_cast<std::size_t>(y * w + x)] = value(x, y);
    auto out = OIIO::ImageOutput::create(path);
    EXPECT_TRUE(out);
    if (!out) return path;
    const OIIO::ImageSpec spec(w, h, 1, OIIO::TypeDesc::FLOAT);
    EXPECT_TRUE(out->open(path, spec));
    EXPECT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, pixels.data()));
    EXPECT_TRUE(out->close());
    return path;
  }

  fs::path dir_;
};

// --- validation -------------------------------------------------------------------------------

void ExpectInputError(const PolyMesh& cage, const std::string& what_contains) {
  try {
    ValidateCage(cage);
    ADD_FAILURE() << "no InputError for " << what_contains;
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(cage.source + ": ", 0), 0u) << what;
    EXPECT_NE(what.find(what_contains), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST(ValidateCage, AcceptsGoodCages) {
  EXPECT_NO_THROW(ValidateCage(Cube()));
  EXPECT_NO_THROW(ValidateCage(CubeWithUvs()));
  EXPECT_NO_THROW(ValidateCage(CreasedCube()));
  EXPECT_NO_THROW(ValidateCage(Grid(3)));
  EXPECT_NO_THROW(ValidateCage(Tetrahedron()));
}

TEST(ValidateCage, RejectsBadCages) {
  PolyMesh m = Cube();
  m.face_vertices[5] = 8;
  ExpectInputError(m, "out of range");

  m = Cube();
  m.face_sizes.clear();
  m.face_vertices.clear();
  ExpectInputError(m, "no faces");

  m = Cube();
  m.face_sizes = {4, 4, 4, 4, 4, 2, 2};
  ExpectInputError(m, "vertices (at least 3");

  m = Cube();
  m.face_vertices.pop_back();
  ExpectInputError(m, "corners");

  m = CubeWithUvs();
  m.face_uvs.pop_back();
  ExpectInputError(m, "UV indices");

  m = CubeWithUvs();
  m.face_uvs[3] = 4;
  ExpectInputError(m, "UV index 4");

  m = Cube();
  m.face_materials = {0, 0, 0, 0, 0, 1};
  ExpectInputError(m, "material 1");

  m = Cube();
  m.face_materials = {0, 0};
  ExpectInputError(m, "face materials");

  m = Cube();
  m.materials.clear();
  ExpectInputError(m, "no materials");

  m = CreasedCube();
  m.creases[3].v1 = 99;
  ExpectInputError(m, "crease 3");

  m = Cube();
  m.corners = {{8, 2.0f}};
  ExpectInputError(m, "corner 0");

  m = Cube();
  m.positions[2][1] = std::nanf("");
  ExpectInputError(m, "non-finite");
}

TEST(Tessellate, OutOfRangeIndexThrowsBeforeOpenSubdiv) {
  PolyMesh m = Cube();
  m.source = "broken.obj";
  m.face_vertices[0] = 1000000;
  try {
    Tess(m, 2);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("broken.obj: ", 0), 0u) << e.what();
  }
  EXPECT_THROW(CountNonManifold(m), InputError);
  EXPECT_THROW(ChooseSubdivLevel(m, 0.1f, 6), InputError);
}

// --- level choice -----------------------------------------------------------------------------

TEST(ChooseSubdivLevel, HalvesTheMedianEdgeDownToTheTarget) {
  const PolyMesh cube = Cube();  // every edge 1
  EXPECT_EQ(ChooseSubdivLevel(cube, 1.0f / 16, 6), 4);
  EXPECT_EQ(ChooseSubdivLevel(cube, 1.0f / 16, 3), 3);  // never above max_level
  EXPECT_EQ(ChooseSubdivLevel(cube, 1.0f / 16, 0), 0);
  EXPECT_EQ(ChooseSubdivLevel(cube, 0.99f / 16, 6), 4);  // 1/32 would be finer than the target
  EXPECT_EQ(ChooseSubdivLevel(cube, 1.01f / 16, 6), 3);  // never finer than the target
  EXPECT_EQ(ChooseSubdivLevel(cube, 2.0f, 6), 0);
  EXPECT_EQ(ChooseSubdivLevel(cube, 1e-9f, 6), 6);
  EXPECT_THROW(ChooseSubdivLevel(cube, 0.0f, 6), InputError);
  EXPECT_THROW(ChooseSubdivLevel(cube, -1.0f, 6), InputError);
}

TEST(ChooseSubdivLevel, MedianIgnoresAFewLongEdges) {
  // 4 x 4 grid of edge 1/4 plus one far-away long quad: the median stays 1/4.
  PolyMesh m = Grid(4);
  const auto base = static_cast<std::uint32_t>(m.positions.size());
  m.positions.insert(m.positions.end(), {{10, 0, 0}, {20, 0, 0}, {20, 10, 0}, {10, 10, 0}});
  m.face_sizes.push_back(4);
  m.face_vertices.insert(m.face_vertices.end(), {base, base + 1, base + 2, base + 3});
  m.face_uvs.clear();
  EXPECT_EQ(ChooseSubdivLevel(m, 1.0f / 64, 6), 4);
}

TEST(Tessellate, AutomaticLevelUsesTheTarget) {
  TessellateOptions options;
  options.target_edge_length = 1.0f / 4;
  TessellateReport report;
  const TriangleMesh mesh = Tessellate(Cube(), options, nullptr, &report);
  EXPECT_EQ(report.level, 2);
  EXPECT_EQ(mesh.triangles.size(), 2u * 16 * 6);
  options.target_edge_length = 0;  // automatic level without a target
  EXPECT_THROW(Tessellate(Cube(), options, nullptr, nullptr), InputError);
}

// --- Catmull-Clark and Loop -------------------------------------------------------------------

TEST(Tessellate, TriangleCounts) {
  for (int level = 0; level <= 4; ++level) {
    TessellateReport report;
    const TriangleMesh cube = Tess(Cube(), level, &report);
    EXPECT_EQ(cube.triangles.size(), 2u * (1u << (2 * level)) * 6) << level;
    EXPECT_EQ(report.triangles, cube.triangles.size());
    EXPECT_EQ(report.level, level);
    EXPECT_STREQ(report.scheme, level == 0 ? "none" : "catmull-clark");
    EXPECT_FALSE(report.untessellated);
    EXPECT_TRUE(report.warning.empty()) << report.warning;
    // A closed quad mesh: V - E + F = 2 with E = 2F (quads), so V = F + 2 quads.
    EXPECT_EQ(cube.positions.size(), cube.triangles.size() / 2 + 2);

    const TriangleMesh tet = Tess(Tetrahedron(), level, &report);
    EXPECT_EQ(tet.triangles.size(), (1u << (2 * level)) * 4) << level;
    EXPECT_STREQ(report.scheme, level == 0 ? "none" : "loop");
  }
}

// Level 0 is the triangles as given (--subdiv 0), never the limit surface: the cage's own
// positions, fanned, with area-weighted normals, and no refiner built.
TEST(Tessellate, LevelZeroIsTheCageAsGiven) {
  const PolyMesh cage = Cube();
  TessellateReport report;
  const TriangleMesh mesh = Tess(cage, 0, &report);
  ASSERT_EQ(mesh.triangles.size(), 12u);
  EXPECT_EQ(mesh.positions, cage.positions);
  EXPECT_STREQ(report.scheme, "none");
  EXPECT_EQ(report.level, 0);
  ExpectUnitNormals(mesh);
  // First quad (0, 3, 2, 1) splits along its first diagonal, winding kept.
  EXPECT_EQ(mesh.triangles[0], (std::array<std::uint32_t, 3>{0, 3, 2}));
  EXPECT_EQ(mesh.triangles[1], (std::array<std::uint32_t, 3>{0, 2, 1}));
  // Each normal is the normalized sum of its triangles' cross products.
  std::vector<Vec3f> sum(mesh.positions.size(), Vec3f{0, 0, 0});
  for (const auto& t : mesh.triangles) {
    const Vec3f &a = mesh.positions[t[0]], &b = mesh.positions[t[1]], &c = mesh.positions[t[2]];
    const Vec3f n = Cross(b - a, c - a);
    for (std::uint32_t v : t)
      for (int k = 0; k < 3; ++k) sum[v][k] += n[k];
  }
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    const float len = Length(sum[v]);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(mesh.normals[v][k], sum[v][k] / len, 1e-6f);
    EXPECT_GT(Dot(mesh.normals[v], mesh.positions[v]), 0.5f * Length(mesh.positions[v]));
  }
  // A face too large to subdivide is no obstacle at level 0: nothing is subdivided.
  PolyMesh disc;
  disc.source = "disc";
  for (int i = 0; i < 1000; ++i) {
    const float angle = 0.00628f * static_cast<float>(i);
    disc.positions.push_back({std::cos(angle), std::sin(angle), 0});
  }
  disc.face_sizes = {1000};
  for (std::uint32_t i = 0; i < 1000; ++i) disc.face_vertices.push_back(i);
  disc.materials.resize(1);
  EXPECT_EQ(Tess(disc, 0, &report).triangles.size(), 998u);
  EXPECT_TRUE(report.warning.empty()) << report.warning;
  EXPECT_THROW(Tess(disc, 1, &report), InputError);
}

// The median of the unique edges (each shared edge once): the unit cube's twelve are all 1, and
// a diagonal per face (the cube fanned into triangles) adds six of sqrt(2), which the lower
// median of eighteen does not reach. Indices and sizes are checked, not trusted.
TEST(Tessellate, MedianEdgeLengthOfTheUniqueEdges) {
  EXPECT_DOUBLE_EQ(MedianEdgeLength(Cube()), 1.0);
  PolyMesh fanned = Cube();
  fanned.face_sizes.clear();
  fanned.face_vertices.clear();
  const PolyMesh cube = Cube();
  for (std::size_t f = 0, start = 0; f < cube.face_sizes.size(); start += cube.face_sizes[f++])
    for (std::uint32_t k = 1; k + 1 < cube.face_sizes[f]; ++k) {
      fanned.face_sizes.push_back(3);
      for (const std::uint32_t c : {0u, k, k + 1})
        fanned.face_vertices.push_back(cube.face_vertices[start + c]);
    }
  EXPECT_DOUBLE_EQ(MedianEdgeLength(fanned), 1.0);
  PolyMesh bad = Cube();
  bad.face_vertices[0] = 99;
  EXPECT_THROW(MedianEdgeLength(bad), InputError);
  bad = Cube();
  bad.face_sizes.push_back(3);
  EXPECT_THROW(MedianEdgeLength(bad), InputError);
}

TEST(Tessellate, SmoothCubeLimitIsInsideAndRoughlySpherical) {
  const TriangleMesh mesh = Tess(Cube(), 4);
  ExpectUnitNormals(mesh);
  float rmin = 1e9f, rmax = 0;
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    const Vec3f& p = mesh.positions[v];
    for (float c : {p.x, p.y, p.z}) EXPECT_LT(std::fabs(c), 0.5f - 1e-3f);
    rmin = std::min(rmin, Length(p));
    rmax = std::max(rmax, Length(p));
    EXPECT_GT(Dot(mesh.normals[v], p), 0.9f * Length(p));  // outward, near radial
  }
  EXPECT_GT(rmin, 0.3f);
  EXPECT_LT(rmax / rmin, 1.2f);
  // Every triangle faces outward (counter-clockwise seen from outside, as the cage).
  for (const auto& t : mesh.triangles) {
    const Vec3f &a = mesh.positions[t[0]], &b = mesh.positions[t[1]], &c = mesh.positions[t[2]];
    const Vec3f n = Cross(b - a, c - a);
    EXPECT_GT(Dot(n, a), 0);
  }
}

TEST(Tessellate, InfinitelySharpCubeKeepsItsFaces) {
  const TriangleMesh mesh = Tess(CreasedCube(), 3);
  ExpectUnitNormals(mesh);
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    const Vec3f& p = mesh.positions[v];
    float largest = 0;
    int axis = 0;
    for (int k = 0; k < 3; ++k) {
      EXPECT_LE(std::fabs(p[k]), 0.5f + 1e-5f);
      if (std::fabs(p[k]) > largest) largest = std::fabs(p[k]), axis = k;
    }
    EXPECT_NEAR(largest, 0.5f, 1e-5f);  // on the box's surface
    // Away from the edges n_shade is the face's normal.
    if (std::fabs(p[(axis + 1) % 3]) < 0.45f && std::fabs(p[(axis + 2) % 3]) < 0.45f) {
      EXPECT_NEAR(mesh.normals[v][axis], p[axis] > 0 ? 1.0f : -1.0f, 1e-4f);
    }
  }
  // The six face centres are vertices of the limit mesh, on their faces.
  for (int axis = 0; axis < 3; ++axis)
    for (float side : {-0.5f, 0.5f}) {
      Vec3f centre{0, 0, 0};
      centre[axis] = side;
      float best = 1e9f;
      for (const Vec3f& p : mesh.positions) best = std::min(best, Length(p - centre));
      EXPECT_LT(best, 1e-5f);
    }
}

TEST(Tessellate, LoopTetrahedronStaysInside) {
  const TriangleMesh mesh = Tess(Tetrahedron(), 3);
  ExpectUnitNormals(mesh);
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    const Vec3f& p = mesh.positions[v];
    for (float c : {p.x, p.y, p.z}) EXPECT_LT(std::fabs(c), 1.0f);
    EXPECT_GT(Dot(mesh.normals[v], mesh.positions[v]), 0);
  }
}

TEST(Tessellate, FlatGridStaysPlanarWithAffineUvs) {
  TessellateReport report;
  const TriangleMesh mesh = Tess(Grid(3), 3, &report);
  EXPECT_EQ(mesh.triangles.size(), 2u * 64 * 9);
  ExpectUnitNormals(mesh);
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    EXPECT_EQ(mesh.positions[v][2], 0.0f);
    EXPECT_NEAR(mesh.normals[v][0], 0.0f, 1e-6f);
    EXPECT_NEAR(mesh.normals[v][1], 0.0f, 1e-6f);
    EXPECT_NEAR(mesh.normals[v][2], 1.0f, 1e-6f);
    // Within rounding of the boundary (Bfr evaluates patches in float).
    EXPECT_GE(mesh.positions[v][0], -1e-6f);
    EXPECT_LE(mesh.positions[v][0], 1.0f + 1e-6f);
  }
  ASSERT_EQ(mesh.corner_uvs.size(), 3 * mesh.triangles.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (std::size_t c = 0; c < 3; ++c) {
      const Vec3f& p = mesh.positions[mesh.triangles[t][c]];
      const Vec2f& uv = mesh.corner_uvs[3 * t + c];
      EXPECT_NEAR(uv[0], p[0], 1e-5f);
      EXPECT_NEAR(uv[1], p[1], 1e-5f);
    }
}

TEST(Tessellate, TrianglesKeepTheirBaseFaceMaterial) {
  PolyMesh m = Grid(2);
  m.materials.push_back(Material{});
  m.materials[1].name = "second";
  m.face_materials = {0, 1, 1, 0};
  const TriangleMesh mesh = Tess(m, 2);
  ASSERT_EQ(mesh.triangle_materials.size(), mesh.triangles.size());
  ASSERT_EQ(mesh.materials.size(), 2u);
  EXPECT_EQ(mesh.materials[1].name, "second");
  EXPECT_EQ(std::count(mesh.triangle_materials.begin(), mesh.triangle_materials.end(), 1u), 64);
  // Material 1 covers the faces with x in [0.5, 1], y < 0.5 and x < 0.5, y > 0.5.
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    Vec3f c{0, 0, 0};
    for (std::uint32_t v : mesh.triangles[t])
      for (int k = 0; k < 3; ++k) c[k] += mesh.positions[v][k] / 3;
    const std::uint32_t expected = (c[0] > 0.5f) != (c[1] > 0.5f) ? 1u : 0u;
    EXPECT_EQ(mesh.triangle_materials[t], expected);
  }
}

TEST(Tessellate, CreaseOnANonEdgeIsIgnoredWithAWarning) {
  PolyMesh m = Cube();
  m.creases = {{0, 6, 10.0f}};  // a space diagonal
  TessellateReport report;
  EXPECT_EQ(Tess(m, 1, &report).triangles.size(), 48u);
  EXPECT_NE(report.warning.find("crease"), std::string::npos) << report.warning;
}

TEST(Tessellate, UnusedVerticesAreDropped) {
  PolyMesh m = Cube();
  m.positions.push_back({100, 100, 100});
  for (int level : {0, 2}) {
    const TriangleMesh mesh = Tess(m, level);
    for (const Vec3f& p : mesh.positions) EXPECT_LT(Length(p), 1.0f);
    for (const auto& t : mesh.triangles)
      for (std::uint32_t v : t) EXPECT_LT(v, mesh.positions.size());
  }
}

// --- non-manifold cages -----------------------------------------------------------------------

TEST(Tessellate, NonManifoldCageIsAnErrorUnlessAllowed) {
  const PolyMesh fin = ThreeQuadsOnOneEdge();
  const NonManifoldCount count = CountNonManifold(fin);
  EXPECT_EQ(count.edges, 1u);
  EXPECT_GE(count.vertices, 2u);
  EXPECT_FALSE(CountNonManifold(Cube()).any());
  EXPECT_FALSE(CountNonManifold(Grid(2)).any());

  try {
    Tess(fin, 2);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("fin.obj: ", 0), 0u) << what;
    EXPECT_NE(what.find("1 non-manifold edge"), std::string::npos) << what;
  }

  TessellateOptions options;
  options.level = 3;
  options.allow_nonmanifold = true;
  TessellateReport report;
  const TriangleMesh mesh = Tessellate(fin, options, nullptr, &report);
  EXPECT_TRUE(report.untessellated);
  EXPECT_FALSE(report.warning.empty());
  EXPECT_STREQ(report.scheme, "none");
  EXPECT_EQ(report.level, 0);
  EXPECT_EQ(mesh.triangles.size(), 6u);
  EXPECT_EQ(mesh.positions, fin.positions);
  ExpectUnitNormals(mesh);
}

TEST(Tessellate, BowtieVertexIsNonManifold) {
  // Two triangles meeting only at vertex 0.
  PolyMesh m;
  m.source = "bowtie.obj";
  m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}};
  m.face_sizes = {3, 3};
  m.face_vertices = {0, 1, 2, 0, 3, 4};
  m.materials = {Material{}};
  const NonManifoldCount count = CountNonManifold(m);
  EXPECT_EQ(count.edges, 0u);
  EXPECT_EQ(count.vertices, 1u);
  EXPECT_THROW(Tess(m, 1), InputError);
}

// --- displacement -----------------------------------------------------------------------------

using Displace = TempTextures;

TEST_F(Displace, ConstantHeightLiftsTheGridUniformly) {
  const std::string path = WriteImage("grey.exr", 8, 8, [](int, int) { return 0.5f; });
  PolyMesh m = Grid(4);
  m.materials[0].textures.displacement = path;
  m.materials[0].displacement = {2.0f, 0.1f};
  TextureCache textures;
  TessellateReport report;
  const TriangleMesh mesh = Tess(m, 2, &report, &textures);
  EXPECT_TRUE(report.warning.empty()) << report.warning;
  ExpectUnitNormals(mesh);
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    EXPECT_NEAR(mesh.positions[v][2], 2 * 0.5f + 0.1f, 1e-4f);
    EXPECT_NEAR(mesh.normals[v][2], 1.0f, 1e-4f);
  }
}

TEST_F(Displace, RampTiltsTheNormalsAgainstTheSlope) {
  // Height rises with u: the displaced grid slopes up along +x, so n_shade leans to -x.
  const int w = 64;
  const std::string path = WriteImage("ramp.exr", w, w, [w](int x, int) {
    return (static_cast<float>(x) + 0.5f) / static_cast<float>(w);
  });
  PolyMesh m = Grid(8);
  m.materials[0].textures.displacement = path;
  m.materials[0].displacement = {1.0f, 0.0f};
  TextureCache textures;
  const TriangleMesh mesh = Tess(m, 2, nullptr, &textures);
  ExpectUnitNormals(mesh);
  int checked = 0;
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    const Vec3f& p = mesh.positions[v];
    if (p[0] < 0.2f || p[0] > 0.8f) continue;  // away from the periodic wrap
    EXPECT_NEAR(p[2], p[0], 0.02f);
    EXPECT_NEAR(mesh.normals[v][0], -std::sqrt(0.5f), 0.05f);
    EXPECT_NEAR(mesh.normals[v][1], 0.0f, 0.05f);
    EXPECT_NEAR(mesh.normals[v][2], std::sqrt(0.5f), 0.05f);
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

TEST_F(Displace, OnlyDisplacedMaterialsMove) {
  const std::string path = WriteImage("grey.exr", 8, 8, [](int, int) { return 1.0f; });
  PolyMesh m = Grid(2);
  m.materials.push_back(Material{});
  m.materials[1].textures.displacement = path;
  m.materials[1].displacement = {0.25f, 0.0f};
  m.face_materials = {0, 0, 1, 1};  // the faces with y > 0.5 move
  TextureCache textures;
  const TriangleMesh mesh = Tess(m, 2, nullptr, &textures);
  for (const Vec3f& p : mesh.positions) {
    if (p[1] < 0.49f) {
      EXPECT_EQ(p[2], 0.0f);
    }
    if (p[1] > 0.51f) {
      EXPECT_NEAR(p[2], 0.25f, 1e-5f);
    }
  }
}

TEST_F(Displace, NeedsUvsAndWarnsWithoutACache) {
  const std::string path = WriteImage("grey.exr", 8, 8, [](int, int) { return 0.5f; });
  PolyMesh m = Cube();
  m.materials[0].textures.displacement = path;
  TextureCache textures;
  EXPECT_THROW(Tess(m, 1, nullptr, &textures), InputError);
  TessellateReport report;
  const TriangleMesh mesh = Tess(m, 1, &report, nullptr);
  EXPECT_NE(report.warning.find("displacement"), std::string::npos);
  EXPECT_EQ(mesh.triangles.size(), 48u);

  PolyMesh missing = Grid(2);
  missing.materials[0].textures.displacement = (dir_ / "missing.exr").string();
  EXPECT_THROW(Tess(missing, 1, nullptr, &textures), InputError);
}

TEST_F(Displace, DeterministicWhateverTheThreadCount) {
  const int w = 32;
  const std::string path = WriteImage("noise.exr", w, w, [](int x, int y) {
    return static_cast<float>((x * 7 + y * 13) % 17) / 17.0f;
  });
  PolyMesh m = CubeWithUvs();
  m.materials[0].textures.displacement = path;
  m.materials[0].displacement = {0.05f, -0.01f};
  m.creases = {{0, 1, 2.5f}, {1, 2, 10.0f}};
  m.corners = {{6, 3.0f}};
  const auto run = [&](int threads) {
    oneapi::tbb::global_control limit(oneapi::tbb::global_control::max_allowed_parallelism,
                                      static_cast<std::size_t>(threads));
    TextureCache textures;
    return Tess(m, 3, nullptr, &textures);
  };
  const TriangleMesh a = run(1), b = run(4), c = run(4);
  for (const TriangleMesh* other : {&b, &c}) {
    EXPECT_EQ(a.positions, other->positions);
    EXPECT_EQ(a.normals, other->normals);
    EXPECT_EQ(a.triangles, other->triangles);
    EXPECT_EQ(a.corner_uvs, other->corner_uvs);
    EXPECT_EQ(a.triangle_materials, other->triangle_materials);
  }
  EXPECT_EQ(a.corner_uvs.size(), 3 * a.triangles.size());
}

}  // namespace
}  // namespace svolod::baker
