// `svolod bake` end to end, as a farm job runs it: real meshes from ../shared/data, the JSON
// summary, byte-identical output for any thread count, matching occupancy for the same model
// from two formats, creased subdivision cages, and every kind of bad input with its exit code.
#include <gtest/gtest.h>

#include <bit>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <set>

#include "support/cli.h"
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
  EXPECT_EQ(j["bytes_per_voxel"]["geometry"], 10.0);
  EXPECT_EQ(j["bytes_per_voxel"]["normals"], 2.0);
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
  RecordProperty("occupancy_jaccard", std::to_string(jaccard));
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
