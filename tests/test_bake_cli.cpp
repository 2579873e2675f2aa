// `svolod bake` end to end, as a farm job runs it: real meshes from ../shared/data, the JSON
// summary, byte-identical output for any thread count, matching occupancy for the same model
// from two formats, creased subdivision cages, and every kind of bad input with its exit code.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>
#include <algorithm>

#include <bit>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>

#include "support/cli.h"
#include "support/figures.h"
#include "support/file_bytes.h"
#include "svolod/format/reader.h"

namespace svolod {
namespace {

const std::filesystem::path kData = SVOLOD_SHARED_DATA;

using test_support::CliResult;
using test_support::Quote;

CliResult Svolod(const std::string& args, const test_support::TempDir& dir) {
  return test_support::RunCli(SVOLOD_BIN, args, dir);
}

#define REQUIRE_DATA(path) \
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "missing " << (path)

// Morton codes of every voxel of a file, recovered through its links.
std::set<std::uint64_t> VoxelCodes(const format::SvoFile& f) {
  std::set<std::uint64_t> codes;
  std::function<void(std::uint64_t, std::uint32_t, std::uint64_t)> walk =
      [&](std::uint64_t node, std::uint32_t level, std::uint64_t code) {
        if (level == f.depth()) {
          codes.insert(code);
          return;
        }
        const auto children = f.Children(node, level);
        ASSERT_TRUE(children.has_value());
        std::uint64_t child = children->first;
        for (unsigned octant = 0; octant < 8; ++octant)
          if (children->mask & (1u << octant)) walk(child++, level + 1, code << 3 | octant);
      };
  walk(0, 0, 0);
  return codes;
}

TEST(BakeCli, BunnyJsonSummaryAndAValidFile) {
  const auto ply = kData / "scanned/bunny/bun_zipper.ply";
  REQUIRE_DATA(ply);
  const test_support::TempDir dir;
  const auto out = dir.path() / "bunny.svo";
  const CliResult r = Svolod("bake " + Quote(ply) + " -o " + Quote(out) + " --vres 64 --json", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"vres", "subdiv_level", "triangles", "rays", "samples", "voxels", "time",
                          "bytes", "bytes_per_voxel", "brdf"})
    EXPECT_TRUE(j.contains(key)) << key;
  for (const char* key : {"load_s", "tessellate_s", "bvh_s", "rays_s", "filter_s", "write_s"})
    EXPECT_GE(j["time"][key].get<double>(), 0.0) << key;
  EXPECT_EQ(j["vres"], 64);
  EXPECT_EQ(j["triangles"], 69451);  // a dense triangle scan needs no subdivision at vres 64
  EXPECT_EQ(j["subdiv_level"], 0);
  EXPECT_GT(j["voxels"].get<int>(), 3000);
  EXPECT_EQ(j["bytes_per_voxel"]["geometry"], 6.0);  // format 2.0's records
  EXPECT_EQ(j["bytes_per_voxel"]["normals"], 1.0);
  // The job's peak holds at least its tessellated mesh and samples (a farm job sizes its memory
  // request from it).
  EXPECT_GT(j["peak_rss_bytes"].get<std::uint64_t>(),
            j["mesh_bytes"].get<std::uint64_t>() + j["sample_bytes"].get<std::uint64_t>());
  const format::SvoFile f = format::SvoFile::Open(out);
  EXPECT_NO_THROW(f.Verify());
  EXPECT_EQ(f.header().voxel_count, j["voxels"].get<std::uint64_t>());
  const auto meta = nlohmann::json::parse(f.Metadata());
  EXPECT_EQ(meta["bake"]["vres"], 64);
  EXPECT_EQ(meta["source"]["hash"].get<std::string>().size(), 16u);
}

TEST(BakeCli, ByteIdenticalOnOneAndTwoThreads) {
  const auto mesh = kData / "subd/opensubdiv/catmark_pawn.obj";
  REQUIRE_DATA(mesh);
  const test_support::TempDir dir;
  const auto a = dir.path() / "a.svo", b = dir.path() / "b.svo";
  const std::string common = " --vres 64 --distribution ellipse";
  ASSERT_EQ(
      Svolod("bake " + Quote(mesh) + " -o " + Quote(a) + common + " --threads 1", dir).exit_code,
      0);
  ASSERT_EQ(
      Svolod("bake " + Quote(mesh) + " -o " + Quote(b) + common + " --threads 2", dir).exit_code,
      0);
  EXPECT_EQ(test_support::ReadFile(a), test_support::ReadFile(b));
}

TEST(BakeCli, DracoAndPlyBunnyGiveMatchingOccupancy) {
  const auto ply = kData / "scanned/bunny/bun_zipper.ply";
  const auto drc = kData / "draco/bunny_gltf.drc";
  REQUIRE_DATA(ply);
  REQUIRE_DATA(drc);
  const test_support::TempDir dir;
  const auto a = dir.path() / "ply.svo", b = dir.path() / "drc.svo";
  ASSERT_EQ(Svolod("bake " + Quote(ply) + " -o " + Quote(a) + " --vres 64", dir).exit_code, 0);
  const CliResult r = Svolod("bake " + Quote(drc) + " -o " + Quote(b) + " --vres 64", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto ca = VoxelCodes(format::SvoFile::Open(a)), cb = VoxelCodes(format::SvoFile::Open(b));
  std::size_t common = 0;
  for (std::uint64_t c : ca) common += cb.count(c);
  const double jaccard =
      static_cast<double>(common) / static_cast<double>(ca.size() + cb.size() - common);
  EXPECT_GT(jaccard, 0.9) << ca.size() << " vs " << cb.size();
  test_support::RecordFigure("occupancy_jaccard", jaccard);
}

TEST(BakeCli, OpenSubdivRegressionCagesWithCreasesTessellate) {
  for (const char* name : {"catmark_cube_creases1.obj", "catmark_torus.obj", "catmark_car.obj",
                           "catmark_nonquads.obj"}) {
    const auto mesh = kData / "subd/opensubdiv" / name;
    REQUIRE_DATA(mesh);
    const test_support::TempDir dir;
    const auto out = dir.path() / "cage.svo";
    const CliResult r =
        Svolod("bake " + Quote(mesh) + " -o " + Quote(out) + " --vres 64 --json", dir);
    ASSERT_EQ(r.exit_code, 0) << name << ": " << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_GT(j["subdiv_level"].get<int>(), 0) << name;  // a coarse cage gets subdivided
    EXPECT_EQ(j["subdiv_scheme"], "catmull-clark") << name;
    EXPECT_GT(j["voxels"].get<int>(), 100) << name;
    EXPECT_NO_THROW(format::SvoFile::Open(out).Verify()) << name;
  }
}

TEST(BakeCli, TexturesAndDisplacementReachTheVoxels) {
  const auto suzanne = kData / "pbr/Suzanne/Suzanne.gltf";
  const auto cage = kData / "subd/opensubdiv/catmark_torus.obj";
  const auto height = kData / "textures/polyhaven_square_floor/displacement.png";
  REQUIRE_DATA(suzanne);
  REQUIRE_DATA(cage);
  REQUIRE_DATA(height);
  const test_support::TempDir dir;
  // A base-colour texture gives many distinct BRDF sets; a constant material gives one.
  const auto textured = dir.path() / "suzanne.svo";
  CliResult r =
      Svolod("bake " + Quote(suzanne) + " -o " + Quote(textured) + " --vres 64 --json", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_GT(nlohmann::json::parse(r.out)["brdf"]["entries"].get<int>(), 100);
  // Displacement pushes the surface out: the bounds grow by about the displacement.
  const auto plain = dir.path() / "plain.svo", displaced = dir.path() / "displaced.svo";
  ASSERT_EQ(Svolod("bake " + Quote(cage) + " -o " + Quote(plain) + " --vres 64", dir).exit_code, 0);
  r = Svolod("bake " + Quote(cage) + " -o " + Quote(displaced) + " --vres 64 --displace " +
                 Quote(height) + " --displace-scale 0.2 --displace-bias 0.1",
             dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto a = format::SvoFile::Open(plain).header(),
             b = format::SvoFile::Open(displaced).header();
  EXPECT_GT(b.bbox_max.x - b.bbox_min.x, a.bbox_max.x - a.bbox_min.x + 0.15f);
  EXPECT_LT(b.bbox_max.x - b.bbox_min.x, a.bbox_max.x - a.bbox_min.x + 0.65f);
  const auto meta = nlohmann::json::parse(format::SvoFile::Open(displaced).Metadata());
  EXPECT_EQ(meta["bake"]["displace"]["scale"], 0.2f);
}

// Exit code, exactly one line on stderr, naming `names`, and no output file left behind.
void ExpectRefused(const std::string& args, int code, const std::string& names,
                   const std::filesystem::path& out, const test_support::TempDir& dir) {
  const CliResult r = Svolod(args, dir);
  EXPECT_EQ(r.exit_code, code) << args << "\n" << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(names), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out)) << args;
  for (const auto& e : std::filesystem::directory_iterator(out.parent_path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

TEST(BakeCli, BadInputIsRefusedCleanly) {
  const test_support::TempDir dir;
  const auto out = dir.path() / "out" / "x.svo";
  std::filesystem::create_directories(out.parent_path());
  ExpectRefused("bake " + Quote(dir.path() / "missing.obj") + " -o " + Quote(out), 2, "missing.obj",
                out, dir);
  const auto garbage = dir.path() / "garbage.ply";
  std::ofstream(garbage) << "this is not a ply file\n";
  ExpectRefused("bake " + Quote(garbage) + " -o " + Quote(out), 2, "garbage.ply", out, dir);
  const auto cloud = kData / "draco/pc_color.drc";
  if (std::filesystem::exists(cloud))
    ExpectRefused("bake " + Quote(cloud) + " -o " + Quote(out), 2, "point cloud", out, dir);
  // Three quads sharing one edge: non-manifold, refused unless allowed.
  const auto fin = dir.path() / "fin.obj";
  std::ofstream(fin) << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 1 -1 0\nv 0 -1 0\nv 0 0 1\nv 1 0 1\n"
                        "f 1 2 3 4\nf 2 1 6 5\nf 1 2 8 7\n";
  ExpectRefused("bake " + Quote(fin) + " -o " + Quote(out), 2, "non-manifold", out, dir);
  EXPECT_EQ(
      Svolod("bake " + Quote(fin) + " -o " + Quote(out) + " --allow-nonmanifold", dir).exit_code,
      0);
  std::filesystem::remove(out);
  ExpectRefused("bake " + Quote(fin) + " -o " + Quote(out) + " --vres 0", 2, "vres", out, dir);
  // A material whose texture is missing: one line naming the mesh (OpenImageIO's own message
  // has two lines).
  const auto textured = dir.path() / "textured.obj";
  std::ofstream(dir.path() / "textured.mtl") << "newmtl a\nKd 0.5 0.2 0.1\nmap_Kd gone.png\n";
  std::ofstream(textured) << "mtllib textured.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nvt 1 0\n"
                             "vt 1 1\nusemtl a\nf 1/1 2/2 3/3\n";
  ExpectRefused("bake " + Quote(textured) + " -o " + Quote(out), 2, "textured.obj", out, dir);
  ExpectRefused("bake " + Quote(fin) + " -o " + Quote(out) + " --subdiv many", 2, "subdiv", out,
                dir);
  ExpectRefused(
      "bake " + Quote(fin) + " -o " + Quote(out) + " --material " + Quote(dir.path() / "none.json"),
      2, "none.json", out, dir);
}

// Values float rays cannot resolve, which Embree asserted on (the process aborted): refused
// with exit 2 and one line naming where the value is.
TEST(HostileInput, ValuesFloatRaysCannotResolveAreRefused) {
  const test_support::TempDir dir;
  const auto out = dir.path() / "out" / "x.exr";
  std::filesystem::create_directories(out.parent_path());
  const auto svo_out = dir.path() / "out" / "x.svo";
  for (const char* coordinate : {"1e19", "1e30", "3e38", "-1e16"}) {
    const auto far = dir.path() / "far.obj";
    std::ofstream(far) << "v " << coordinate << " 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    ExpectRefused("bake " + Quote(far) + " -o " + Quote(svo_out) + " --vres 32", 2,
                  "far.obj: line 1: vertex coordinate", svo_out, dir);
    ExpectRefused("render " + Quote(far) + " -o " + Quote(out), 2, "far.obj: line 1", out, dir);
    // Every format, through the import's own check.
    const auto ply = dir.path() / "far.ply";
    std::ofstream(ply) << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                          "property float y\nproperty float z\nelement face 1\n"
                          "property list uchar int vertex_indices\nend_header\n"
                       << coordinate << " 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    ExpectRefused("bake " + Quote(ply) + " -o " + Quote(svo_out) + " --vres 32", 2,
                  "far.ply: ", svo_out, dir);
  }
  const auto tri = dir.path() / "tri.obj";
  std::ofstream(tri) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  const auto scene = [&](const std::string& node) {
    const auto path = dir.path() / "scene.json";
    std::ofstream(path) << R"({"svolod_scene": 1, "meshes": [{"name": "t", "path": "tri.obj"}],
      "nodes": [{"name": "n", "mesh": "t", )"
                        << node << "}]}";
    return path;
  };
  ExpectRefused("render " + Quote(scene(R"("translate": [1e30, 0, 0])")) + " -o " + Quote(out), 2,
                "node 'n'", out, dir);
  ExpectRefused("render " + Quote(scene(R"("scale": [1e20, 1e20, 1e20])")) + " -o " + Quote(out), 2,
                "node 'n'", out, dir);
  ExpectRefused("render " + Quote(scene(R"("scale": [0, 0, 0])")) + " -o " + Quote(out), 2,
                "singular", out, dir);
  const std::string mesh_render = "render " + Quote(tri) + " -o " + Quote(out) + " --spp 1 ";
  for (const char* camera :
       {"nan,0,5,0,0,0,0,1,0,40", "0,0,0,0,0,0,0,1,0,40", "0,0,5,0,0,0,0,0,0,40",
        "0,0,5,0,0,0,0,0,1,40", "0,0,5,0,0,0,0,1,0,inf", "0,0,5,0,0,0,0,1,0,0"})
    ExpectRefused(mesh_render + "--camera " + camera, 2, "--camera: ", out, dir);
  ExpectRefused(mesh_render + "--aperture 1e30", 2, "aperture", out, dir);
  for (const char* bad :
       {"--env-color nan,1,1", "--env-color -1,-1,-1", "--sun 0,0,0,1,1,1", "--sun 0,1,0,inf,1,1"})
    ExpectRefused(mesh_render + bad, 2, bad[2] == 'e' ? "--env-color" : "--sun", out, dir);
  ExpectRefused(
      "render " + Quote(scene("\"translate\": [0, 0, 0]")) + " -o " + Quote(out) + " --vmax 1e12",
      2, "--vmax", out, dir);
  // A scene path that is a directory (the stream read failed with basic_filebuf::underflow).
  std::filesystem::create_directory(dir.path() / "dir.json");
  ExpectRefused("render " + Quote(dir.path() / "dir.json") + " -o " + Quote(out), 2,
                "dir.json: not a regular file", out, dir);
}

// A face of 10,000 vertices crashed OpenSubdiv's limit evaluation: refused for subdivision, and
// at level 0 (the triangles as given, nothing subdivided) baked without a warning.
TEST(HostileInput, AFaceTooLargeToSubdivide) {
  const test_support::TempDir dir;
  const auto disc = dir.path() / "disc.obj";
  {
    std::ofstream out(disc);
    for (int i = 0; i < 10000; ++i)
      out << "v " << std::cos(i * 2 * M_PI / 10000) << " " << std::sin(i * 2 * M_PI / 10000)
          << " 0\n";
    out << "f";
    for (int i = 1; i <= 10000; ++i) out << " " << i;
    out << "\n";
  }
  const auto out = dir.path() / "out" / "disc.svo";
  std::filesystem::create_directories(out.parent_path());
  ExpectRefused("bake " + Quote(disc) + " -o " + Quote(out) + " --vres 32 --subdiv 1", 2,
                "face 0 has 10000 vertices", out, dir);
  const CliResult r =
      Svolod("bake " + Quote(disc) + " -o " + Quote(out) + " --vres 32 --subdiv 0", dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
  EXPECT_GT(std::filesystem::file_size(out), 0u);
}

// CRC-32 (ISO 3309, as PNG chunks use it).
std::uint32_t Crc32(const std::string& bytes) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (const char ch : bytes) {
    crc ^= static_cast<unsigned char>(ch);
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

// Sizes no machine here affords are refused at once (they threw bad_alloc after seconds, or ran
// on): checked against what the process may use before any work.
TEST(HostileInput, SizesTheMachineCannotAffordAreRefusedAtOnce) {
  const test_support::TempDir dir;
  const auto out = dir.path() / "out" / "x.exr";
  const auto svo = dir.path() / "out" / "x.svo";
  std::filesystem::create_directories(out.parent_path());
  const auto tri = dir.path() / "tri.obj";
  std::ofstream(tri) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  const auto start = std::chrono::steady_clock::now();
  ExpectRefused("render " + Quote(tri) + " -o " + Quote(out) + " --width 100000 --height 100000", 2,
                "image needs", out, dir);
  ExpectRefused("render " + Quote(tri) + " -o " + Quote(out) + " --spp 2147483647", 2, "--spp", out,
                dir);
  for (const char* vres : {"16384", "65536"})
    ExpectRefused("bake " + Quote(tri) + " -o " + Quote(svo) + " --vres " + vres, 2, "rays", svo,
                  dir);
  ExpectRefused("bake " + Quote(tri) + " -o " + Quote(svo) + " --vres 1000000", 2, "vres", svo,
                dir);
  ExpectRefused("bake " + Quote(tri) + " -o " + Quote(svo) + " --samples-per-voxel 1000000000", 2,
                "--samples-per-voxel", svo, dir);
  // A 60000 x 60000 PNG of a few bytes: its header alone.
  const auto be32 = [](std::uint32_t v) {
    return std::string{static_cast<char>(v >> 24), static_cast<char>(v >> 16),
                       static_cast<char>(v >> 8), static_cast<char>(v)};
  };
  const std::string ihdr = "IHDR" + be32(60000) + be32(60000) + std::string("\x08\x02\0\0\0", 5);
  const std::string idat = "IDAT" + std::string("\x78\x9c\x03\x00\x00\x00\x00\x01", 8);
  const std::string png = std::string("\x89PNG\r\n\x1a\n", 8) + be32(13) + ihdr +
                          be32(Crc32(ihdr)) + be32(8) + idat + be32(Crc32(idat)) + be32(0) +
                          "IEND" + be32(Crc32("IEND"));
  const auto huge = dir.path() / "huge.png";
  std::ofstream(huge, std::ios::binary) << png;
  const CliResult r = Svolod("compare " + Quote(huge) + " " + Quote(huge), dir);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("huge.png: a 60000x60000 image needs"), std::string::npos) << r.err;
  // All of it at once: well under the seconds each took before.
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 30);
}

// compare: an image with NaN or infinite pixels has no error to report.
TEST(HostileInput, CompareRefusesNonFinitePixels) {
  const test_support::TempDir dir;
  const auto write = [&](const std::string& name, float value) {
    const auto path = dir.path() / name;
    auto image = OIIO::ImageOutput::create(path.string());
    const std::vector<float> rgb(4 * 4 * 3, value);
    EXPECT_TRUE(image->open(path.string(), OIIO::ImageSpec(4, 4, 3, OIIO::TypeDesc::FLOAT)));
    EXPECT_TRUE(image->write_image(OIIO::TypeDesc::FLOAT, rgb.data()));
    EXPECT_TRUE(image->close());
    return path;
  };
  const auto good = write("good.exr", 0.5f);
  for (const float bad : {std::numeric_limits<float>::infinity(), std::nanf("")}) {
    const auto path = write("bad.exr", bad);
    const CliResult r = Svolod("compare " + Quote(path) + " " + Quote(good), dir);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find("bad.exr: holds NaN or infinite pixels"), std::string::npos) << r.err;
  }
}

TEST(RenderCli, WritesExrPngAndStatsAndRefusesBadInput) {
  const auto cage =
      std::filesystem::path(SVOLOD_SOURCE_DIR) / "pipeline_examples/assets/rounded_box.obj";
  const test_support::TempDir dir;
  const auto svo = dir.path() / "box.svo";
  ASSERT_EQ(Svolod("bake " + Quote(cage) + " -o " + Quote(svo) + " --vres 32", dir).exit_code, 0);
  const auto exr = dir.path() / "img.exr", stats = dir.path() / "stats.json";
  const CliResult r = Svolod("render " + Quote(svo) + " " + Quote(cage) + " -o " + Quote(exr) +
                                 " --width 32 --height 24 --spp 2 --stats-json " + Quote(stats),
                             dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(exr));
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "img.png"));
  std::ifstream stats_file(stats);
  const auto j = nlohmann::json::parse(stats_file);
  EXPECT_GT(j["rays"].get<std::uint64_t>(), 32u * 24 * 2);
  for (const char* key : {"load_s", "bake_s", "render_s", "total_s"})
    EXPECT_TRUE(j["time"].contains(key));
  for (const char* key : {"triangle_bytes", "svo_bytes", "material_bytes", "peak_rss_bytes"})
    EXPECT_TRUE(j["memory"].contains(key)) << key;
  // The file is split into geometry and its BRDF table (material, with the cage's material
  // table on top here), as in the paper's Table 2.
  const auto svo_bytes = j["memory"]["svo_bytes"].get<std::uint64_t>();
  EXPECT_LT(svo_bytes, std::filesystem::file_size(svo));
  EXPECT_GE(svo_bytes + j["memory"]["material_bytes"].get<std::uint64_t>(),
            std::filesystem::file_size(svo));
  EXPECT_GT(j["memory"]["triangle_bytes"].get<std::uint64_t>(), 0u);  // includes Embree's BVH
  EXPECT_EQ(j["lod"]["groups"], 1);
  // Bad input: one line naming the problem, exit 2, no image.
  const auto missing = dir.path() / "missing.svo";
  const auto bad_out = dir.path() / "bad.exr";
  CliResult bad = Svolod("render " + Quote(missing) + " -o " + Quote(bad_out), dir);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("missing.svo"), std::string::npos) << bad.err;
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
  bad = Svolod("render " + Quote(svo) + " -o " + Quote(bad_out) + " --camera 1,2,3", dir);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(bad_out));
}

