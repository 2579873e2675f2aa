// The importers (baker/src/import/) against known answers: counts from ../shared/data/MANIFEST.tsv,
// tags and materials read off the files by hand, and bad input that must fail as one clean line.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <string>

#include "svolod/baker/error.h"
#include "svolod/baker/import.h"

namespace svolod::baker {
namespace {

namespace fs = std::filesystem;

fs::path Data(const std::string& relative) {
  return fs::path(SVOLOD_SHARED_DATA) / relative;
}

#define REQUIRE_DATA(relative)                                                 \
  do {                                                                         \
    if (!fs::exists(Data(relative))) GTEST_SKIP() << "missing " << (relative); \
  } while (0)

// A fresh directory per test for files the test writes.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() /
            ("svolod_test_import_" + std::string(info->test_suite_name()) + "_" + info->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  fs::path Write(const std::string& name, const std::string& text) const {
    std::ofstream(path_ / name, std::ios::binary) << text;
    return path_ / name;
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

std::map<std::uint32_t, std::size_t> FaceSizeHistogram(const PolyMesh& mesh) {
  std::map<std::uint32_t, std::size_t> histogram;
  for (std::uint32_t n : mesh.face_sizes) ++histogram[n];
  return histogram;
}

// The error contract: an InputError whose message is one line starting with the path.
void ExpectInputError(const fs::path& path, const std::function<void()>& action,
                      const std::string& containing = "") {
  try {
    action();
    ADD_FAILURE() << "no InputError for " << path;
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind(path.string() + ": ", 0), 0u) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    if (!containing.empty()) {
      EXPECT_NE(message.find(containing), std::string::npos) << message;
    }
  }
}

void ExpectMeshError(const fs::path& path, const std::string& containing = "") {
  ExpectInputError(
      path, [&] { ImportMesh(path); }, containing);
}

// --- OpenMesh formats --------------------------------------------------------------------------

TEST(ImportOpenMesh, BunnyPly) {
  REQUIRE_DATA("scanned/bunny/bun_zipper.ply");
  const PolyMesh mesh = ImportMesh(Data("scanned/bunny/bun_zipper.ply"));
  EXPECT_EQ(mesh.positions.size(), 35947u);
  EXPECT_EQ(mesh.face_count(), 69451u);
  EXPECT_TRUE(mesh.all_triangles());
  EXPECT_TRUE(mesh.uvs.empty());
  EXPECT_TRUE(mesh.face_uvs.empty());
  ASSERT_EQ(mesh.materials.size(), 1u);
  EXPECT_EQ(mesh.source, Data("scanned/bunny/bun_zipper.ply").string());
}

TEST(ImportOpenMesh, ArmadilloObj) {
  REQUIRE_DATA("scanned/armadillo/armadillo.obj");
  const PolyMesh mesh = ImportMesh(Data("scanned/armadillo/armadillo.obj"));
  EXPECT_EQ(mesh.positions.size(), 43243u);
  EXPECT_EQ(mesh.face_count(), 86482u);
  EXPECT_TRUE(mesh.all_triangles());
  EXPECT_TRUE(mesh.creases.empty());
}

TEST(ImportOpenMesh, BigguyKeepsItsQuadsAndUvs) {
  REQUIRE_DATA("subd/bigguy/bigguy.obj");
  const PolyMesh mesh = ImportMesh(Data("subd/bigguy/bigguy.obj"));
  EXPECT_EQ(mesh.positions.size(), 1452u);
  EXPECT_EQ(FaceSizeHistogram(mesh), (std::map<std::uint32_t, std::size_t>{{4, 1450}}));
  EXPECT_EQ(mesh.face_vertices.size(), 4u * 1450);
  EXPECT_EQ(mesh.face_uvs.size(), 4u * 1450);
  EXPECT_FALSE(mesh.uvs.empty());
}

TEST(ImportOpenMesh, NonQuadsKeepTheirSizes) {
  REQUIRE_DATA("subd/opensubdiv/catmark_nonquads.obj");
  const PolyMesh mesh = ImportMesh(Data("subd/opensubdiv/catmark_nonquads.obj"));
  EXPECT_EQ(mesh.positions.size(), 33u);
  EXPECT_EQ(FaceSizeHistogram(mesh),
            (std::map<std::uint32_t, std::size_t>{{3, 7}, {4, 7}, {5, 1}, {6, 2}}));
  // The first face is "f 1/1 2/2 3/3" with vt 0.05 0.55, 0.45 0.55, 0.25 0.95: corners keep the
  // file's order and UVs keep OBJ's convention.
  ASSERT_EQ(mesh.face_sizes[0], 3u);
  EXPECT_EQ(mesh.face_vertices[0], 0u);
  EXPECT_EQ(mesh.face_vertices[1], 1u);
  EXPECT_EQ(mesh.face_vertices[2], 2u);
  ASSERT_FALSE(mesh.face_uvs.empty());
  EXPECT_FLOAT_EQ(mesh.uvs[mesh.face_uvs[2]][0], 0.25f);
  EXPECT_FLOAT_EQ(mesh.uvs[mesh.face_uvs[2]][1], 0.95f);
}

TEST(ImportOpenMesh, JerryOgreControlMeshHasSevenGons) {
  REQUIRE_DATA("subd/jerry_ogre/controlmesh.obj");
  const PolyMesh mesh = ImportMesh(Data("subd/jerry_ogre/controlmesh.obj"));
  EXPECT_EQ(mesh.positions.size(), 1329u);
  EXPECT_EQ(FaceSizeHistogram(mesh),
            (std::map<std::uint32_t, std::size_t>{{3, 92}, {4, 1114}, {5, 76}, {6, 24}, {7, 2}}));
  EXPECT_EQ(mesh.face_uvs.size(), mesh.face_vertices.size());
}

TEST(ImportOpenMesh, CubeCreasesAreZeroBasedWithSharpness) {
  REQUIRE_DATA("subd/opensubdiv/catmark_cube_creases1.obj");
  const PolyMesh mesh = ImportMesh(Data("subd/opensubdiv/catmark_cube_creases1.obj"));
  EXPECT_EQ(mesh.positions.size(), 8u);
  EXPECT_EQ(FaceSizeHistogram(mesh), (std::map<std::uint32_t, std::size_t>{{4, 6}}));
  // 12 "t crease 2/1/0" lines: eleven of sharpness 5 and "3 5 0.1". They are 0-based: the
  // first four (0 1, 1 3, 3 2, 2 0) ring the first face, "f 1 2 4 3" in 1-based OBJ indices.
  ASSERT_EQ(mesh.creases.size(), 12u);
  EXPECT_EQ(mesh.creases[0].v0, 0u);
  EXPECT_EQ(mesh.creases[0].v1, 1u);
  EXPECT_FLOAT_EQ(mesh.creases[0].sharpness, 5.0f);
  EXPECT_EQ(mesh.creases[11].v0, 3u);
  EXPECT_EQ(mesh.creases[11].v1, 5u);
  EXPECT_FLOAT_EQ(mesh.creases[11].sharpness, 0.1f);
  const std::vector<std::uint32_t> first_face(mesh.face_vertices.begin(),
                                              mesh.face_vertices.begin() + 4);
  EXPECT_EQ(first_face, (std::vector<std::uint32_t>{0, 1, 3, 2}));
  EXPECT_TRUE(mesh.corners.empty());
  // 14 distinct vt values, one per face corner.
  EXPECT_EQ(mesh.uvs.size(), 14u);
  EXPECT_EQ(mesh.face_uvs.size(), 24u);
  EXPECT_FLOAT_EQ(mesh.uvs[mesh.face_uvs[0]][0], 0.375f);
  EXPECT_FLOAT_EQ(mesh.uvs[mesh.face_uvs[0]][1], 0.0f);
}

TEST(ImportOpenMesh, BishopCreaseCount) {
  REQUIRE_DATA("subd/opensubdiv/catmark_bishop.obj");
  const PolyMesh mesh = ImportMesh(Data("subd/opensubdiv/catmark_bishop.obj"));
  // 224 "t crease 2/1/0" tags (MANIFEST.tsv), one edge each.
  EXPECT_EQ(mesh.creases.size(), 224u);
  EXPECT_EQ(mesh.face_count(), 968u);
}

TEST(ImportOpenMesh, CornerTagsAndUsemtlPerFace) {
  TempDir dir;
  const fs::path obj = dir.Write("two.obj",
                                 "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\n"
                                 "v 0 -1 0\nv 1 -1 0\nv 5 0 0\nv 6 0 0\nv 5 1 0\n"
                                 "f 1 2 3 4\n"
                                 "usemtl red\nf 2 5 6 3\n"
                                 "usemtl blue\nf 7 8 2 1\n"
                                 "usemtl red\nf -3 -2 -1\n"
                                 "t corner 2/1/0 0 5 3.5\n"
                                 "t corner 1/1/0 4 2\n");
  const PolyMesh mesh = ImportMesh(obj);
  ASSERT_EQ(mesh.face_count(), 4u);
  // Faces before the first usemtl get "default"; the others keep their usemtl in file order.
  ASSERT_EQ(mesh.materials.size(), 3u);
  EXPECT_EQ(mesh.materials[0].name, "red");
  EXPECT_EQ(mesh.materials[1].name, "blue");
  EXPECT_EQ(mesh.materials[2].name, "default");
  EXPECT_EQ(mesh.face_materials, (std::vector<std::uint32_t>{2, 0, 1, 0}));
  // Negative indices count back from the vertices read so far.
  EXPECT_EQ(std::vector<std::uint32_t>(mesh.face_vertices.end() - 3, mesh.face_vertices.end()),
            (std::vector<std::uint32_t>{8, 9, 10}));
  EXPECT_EQ(mesh.positions.size(), 11u);  // manifold: OpenMesh duplicated nothing
  ASSERT_EQ(mesh.corners.size(), 3u);
  EXPECT_EQ(mesh.corners[0].v, 0u);
  EXPECT_EQ(mesh.corners[1].v, 5u);
  EXPECT_FLOAT_EQ(mesh.corners[1].sharpness, 3.5f);
  EXPECT_EQ(mesh.corners[2].v, 4u);
  EXPECT_FLOAT_EQ(mesh.corners[2].sharpness, 2.0f);
}

TEST(ImportOpenMesh, UppercaseExtension) {
  TempDir dir;
  const fs::path obj = dir.Write("TRI.OBJ", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_EQ(ImportMesh(obj).face_count(), 1u);
}

TEST(ImportOpenMesh, LeftHandedUsemtlWithoutMtllib) {
  REQUIRE_DATA("subd/opensubdiv/catmark_lefthanded.obj");
  const PolyMesh mesh = ImportMesh(Data("subd/opensubdiv/catmark_lefthanded.obj"));
  EXPECT_EQ(mesh.face_count(), 434u);
  ASSERT_EQ(mesh.materials.size(), 1u);
  EXPECT_EQ(mesh.materials[0].name, "blinn2SG");
  EXPECT_EQ(mesh.face_materials, std::vector<std::uint32_t>(434, 0));
}

// --- MTL ---------------------------------------------------------------------------------------

TEST(ImportMtl, PbrKeysAndTextureOptions) {
  TempDir dir;
  dir.Write("scene.mtl",
            "# PBR extension keys\n"
            "newmtl metal\n"
            "Kd 0.9 0.5 0.25\nKs 0.2 0.4 0.6\nNs 10\nd 1\n"
            "Pr 0.3\nPm 1\nPs 0.25\nPc 0.75\nPcr 0.2\naniso 0.5\n"
            "map_Kd -s 2 2 1 textures/albedo.png\n"
            "map_Pr rough.png\nmap_Pm metal.png\nnorm normal map.png\n"
            "map_Bump -bm 0.05 bump.png\n"
            "newmtl phong\n"
            "Kd 2 0.5 0.5\nNs 98\nmap_kn n2.png\nbump b2.png\ndisp -mm 0.1 0.2 d2.png\n");
  const fs::path obj = dir.Write("scene.obj",
                                 "mtllib scene.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 2 0 0\n"
                                 "usemtl metal\nf 1 2 3\nusemtl phong\nf 2 4 3\n"
                                 "usemtl missing\nf 2 5 4\n");
  const PolyMesh mesh = ImportMesh(obj);
  ASSERT_EQ(mesh.materials.size(), 3u);
  const Material& metal = mesh.materials[0];
  EXPECT_EQ(metal.name, "metal");
  EXPECT_FLOAT_EQ(metal.params.base_color[0], 0.9f);
  EXPECT_FLOAT_EQ(metal.params.base_color[2], 0.25f);
  EXPECT_FLOAT_EQ(metal.params.specular, 0.4f);   // mean(Ks)
  EXPECT_FLOAT_EQ(metal.params.roughness, 0.3f);  // Pr wins over Ns
  EXPECT_FLOAT_EQ(metal.params.metallic, 1.0f);
  EXPECT_FLOAT_EQ(metal.params.sheen, 0.25f);
  EXPECT_FLOAT_EQ(metal.params.clearcoat, 0.75f);
  EXPECT_FLOAT_EQ(metal.params.clearcoat_gloss, 0.8f);  // 1 - Pcr
  EXPECT_FLOAT_EQ(metal.params.anisotropic, 0.5f);
  EXPECT_EQ(metal.textures.base_color, (dir.path() / "textures/albedo.png").string());
  EXPECT_EQ(metal.textures.roughness, (dir.path() / "rough.png").string());
  EXPECT_EQ(metal.textures.metallic, (dir.path() / "metal.png").string());
  EXPECT_EQ(metal.textures.normal, (dir.path() / "normal map.png").string());
  EXPECT_EQ(metal.textures.displacement, (dir.path() / "bump.png").string());
  EXPECT_FLOAT_EQ(metal.displacement.scale, 0.05f);

  const Material& phong = mesh.materials[1];
  EXPECT_FLOAT_EQ(phong.params.base_color[0], 1.0f);  // clamped
  // Ns 98: alpha = sqrt(2 / 100), roughness = sqrt(alpha).
  EXPECT_NEAR(phong.params.roughness, std::sqrt(std::sqrt(0.02f)), 1e-6);
  EXPECT_FLOAT_EQ(phong.params.specular, 0.5f);  // no Ks: Disney's default
  EXPECT_EQ(phong.textures.normal, (dir.path() / "n2.png").string());
  EXPECT_EQ(phong.textures.displacement, (dir.path() / "d2.png").string());  // disp over bump
  EXPECT_FLOAT_EQ(phong.displacement.scale, 0.2f);
  EXPECT_FLOAT_EQ(phong.displacement.bias, 0.1f);

  // Named by usemtl, absent from the MTL: a default material under that name.
  EXPECT_EQ(mesh.materials[2].name, "missing");
  EXPECT_FLOAT_EQ(mesh.materials[2].params.roughness, 0.5f);
  EXPECT_EQ(mesh.face_materials, (std::vector<std::uint32_t>{0, 1, 2}));
}

// Coverage and emission from MTL: d and Tr (stochastic when below 1), map_d (a cut-out mask
// from the file's first channel), Ke and map_Ke.
TEST(ImportMtl, CoverageAndEmission) {
  TempDir dir;
  dir.Write("leaf.mtl",
            "newmtl leaf\nKd 0.2 0.6 0.1\nmap_d leaf_mask.png\n"
            "newmtl glass\nd 0.25\n"
            "newmtl tinted\nTr 0.6\n"
            "newmtl lamp\nKe 4 2 0.5\nmap_Ke glow.png\n"
            "newmtl solid\nd 1\n");
  const fs::path obj = dir.Write("leaf.obj",
                                 "mtllib leaf.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
                                 "usemtl leaf\nf 1 2 3\nusemtl glass\nf 1 2 3\n"
                                 "usemtl tinted\nf 1 2 3\nusemtl lamp\nf 1 2 3\n"
                                 "usemtl solid\nf 1 2 3\n");
  const PolyMesh mesh = ImportMesh(obj);
  ASSERT_EQ(mesh.materials.size(), 5u);
  const Material &leaf = mesh.materials[0], &glass = mesh.materials[1], &tinted = mesh.materials[2],
                 &lamp = mesh.materials[3], &solid = mesh.materials[4];
  EXPECT_EQ(leaf.alpha_mode, AlphaMode::kMask);
  EXPECT_EQ(leaf.textures.alpha, (dir.path() / "leaf_mask.png").string());
  EXPECT_TRUE(leaf.textures.alpha_from_first_channel);
  EXPECT_FLOAT_EQ(leaf.alpha_cutoff, 0.5f);
  EXPECT_EQ(glass.alpha_mode, AlphaMode::kBlend);
  EXPECT_FLOAT_EQ(glass.alpha, 0.25f);
  EXPECT_EQ(tinted.alpha_mode, AlphaMode::kBlend);
  EXPECT_FLOAT_EQ(tinted.alpha, 0.4f);
  EXPECT_FLOAT_EQ(lamp.emission[0], 4.0f);  // radiance: not clamped to 1
  EXPECT_FLOAT_EQ(lamp.emission[2], 0.5f);
  EXPECT_EQ(lamp.textures.emission, (dir.path() / "glow.png").string());
  EXPECT_EQ(lamp.alpha_mode, AlphaMode::kOpaque);
  EXPECT_EQ(solid.alpha_mode, AlphaMode::kOpaque);
}

TEST(ImportMtl, MalformedValueNamesTheMtlLine) {
  TempDir dir;
  const fs::path mtl = dir.Write("bad.mtl", "newmtl a\nKd 0.5 oops 0.5\n");
  const fs::path obj = dir.Write("bad.obj",
                                 "mtllib bad.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
                                 "usemtl a\nf 1 2 3\n");
  ExpectInputError(
      mtl, [&] { ImportMesh(obj); }, "line 2");
}

TEST(ImportMtl, JerryOgre) {
  REQUIRE_DATA("subd/jerry_ogre/bs_rest.obj");
  const PolyMesh mesh = ImportMesh(Data("subd/jerry_ogre/bs_rest.obj"));
  EXPECT_EQ(mesh.positions.size(), 19985u);
  EXPECT_EQ(mesh.face_count(), 39856u);
  ASSERT_EQ(mesh.materials.size(), 1u);
  const Material& ogre = mesh.materials[0];
  EXPECT_EQ(ogre.name, "ogre");
  EXPECT_EQ(ogre.textures.base_color,
            Data("subd/jerry_ogre/diffuse.png").lexically_normal().string());
  EXPECT_EQ(ogre.textures.displacement,
            Data("subd/jerry_ogre/bump.png").lexically_normal().string());
  EXPECT_TRUE(fs::exists(ogre.textures.base_color));
  EXPECT_NEAR(ogre.params.roughness, std::sqrt(std::sqrt(2.0f / 800.0f)), 1e-6);  // Ns 798
}

// --- Draco -------------------------------------------------------------------------------------

TEST(ImportDraco, BunnyMatchesThePly) {
  REQUIRE_DATA("draco/bunny_gltf.drc");
  REQUIRE_DATA("scanned/bunny/bun_zipper.ply");
  const PolyMesh drc = ImportMesh(Data("draco/bunny_gltf.drc"));
  const PolyMesh ply = ImportMesh(Data("scanned/bunny/bun_zipper.ply"));
  EXPECT_EQ(drc.face_count(), 69451u);
  EXPECT_EQ(drc.positions.size(), 34834u);
  EXPECT_TRUE(drc.all_triangles());
  const Box3f a = ComputeBounds(drc.positions), b = ComputeBounds(ply.positions);
  for (int axis = 0; axis < 3; ++axis) {
    const float extent = b.max[axis] - b.min[axis];
    EXPECT_NEAR(a.min[axis], b.min[axis], 1e-3f * extent) << axis;
    EXPECT_NEAR(a.max[axis], b.max[axis], 1e-3f * extent) << axis;
  }
}

TEST(ImportDraco, PointCloudIsRefused) {
  REQUIRE_DATA("draco/pc_color.drc");
  ExpectMeshError(Data("draco/pc_color.drc"), "is a point cloud (no faces); svolod bakes surfaces");
}

TEST(ImportDraco, LegacyStreamsDecode) {
  REQUIRE_DATA("draco/test_nm.obj.edgebreaker.0.9.1.drc");
  REQUIRE_DATA("draco/cube_att.drc");
  const PolyMesh legacy = ImportMesh(Data("draco/test_nm.obj.edgebreaker.0.9.1.drc"));
  EXPECT_EQ(legacy.face_count(), 170u);
  EXPECT_EQ(legacy.positions.size(), 99u);
  const PolyMesh cube = ImportMesh(Data("draco/cube_att.drc"));  // bitstream v1.1, with UVs
  EXPECT_EQ(cube.face_count(), 12u);
  EXPECT_EQ(cube.positions.size(), 8u);
  EXPECT_EQ(cube.face_uvs.size(), 36u);
  EXPECT_FALSE(cube.uvs.empty());
}

TEST(ImportDraco, CarHasUvs) {
  REQUIRE_DATA("draco/car.drc");
  const PolyMesh car = ImportMesh(Data("draco/car.drc"));
  EXPECT_EQ(car.face_count(), 1744u);
  EXPECT_EQ(car.face_uvs.size(), 3u * 1744);
  for (std::uint32_t t : car.face_uvs) ASSERT_LT(t, car.uvs.size());
}

// --- glTF --------------------------------------------------------------------------------------

TEST(ImportGltf, CesiumMilkTruck) {
  REQUIRE_DATA("pbr/CesiumMilkTruck/CesiumMilkTruck.gltf");
  const fs::path path = Data("pbr/CesiumMilkTruck/CesiumMilkTruck.gltf");
  const PolyMesh mesh = ImportMesh(path);
  // Mesh 0 (1744 + 56 + 288 triangles) once, the wheels (768) under two nodes.
  EXPECT_EQ(mesh.face_count(), 3624u);
  EXPECT_TRUE(mesh.all_triangles());
  ASSERT_EQ(mesh.materials.size(), 4u);
  EXPECT_EQ(mesh.materials[0].name, "truck");
  EXPECT_EQ(mesh.materials[1].name, "glass");
  EXPECT_EQ(mesh.materials[2].name, "window_trim");
  EXPECT_EQ(mesh.materials[3].name, "wheels");
  const std::string png = (path.parent_path() / "CesiumMilkTruck.png").lexically_normal().string();
  EXPECT_EQ(mesh.materials[0].textures.base_color, png);
  EXPECT_EQ(mesh.materials[3].textures.base_color, png);
  EXPECT_TRUE(fs::exists(png));
  EXPECT_TRUE(mesh.materials[1].textures.base_color.empty());
  EXPECT_FLOAT_EQ(mesh.materials[1].params.base_color[0], 0.0f);
  EXPECT_FLOAT_EQ(mesh.materials[1].params.base_color[1], 0.04050629958510399f);
  EXPECT_FLOAT_EQ(mesh.materials[1].params.base_color[2], 0.021240700036287308f);
  EXPECT_FLOAT_EQ(mesh.materials[2].params.base_color[0], 0.064f);
  for (const Material& m : mesh.materials) {
    EXPECT_FLOAT_EQ(m.params.metallic, 0.0f);
    EXPECT_FLOAT_EQ(m.params.roughness, 1.0f);  // glTF's default roughnessFactor
    EXPECT_FLOAT_EQ(m.params.specular, 0.5f);
  }
  ASSERT_EQ(mesh.face_materials.size(), mesh.face_count());
  std::map<std::uint32_t, std::size_t> per_material;
  for (std::uint32_t m : mesh.face_materials) ++per_material[m];
  EXPECT_EQ(per_material,
            (std::map<std::uint32_t, std::size_t>{{0, 1744}, {1, 56}, {2, 288}, {3, 1536}}));
  // UVs (face-varying, flipped to OBJ's convention) on every corner.
  EXPECT_EQ(mesh.face_uvs.size(), 3 * mesh.face_count());
  // The two wheel instances sit at x = -1.35 and x = +1.43: the node matrices were applied.
  const Box3f bounds = ComputeBounds(mesh.positions);
  EXPECT_LT(bounds.min[0], -2.0f);
  EXPECT_GT(bounds.max[0], 2.0f);
}

TEST(ImportGltf, SuzanneTextures) {
  REQUIRE_DATA("pbr/Suzanne/Suzanne.gltf");
  const fs::path path = Data("pbr/Suzanne/Suzanne.gltf");
  const PolyMesh mesh = ImportMesh(path);
  EXPECT_EQ(mesh.face_count(), 3936u);
  ASSERT_EQ(mesh.materials.size(), 1u);
  EXPECT_EQ(mesh.materials[0].textures.metallic_roughness,
            (path.parent_path() / "Suzanne_MetallicRoughness.png").lexically_normal().string());
  EXPECT_FLOAT_EQ(mesh.materials[0].params.metallic, 1.0f);  // glTF's default metallicFactor
  for (const Vec2f& uv : mesh.uvs) {
    ASSERT_GE(uv[1], -1e-6f);
    ASSERT_LE(uv[1], 1.0f + 1e-6f);
  }
}

TEST(ImportGltf, TwoCylinderEngineHierarchy) {
  REQUIRE_DATA("pbr/2CylinderEngine/2CylinderEngine.gltf");
  const PolyMesh mesh = ImportMesh(Data("pbr/2CylinderEngine/2CylinderEngine.gltf"));
  // 67 mesh instances under 82 nodes: 121496 instanced triangles (MANIFEST.tsv), 10413 of the
  // file's 75730 with a repeated vertex index (checked with a script): 110336 remain.
  EXPECT_EQ(mesh.face_count(), 110336u);
  EXPECT_EQ(mesh.materials.size(), 34u);
  EXPECT_TRUE(mesh.face_uvs.empty());
}

TEST(ImportGltf, BoxDracoDecodes) {
  REQUIRE_DATA("draco/Box_Draco.glb");
  const PolyMesh mesh = ImportMesh(Data("draco/Box_Draco.glb"));
  EXPECT_EQ(mesh.face_count(), 12u);
  EXPECT_TRUE(mesh.all_triangles());
  EXPECT_EQ(mesh.positions.size(), 8u);  // 24 glTF vertices (split by normals) welded to 8
  EXPECT_TRUE(mesh.uvs.empty());
  const Box3f bounds = ComputeBounds(mesh.positions);
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_NEAR(bounds.min[axis], -0.5f, 1e-4f);
    EXPECT_NEAR(bounds.max[axis], 0.5f, 1e-4f);
  }
  ASSERT_EQ(mesh.materials.size(), 1u);
  EXPECT_FLOAT_EQ(mesh.materials[0].params.base_color[0], 0.8f);
  EXPECT_FLOAT_EQ(mesh.materials[0].params.base_color[1], 0.0f);
}

// The buffers of one triangle with UVs in tri.bin (36 bytes of positions, 24 of UVs), closing a
// glTF's JSON.
constexpr const char* kTriangleBuffers = R"(
    "buffers": [{"uri": "tri.bin", "byteLength": 60}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
                    {"buffer": 0, "byteOffset": 36, "byteLength": 24}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                   "min": [0, 0, 0], "max": [1, 1, 0]},
                  {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"}]})";

TEST(ImportGltf, TrsNodeAndFlippedUvs) {
  // One triangle with UVs, translated by (10, 0, 0) and scaled by 2 along x through TRS.
  TempDir dir;
  const float data[] = {0, 0, 0, 1, 0, 0,    0, 1, 0,  // positions
                        0, 0, 1, 0, 0, 0.25f};         // uvs
  std::string bytes(reinterpret_cast<const char*>(data), sizeof(data));
  std::ofstream(dir.path() / "tri.bin", std::ios::binary) << bytes;
  const fs::path gltf = dir.Write("tri.gltf", R"({
    "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
    "nodes": [{"mesh": 0, "translation": [10, 0, 0], "scale": [2, 1, 1]}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}}]}],
  )" + std::string(kTriangleBuffers));
  const PolyMesh mesh = ImportMesh(gltf);
  ASSERT_EQ(mesh.face_count(), 1u);
  EXPECT_FLOAT_EQ(mesh.positions[mesh.face_vertices[1]][0], 12.0f);
  EXPECT_FLOAT_EQ(mesh.positions[mesh.face_vertices[2]][1], 1.0f);
  EXPECT_FLOAT_EQ(mesh.positions[mesh.face_vertices[2]][0], 10.0f);
  ASSERT_EQ(mesh.face_uvs.size(), 3u);
  EXPECT_FLOAT_EQ(mesh.uvs[mesh.face_uvs[0]][1], 1.0f);   // v = 0 -> 1
  EXPECT_FLOAT_EQ(mesh.uvs[mesh.face_uvs[2]][1], 0.75f);  // v = 0.25 -> 0.75
  ASSERT_EQ(mesh.materials.size(), 1u);
  EXPECT_EQ(mesh.materials[0].name, "default");
}

// glTF emissiveFactor, emissiveTexture and KHR_materials_emissive_strength; alphaMode MASK (with
// alphaCutoff and baseColorTexture's alpha) and BLEND (baseColorFactor's alpha).
TEST(ImportGltf, EmissionAndAlphaModes) {
  TempDir dir;
  const float data[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0.25f};
  std::ofstream(dir.path() / "tri.bin", std::ios::binary)
      << std::string(reinterpret_cast<const char*>(data), sizeof(data));
  const fs::path gltf = dir.Write("materials.gltf", R"({
    "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0, 1, 2]}],
    "extensionsUsed": ["KHR_materials_emissive_strength"],
    "nodes": [{"mesh": 0}, {"mesh": 1}, {"mesh": 2}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "material": 0}]},
               {"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "material": 1}]},
               {"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "material": 2}]}],
    "materials": [
      {"name": "sky", "emissiveFactor": [1, 0.5, 0.25], "emissiveTexture": {"index": 0},
       "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 8}}},
      {"name": "leaf", "alphaMode": "MASK", "alphaCutoff": 0.3, "doubleSided": false,
       "pbrMetallicRoughness": {"baseColorTexture": {"index": 1}}},
      {"name": "glass", "alphaMode": "BLEND",
       "pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 0.4]}}],
    "textures": [{"source": 0}, {"source": 1}],
    "images": [{"uri": "sky.png"}, {"uri": "leaf.png"}],
  )" + std::string(kTriangleBuffers));
  const PolyMesh mesh = ImportMesh(gltf);
  ASSERT_EQ(mesh.materials.size(), 3u);
  const Material &sky = mesh.materials[0], &leaf = mesh.materials[1], &glass = mesh.materials[2];
  EXPECT_FLOAT_EQ(sky.emission[0], 8.0f);
  EXPECT_FLOAT_EQ(sky.emission[1], 4.0f);
  EXPECT_FLOAT_EQ(sky.emission[2], 2.0f);
  EXPECT_EQ(sky.textures.emission, (dir.path() / "sky.png").string());
  EXPECT_EQ(sky.alpha_mode, AlphaMode::kOpaque);
  EXPECT_EQ(leaf.alpha_mode, AlphaMode::kMask);
  EXPECT_FLOAT_EQ(leaf.alpha_cutoff, 0.3f);
  EXPECT_EQ(leaf.textures.alpha, (dir.path() / "leaf.png").string());
  EXPECT_FALSE(leaf.textures.alpha_from_first_channel);  // the alpha channel, or opaque
  EXPECT_EQ(glass.alpha_mode, AlphaMode::kBlend);
  EXPECT_FLOAT_EQ(glass.alpha, 0.4f);
}

// --- material files ----------------------------------------------------------------------------

TEST(MaterialFile, RoundTrip) {
  TempDir dir;
  const fs::path json = dir.Write("materials.json", R"({"materials": [
    {"name": "skin", "base_color": [0.9, 0.6, 0.5], "metallic": 0, "subsurface": 0.4,
     "specular": 0.35, "specular_tint": 0.1, "roughness": 0.45, "anisotropic": 0.2,
     "sheen": 0.3, "sheen_tint": 0.6, "clearcoat": 0.7, "clearcoat_gloss": 0.8,
     "textures": {"base_color": "tex/skin.png", "roughness": "r.png", "metallic": "m.png",
                  "metallic_roughness": "mr.png", "normal": "n.png", "displacement": "/abs/h.exr"},
     "displacement": {"scale": 0.02, "bias": -0.01}},
    {"name": "eyes"}]})");
  const std::vector<Material> materials = LoadMaterialFile(json);
  ASSERT_EQ(materials.size(), 2u);
  const Material& skin = materials[0];
  EXPECT_EQ(skin.name, "skin");
  EXPECT_FLOAT_EQ(skin.params.base_color[1], 0.6f);
  EXPECT_FLOAT_EQ(skin.params.subsurface, 0.4f);
  EXPECT_FLOAT_EQ(skin.params.specular, 0.35f);
  EXPECT_FLOAT_EQ(skin.params.specular_tint, 0.1f);
  EXPECT_FLOAT_EQ(skin.params.roughness, 0.45f);
  EXPECT_FLOAT_EQ(skin.params.anisotropic, 0.2f);
  EXPECT_FLOAT_EQ(skin.params.sheen, 0.3f);
  EXPECT_FLOAT_EQ(skin.params.sheen_tint, 0.6f);
  EXPECT_FLOAT_EQ(skin.params.clearcoat, 0.7f);
  EXPECT_FLOAT_EQ(skin.params.clearcoat_gloss, 0.8f);
  EXPECT_EQ(skin.textures.base_color, (dir.path() / "tex/skin.png").string());
  EXPECT_EQ(skin.textures.metallic_roughness, (dir.path() / "mr.png").string());
  EXPECT_EQ(skin.textures.displacement, "/abs/h.exr");
  EXPECT_FLOAT_EQ(skin.displacement.scale, 0.02f);
  EXPECT_FLOAT_EQ(skin.displacement.bias, -0.01f);
  // Unset keys keep material.h's defaults.
  const Material defaults;
  EXPECT_EQ(materials[1].name, "eyes");
  EXPECT_FLOAT_EQ(materials[1].params.roughness, defaults.params.roughness);
  EXPECT_FLOAT_EQ(materials[1].params.sheen_tint, defaults.params.sheen_tint);
  EXPECT_TRUE(materials[1].textures.base_color.empty());
}

TEST(MaterialFile, TypoKeyIsRejectedByName) {
  TempDir dir;
  const fs::path json =
      dir.Write("typo.json", R"({"materials": [{"name": "a", "rougness": 0.3}]})");
  ExpectInputError(
      json, [&] { LoadMaterialFile(json); }, "rougness");
  const fs::path nested =
      dir.Write("nested.json", R"({"materials": [{"textures": {"basecolor": "a.png"}}]})");
  ExpectInputError(
      nested, [&] { LoadMaterialFile(nested); }, "basecolor");
  const fs::path top = dir.Write("top.json", R"({"material": []})");
  ExpectInputError(
      top, [&] { LoadMaterialFile(top); }, "material");
}

TEST(MaterialFile, OutOfRangeAndMalformedAreRejected) {
  TempDir dir;
  const fs::path range =
      dir.Write("range.json", R"({"materials": [{"name": "a", "metallic": 1.5}]})");
  ExpectInputError(
      range, [&] { LoadMaterialFile(range); }, "metallic");
  const fs::path color =
      dir.Write("color.json", R"({"materials": [{"base_color": [0.5, -0.1, 0.5]}]})");
  ExpectInputError(
      color, [&] { LoadMaterialFile(color); }, "base_color");
  const fs::path type = dir.Write("type.json", R"({"materials": [{"roughness": "0.5"}]})");
  ExpectInputError(
      type, [&] { LoadMaterialFile(type); }, "roughness");
  const fs::path twice =
      dir.Write("twice.json", R"({"materials": [{"name": "a"}, {"name": "a"}]})");
  ExpectInputError(
      twice, [&] { LoadMaterialFile(twice); }, "'a'");
  const fs::path syntax = dir.Write("syntax.json", "{\"materials\": [\n{,}\n]}");
  ExpectInputError(
      syntax, [&] { LoadMaterialFile(syntax); }, "JSON");
  ExpectInputError(dir.path() / "absent.json",
                   [&] { LoadMaterialFile(dir.path() / "absent.json"); });
}

TEST(MaterialFile, ApplyByNameAndSingleMaterialToAll) {
  PolyMesh mesh;
  mesh.source = "mesh.obj";
  mesh.materials.resize(2);
  mesh.materials[0].name = "red";
  mesh.materials[1].name = "blue";
  mesh.face_materials = {0, 1, 1};

  Material blue;
  blue.name = "blue";
  blue.params.metallic = 1;
  ApplyMaterials(mesh, {blue});
  ASSERT_EQ(mesh.materials.size(), 2u);
  EXPECT_FLOAT_EQ(mesh.materials[1].params.metallic, 1.0f);
  EXPECT_FLOAT_EQ(mesh.materials[0].params.metallic, 0.0f);
  EXPECT_EQ(mesh.face_materials, (std::vector<std::uint32_t>{0, 1, 1}));

  Material only;
  only.name = "clay";
  only.params.roughness = 0.9f;
  ApplyMaterials(mesh, {only});
  ASSERT_EQ(mesh.materials.size(), 1u);
  EXPECT_EQ(mesh.materials[0].name, "clay");
  EXPECT_TRUE(mesh.face_materials.empty());

  Material stray;
  stray.name = "stray";
  ExpectInputError(
      "mesh.obj",
      [&] {
        ApplyMaterials(mesh, {only, stray});
      },
      "stray");
}

// PLY `tristrips` (the classic scan archives): strips with -1 restarts, alternating winding,
// degenerate triangles skipped. The strip 0 1 2 3 4, restart, 5 6 7 7 gives (0 1 2) (2 1 3)
// (2 3 4) and (5 6 7), all facing +z like the first.
std::vector<std::array<std::uint32_t, 3>> Triangles(const PolyMesh& mesh) {
  std::vector<std::array<std::uint32_t, 3>> t;
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    EXPECT_EQ(mesh.face_sizes[f], 3u);
    t.push_back(
        {mesh.face_vertices[3 * f], mesh.face_vertices[3 * f + 1], mesh.face_vertices[3 * f + 2]});
  }
  return t;
}