// Outputs never destroy inputs or what is not a regular file: refused with exit 2 before any
// work, the file untouched.
TEST(OutputPaths, AnOutputThatIsAnInputOrNotARegularFileIsRefused) {
  const test_support::TempDir dir;
  const auto mesh = dir.path() / "m.obj";
  const std::string cube =
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
      "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 3 4 8 7\nf 1 5 8 4\nf 2 3 7 6\n";
  std::ofstream(mesh) << cube;
  const auto expect_refused = [&](const std::string& args, const std::string& what) {
    const CliResult r = Svolod(args, dir);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(what), std::string::npos) << args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  };
  expect_refused("bake " + Quote(mesh) + " -o " + Quote(mesh) + " --vres 8", "is the input");
  // Through another spelling of the same path.
  expect_refused("bake " + Quote(mesh) + " -o " + Quote(dir.path() / "." / "m.obj") + " --vres 8",
                 "is the input");
  std::ifstream in(mesh);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), cube);

  const auto fifo = dir.path() / "fifo.svo";
  ASSERT_EQ(std::system(("mkfifo " + Quote(fifo)).c_str()), 0);
  expect_refused("bake " + Quote(mesh) + " -o " + Quote(fifo) + " --vres 8", "not a regular file");
  EXPECT_TRUE(std::filesystem::is_fifo(fifo));
  std::filesystem::create_directory(dir.path() / "dir.exr");
  expect_refused("render " + Quote(mesh) + " -o " + Quote(dir.path() / "dir.exr") + " --spp 1",
                 "not a regular file");
  expect_refused("render " + Quote(mesh) + " -o " + Quote(dir.path() / "img.exr") +
                     " --spp 1 --stats-json " + Quote(mesh),
                 "is the input");
  // An output without an image format fails before the render, not after it.
  expect_refused("render " + Quote(mesh) + " -o " + Quote(dir.path() / "out") + " --spp 1",
                 "no image writer");
  ASSERT_EQ(Svolod("render " + Quote(mesh) + " -o " + Quote(dir.path() / "a.exr") +
                       " --spp 1 --width 8 --height 8",
                   dir)
                .exit_code,
            0);
  const auto a = dir.path() / "a.exr";
  // An output that fails at the end (a --stats-json in a missing directory): exit 3, and none of
  // the outputs nor their temporaries is left behind.
  const auto staged = dir.path() / "staged";
  std::filesystem::create_directory(staged);
  const CliResult failed = Svolod("render " + Quote(mesh) + " -o " + Quote(staged / "b.exr") +
                                      " --spp 1 --width 8 --height 8 --stats-json " +
                                      Quote(dir.path() / "no" / "s.json"),
                                  dir);
  EXPECT_EQ(failed.exit_code, 3) << failed.err;
  EXPECT_NE(failed.err.find("s.json"), std::string::npos) << failed.err;
  EXPECT_TRUE(std::filesystem::is_empty(staged));
  const auto before = std::filesystem::file_size(a);
  expect_refused("compare " + Quote(a) + " " + Quote(a) + " --diff " + Quote(a), "is the input");
  EXPECT_EQ(std::filesystem::file_size(a), before);
}

TEST(BakeCli, UnwritableOutputIsAnIoError) {
  const auto ply = kData / "scanned/lucy/lucy_15k.ply";
  REQUIRE_DATA(ply);
  const test_support::TempDir dir;
  const CliResult r = Svolod(
      "bake " + Quote(ply) + " -o " + Quote(dir.path() / "no/such/dir/x.svo") + " --vres 16", dir);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("no/such/dir"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace svolod