const std::vector<std::array<std::uint32_t, 3>> kStripTriangles = {
    {0, 1, 2}, {2, 1, 3}, {2, 3, 4}, {5, 6, 7}};
constexpr float kStripVertices[8][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0},
                                        {0, 2, 0}, {3, 0, 0}, {4, 0, 0}, {3, 1, 0}};
const std::vector<int> kStrip = {0, 1, 2, 3, 4, -1, 5, 6, 7, 7};

// Faces' winding against +z: every triangle's normal must point up.
void ExpectFacingUp(const PolyMesh& mesh) {
  for (const auto& t : Triangles(mesh)) {
    const Vec3f a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
    const float z = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    EXPECT_GT(z, 0) << t[0] << " " << t[1] << " " << t[2];
  }
}

TEST(ImportPly, AsciiTristrips) {
  TempDir dir;
  std::string text =
      "ply\nformat ascii 1.0\ncomment strips\nelement vertex 8\nproperty float x\n"
      "property float y\nproperty float z\nelement tristrips 1\n"
      "property list int int vertex_indices\nend_header\n";
  for (const auto& v : kStripVertices)
    text += std::to_string(v[0]) + " " + std::to_string(v[1]) + " " + std::to_string(v[2]) + "\n";
  text += std::to_string(kStrip.size());
  for (int i : kStrip) text += " " + std::to_string(i);
  const PolyMesh mesh = ImportMesh(dir.Write("strips.ply", text + "\n"));
  EXPECT_EQ(mesh.positions.size(), 8u);
  EXPECT_EQ(Triangles(mesh), kStripTriangles);
  ExpectFacingUp(mesh);
}

// Binary in both byte orders, with an element of lists between the vertices and the strips that
// the walk must step over, and the strips split in two lists (a list ends its strip as -1 does).
TEST(ImportPly, BinaryTristripsInBothByteOrders) {
  for (const bool big : {false, true}) {
    SCOPED_TRACE(big ? "big endian" : "little endian");
    TempDir dir;
    std::string data;
    const auto put = [&](const void* p, std::size_t n) {
      std::string bytes(static_cast<const char*>(p), n);
      if (big) std::reverse(bytes.begin(), bytes.end());
      data += bytes;
    };
    for (const auto& v : kStripVertices)
      for (float c : v) put(&c, 4);
    for (const unsigned char items : {std::uint8_t{2}, std::uint8_t{0}}) {  // list uchar ushort
      data += static_cast<char>(items);
      for (unsigned char k = 0; k < items; ++k) {
        const std::uint16_t value = 7;
        put(&value, 2);
      }
    }
    const std::vector<std::vector<int>> strips = {{0, 1, 2, 3, 4}, {5, 6, 7}};
    for (const auto& strip : strips) {
      const std::int32_t n = static_cast<std::int32_t>(strip.size());
      put(&n, 4);
      for (std::int32_t i : strip) put(&i, 4);
    }
    const std::string header = std::string("ply\nformat ") +
                               (big ? "binary_big_endian" : "binary_little_endian") +
                               " 1.0\nelement vertex 8\nproperty float x\nproperty float y\n"
                               "property float z\nelement extra 2\n"
                               "property list uchar ushort values\nelement tristrips 2\nproperty "
                               "list int int vertex_indices\n"
                               "end_header\n";
    const PolyMesh mesh = ImportMesh(dir.Write("strips.ply", header + data));
    ASSERT_EQ(mesh.positions.size(), 8u);
    EXPECT_EQ(mesh.positions[5][0], 3.0f);
    EXPECT_EQ(Triangles(mesh), kStripTriangles);
    ExpectFacingUp(mesh);
  }
}

// A binary PLY's body is read directly where its layout is the common one (ply.cpp), and by
// OpenMesh otherwise: both must give the mesh the ASCII file gives, in either byte order, with
// other vertex properties skipped, any integer list types, quads kept and degenerate faces
// dropped.
TEST(ImportPly, BinaryBodyReadsAsTheAsciiFile) {
  TempDir dir;
  const std::vector<std::array<double, 3>> vertices = {
      {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5, 0.5, 1}, {0.25, 1e-7, -3.5}};
  const std::vector<std::vector<int>> faces = {{0, 1, 2, 3}, {0, 1, 4}, {1, 2, 4}, {2, 2, 4}};
  std::string ascii =
      "ply\nformat ascii 1.0\nelement vertex 6\nproperty float x\nproperty float y\n"
      "property float z\nelement face 4\nproperty list uchar int vertex_indices\n"
      "end_header\n";
  for (const auto& v : vertices)
    ascii += std::to_string(v[0]) + " " + std::to_string(v[1]) + " " + std::to_string(v[2]) + "\n";
  for (const auto& f : faces) {
    ascii += std::to_string(f.size());
    for (int i : f) ascii += " " + std::to_string(i);
    ascii += "\n";
  }
  const PolyMesh expected = ImportMesh(dir.Write("ascii.ply", ascii));
  ASSERT_EQ(expected.face_count(), 3u);  // the face repeating vertex 2 is dropped
  struct Layout {
    bool big, doubles, uv;
    const char* count_type;
    const char* index_type;
  };
  for (const Layout& layout :
       {Layout{false, false, false, "uchar", "int"}, Layout{true, false, false, "uchar", "int"},
        Layout{false, true, false, "int", "uint"}, Layout{true, true, false, "ushort", "ushort"},
        Layout{false, false, true, "uchar", "int"}}) {
    std::string data;
    auto put = [&](const void* value, std::size_t size) {
      std::string bytes(static_cast<const char*>(value), size);
      if (layout.big) std::reverse(bytes.begin(), bytes.end());
      data += bytes;
    };
    auto put_integer = [&](const char* type, std::int64_t value) {
      const std::string t = type;
      if (t == "uchar") {
        const auto x = static_cast<std::uint8_t>(value);
        put(&x, 1);
      } else if (t == "ushort") {
        const auto x = static_cast<std::uint16_t>(value);
        put(&x, 2);
      } else {
        const auto x = static_cast<std::int32_t>(value);
        put(&x, 4);
      }
    };
    for (const auto& v : vertices) {
      const float confidence = 0.5f;
      put(&confidence, 4);  // a property before x
      for (const double c : v) {
        if (layout.doubles) {
          put(&c, 8);
        } else {
          const auto f = static_cast<float>(c);
          put(&f, 4);
        }
      }
      const std::uint8_t red = 200;
      put(&red, 1);
      if (layout.uv) {
        const float uv[2] = {0.25f, 0.75f};
        put(&uv[0], 4), put(&uv[1], 4);
      }
    }
    for (const auto& f : faces) {
      put_integer(layout.count_type, static_cast<std::int64_t>(f.size()));
      for (int i : f) put_integer(layout.index_type, i);
    }
    const std::string coordinate = layout.doubles ? "double" : "float";
    const std::string header =
        std::string("ply\nformat ") + (layout.big ? "binary_big_endian" : "binary_little_endian") +
        " 1.0\ncomment written by the test\nelement vertex 6\nproperty float confidence\n" +
        "property " + coordinate + " x\nproperty " + coordinate + " y\nproperty " + coordinate +
        " z\nproperty uchar red\n" + (layout.uv ? "property float u\nproperty float v\n" : "") +
        "element face 4\nproperty list " + layout.count_type + " " + layout.index_type +
        " vertex_indices\nend_header\n";
    const std::string name = std::string(layout.big ? "big" : "little") +
                             (layout.doubles ? "_double" : "") + (layout.uv ? "_uv" : "") + "_" +
                             layout.count_type + "_" + layout.index_type;
    const PolyMesh mesh = ImportMesh(dir.Write(name + ".ply", header + data));
    EXPECT_EQ(mesh.face_sizes, expected.face_sizes) << name;
    EXPECT_EQ(mesh.face_vertices, expected.face_vertices) << name;
    ASSERT_EQ(mesh.positions.size(), vertices.size()) << name;
    for (std::size_t v = 0; v < vertices.size(); ++v)
      for (int a = 0; a < 3; ++a)
        EXPECT_EQ(mesh.positions[v][a], static_cast<float>(vertices[v][a])) << name << " " << v;
    EXPECT_EQ(mesh.face_uvs.empty(), !layout.uv) << name;  // OpenMesh's reader takes the UVs

    // Cut short in the faces, and an index out of range: refused, naming the problem.
    if (!layout.uv) {
      ExpectMeshError(dir.Write(name + "_short.ply", header + data.substr(0, data.size() - 3)),
                      "cut short");
      std::string bad = data;
      const std::size_t last = bad.size() - (std::string(layout.index_type) == "ushort" ? 2 : 4);
      std::string index(bad.size() - last, '\0');
      index[layout.big ? index.size() - 1 : 0] = 9;  // vertex 9 of 6
      bad.replace(last, index.size(), index);
      ExpectMeshError(dir.Write(name + "_range.ply", header + bad), "refers to vertex 9");
    }
  }
}

// A list count the body cannot hold ends the records, refused as cut short, before anything is
// allocated for it (a 4G-item count asked for 16 GiB); a face of many corners is checked for
// repeats in n log n.
TEST(ImportPly, BinaryListCountsAreBoundedByTheFile) {
  TempDir dir;
  const std::string header =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list uint int vertex_indices\nend_header\n";
  std::string body;
  for (const float v : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f})
    body.append(reinterpret_cast<const char*>(&v), 4);
  const std::uint32_t huge = 0xFFFFFFFFu;
  body.append(reinterpret_cast<const char*>(&huge), 4);
  for (const std::int32_t i : {0, 1, 2}) body.append(reinterpret_cast<const char*>(&i), 4);
  ExpectMeshError(dir.Write("huge_count.ply", header + body), "cut short");

  constexpr int kCorners = 200000;  // a disc of one face
  std::string disc = "ply\nformat binary_little_endian 1.0\nelement vertex " +
                     std::to_string(kCorners) +
                     "\nproperty float x\nproperty float y\nproperty float z\nelement face 1\n"
                     "property list int int vertex_indices\nend_header\n";
  for (int i = 0; i < kCorners; ++i) {
    const float angle = 6.283f * static_cast<float>(i) / kCorners;
    for (const float v : {std::cos(angle), std::sin(angle), 0.f})
      disc.append(reinterpret_cast<const char*>(&v), 4);
  }
  disc.append(reinterpret_cast<const char*>(&kCorners), 4);
  for (std::int32_t i = 0; i < kCorners; ++i) disc.append(reinterpret_cast<const char*>(&i), 4);
  const PolyMesh mesh = ImportMesh(dir.Write("disc.ply", disc));
  ASSERT_EQ(mesh.face_sizes, (std::vector<std::uint32_t>{kCorners}));
  // The same face with one corner repeated is degenerate, found among the 200,000, and dropped:
  // nothing is left.
  std::memcpy(disc.data() + disc.size() - 4, disc.data() + disc.size() - 8, 4);
  ExpectMeshError(dir.Write("disc_repeat.ply", disc), "no faces");
}

TEST(ImportPly, TristripIndexOutOfRangeIsRefused) {
  TempDir dir;
  ExpectMeshError(dir.Write("range.ply",
                            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                            "property float y\nproperty float z\nelement tristrips 1\n"
                            "property list int int vertex_indices\nend_header\n"
                            "0 0 0\n1 0 0\n0 1 0\n4 0 1 2 3\n"),
                  "out of range");
}

// --- bad input ---------------------------------------------------------------------------------

TEST(ImportErrors, MissingFileAndUnknownExtension) {
  TempDir dir;
  ExpectMeshError(dir.path() / "absent.obj", "no such file");
  ExpectMeshError(dir.Write("mesh.xyz", "v 0 0 0\n"), "unknown mesh format");
  ExpectMeshError(dir.path(), "not a regular file");
}

TEST(ImportErrors, EmptyFiles) {
  TempDir dir;
  for (const char* name :
       {"empty.obj", "empty.ply", "empty.off", "empty.stl", "empty.drc", "empty.gltf", "empty.glb"})
    ExpectMeshError(dir.Write(name, ""));
}

TEST(ImportErrors, GarbageFiles) {
  TempDir dir;
  std::string garbage;
  for (int i = 0; i < 4096; ++i) garbage += static_cast<char>((i * 7919 + 13) % 251);
  for (const char* name :
       {"junk.obj", "junk.ply", "junk.off", "junk.stl", "junk.drc", "junk.gltf", "junk.glb"})
    ExpectMeshError(dir.Write(name, garbage));
  // Valid headers with nothing behind them.
  ExpectMeshError(dir.Write("header.ply",
                            "ply\nformat ascii 1.0\nelement vertex 3\n"
                            "property float x\nend_header\n"));
  // OpenMesh's PLY reader crashed on a header with no element.
  ExpectMeshError(
      dir.Write("noelement.ply", "ply\nformat ascii 1.0\nproperty float x\nend_header\n"),
      "before any element");
  ExpectMeshError(dir.Write("nothing.ply", "ply\nformat ascii 1.0\nend_header\n"), "no element");
  // OpenMesh's PLY reader would loop forever on this one.
  ExpectMeshError(dir.Write("unterminated.ply", "ply\nformat ascii 1.0\n"), "end_header");
  ExpectMeshError(dir.Write("draco.drc", "DRACO\x02\x02\x01\x01"));
  ExpectMeshError(dir.Write("header.gltf", R"({"asset": {"version": "2.0"}})"));
}

// PLY and OFF: a face the reader would drop or a count the file cannot hold is an error naming
// it, not a smaller mesh or a bad_alloc; a degenerate face is dropped with a note.
const char* const kPlyHeader4 =
    "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
    "property float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n"
    "0 0 0\n1 0 0\n1 1 0\n0 1 0\n";

TEST(ImportErrors, PlyAndOffFacesAndCountsThatDoNotFit) {
  TempDir dir;
  ExpectMeshError(dir.Write("index9.ply", std::string(kPlyHeader4) + "3 0 1 2\n3 0 2 9\n"),
                  "refers to vertex 9");
  ExpectMeshError(dir.Write("minus1.ply", std::string(kPlyHeader4) + "3 0 1 2\n3 -1 2 3\n"),
                  "refers to vertex -1");
  const std::string off = "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n";
  ExpectMeshError(dir.Write("index9.off", off + "3 0 2 9\n"), "refers to vertex 9");
  ExpectMeshError(dir.Write("negative.off", "OFF\n3 -1 0\n0 0 0\n1 0 0\n0 1 0\n"), "three counts");
  ExpectMeshError(dir.Write("huge.off", "OFF\n4294967295 1 0\n0 0 0\n"), "can hold");
  // Cut short of what the header declares (the file's last face line is gone).
  ExpectMeshError(dir.Write("cut.ply", std::string(kPlyHeader4) + "3 0 1 2\n"), "ends early");
  ExpectMeshError(dir.Write("cut.off", off), "cut short");
  for (const char* count : {"4294967295", "2147483647", "100000000"}) {
    std::string header = kPlyHeader4;
    header.replace(header.find("element face 2"), 14, std::string("element face ") + count);
    ExpectMeshError(dir.Write("many.ply", header + "3 0 1 2\n3 0 2 3\n"), "can hold");
  }
  ExpectMeshError(dir.Write("negative.ply",
                            "ply\nformat ascii 1.0\nelement vertex -1\n"
                            "property float x\nend_header\n"),
                  "count");
  // Values OpenMesh's ASCII reader cannot parse made it grow without bound.
  std::string bad_value = kPlyHeader4;
  for (const char* value : {"inf", "x", "nan"}) {
    bad_value = kPlyHeader4;
    bad_value.replace(bad_value.find("1 0 0\n"), 6, std::string(value) + " 0 0\n");
    ExpectMeshError(dir.Write("value.ply", bad_value + "3 0 1 2\n3 0 2 3\n"), "vertex 1");
  }
  // A face with a vertex twice: dropped, with a note; the rest is the mesh.
  const PolyMesh mesh =
      ImportMesh(dir.Write("degenerate.ply", std::string(kPlyHeader4) + "3 0 1 2\n3 0 2 2\n"));
  EXPECT_EQ(mesh.face_count(), 1u);
  ASSERT_EQ(mesh.warnings.size(), 1u);
  EXPECT_NE(mesh.warnings[0].find("dropped 1 degenerate"), std::string::npos) << mesh.warnings[0];
}

// glTF bounds that wrap round 2^64, JSON nested past any real file, and node trees that share
// subtrees: each refused with one line, never a crash, an out-of-bounds read or a runaway.
TEST(ImportErrors, GltfOffsetsNestingAndSharedSubtrees) {
  TempDir dir;
  const float corners[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  std::ofstream(dir.path() / "tri.bin", std::ios::binary)
      << std::string(reinterpret_cast<const char*>(corners), sizeof corners);
  const auto gltf = [&](const std::string& name, const std::string& view_offset,
                        const std::string& view_length, const std::string& count,
                        const std::string& nodes, const std::string& extras) {
    return dir.Write(name, R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
      "nodes": )" + nodes + R"(,
      "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
      "buffers": [{"uri": "tri.bin", "byteLength": 36}],
      "bufferViews": [{"buffer": 0, "byteOffset": )" +
                               view_offset + R"(, "byteLength": )" + view_length + R"(}],
      "accessors": [{"bufferView": 0, "componentType": 5126, "count": )" +
                               count +
                               R"(, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}],
      "extras": )" + extras + "}");
  };
  const std::string one = R"([{"mesh": 0}])";
  ASSERT_EQ(ImportMesh(gltf("ok.gltf", "0", "36", "3", one, "0")).face_count(), 1u);
  ExpectMeshError(gltf("wrap.gltf", "18446744073508225024", "201326592", "16777216", one, "0"),
                  "reaches past");
  ExpectMeshError(gltf("top.gltf", "18446744073709551608", "36", "3", one, "0"), "reaches past");
  ExpectMeshError(gltf("count.gltf", "0", "36", "4611686018427387905", one, "0"), "reaches past");
  ExpectMeshError(
      gltf("deep.gltf", "0", "36", "3", one, std::string(50000, '[') + std::string(50000, ']')),
      "nested 50001 levels");
  // Node i has children [i+1, i+1]: 40 levels would be 2^40 instances.
  std::string shared = "[";
  for (int i = 0; i < 40; ++i)
    shared += R"({"mesh": 0, "children": [)" + std::to_string(i + 1) + ", " +
              std::to_string(i + 1) + "]},";
  shared += R"({"mesh": 0}])";
  ExpectMeshError(gltf("shared.gltf", "0", "36", "3", shared, "0"), "reached twice");
}

// STL and OBJ values OpenMesh would drop with their facet or line: named instead.
TEST(ImportErrors, NonFiniteStlAndObjVerticesAreNamed) {
  TempDir dir;
  const std::string facet = "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n";
  ExpectMeshError(dir.Write("nan.stl", "solid t\n" + facet + "vertex nan 0 0\nendloop\nendfacet\n" +
                                           "endsolid t\n"),
                  "line 6");
  // Binary: 80 bytes of header, the count, then 50 bytes a facet.
  std::string binary(80, ' ');
  const std::uint32_t one = 1;
  binary.append(reinterpret_cast<const char*>(&one), 4);
  const float values[12] = {0, 0, 1, 0, 0, 0, 1, 0, 0, std::numeric_limits<float>::infinity(),
                            1, 0};
  binary.append(reinterpret_cast<const char*>(values), sizeof values);
  binary.append(2, '\0');
  ExpectMeshError(dir.Write("inf.stl", binary), "facet 0");
  ExpectMeshError(dir.Write("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"), "line 2");
}

TEST(ImportErrors, ObjFaceIndexOutOfRange) {
  TempDir dir;
  const fs::path obj = dir.Write("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 4\n");
  ExpectMeshError(obj, "line 5");
  ExpectMeshError(dir.Write("negative.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n"), "line 4");
  ExpectMeshError(dir.Write("corner.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n"), "line 4");
  ExpectMeshError(dir.Write("crease.obj",
                            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"
                            "t crease 2/1/0 0 3 1.0\n"),
                  "crease");
  ExpectMeshError(dir.Write("points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n"), "no faces");
}

TEST(ImportErrors, GltfWithBadAccessor) {
  TempDir dir;
  std::ofstream(dir.path() / "short.bin", std::ios::binary) << std::string(12, '\0');
  const fs::path gltf = dir.Write("short.gltf", R"({
    "asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
    "buffers": [{"uri": "short.bin", "byteLength": 12}],
    "bufferViews": [{"buffer": 0, "byteLength": 12}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                   "min": [0, 0, 0], "max": [1, 1, 0]}]})");
  ExpectMeshError(gltf);
}

}  // namespace
}  // namespace svolod::baker
