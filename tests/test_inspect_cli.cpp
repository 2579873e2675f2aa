// `svolod inspect` as a user runs it: text, --json keys, --verify, and one clear line with exit
// code 2 for every kind of bad input.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "support/cli.h"
#include "support/file_bytes.h"
#include "support/random_octree.h"
#include "svolod/format/records.h"
#include "svolod/format/spec.h"

namespace svolod {
namespace {

using test_support::CliResult;

CliResult Inspect(const std::string& args, const test_support::TempDir& dir) {
  return test_support::RunCli(SVOLOD_BIN, "inspect " + args, dir);
}

class InspectCli : public ::testing::Test {
 protected:
  void SetUp() override {
    file_ = dir_.path() / "ok.svo";
    format::WriteSvo(file_, test_support::MakeRandomOctree({}).contents());
    bytes_ = test_support::ReadFile(file_);
  }
  // Expects exit code 2 and exactly one line on stderr naming `path`.
  void ExpectRejected(const std::filesystem::path& path, const std::string& flags,
                      const std::string& problem) {
    const CliResult r = Inspect(flags + " '" + path.string() + "'", dir_);
    EXPECT_EQ(r.exit_code, 2) << path << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(path.string()), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(problem), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  test_support::TempDir dir_;
  std::filesystem::path file_;
  test_support::Bytes bytes_;
};

TEST_F(InspectCli, TextReportExplainsTheFile) {
  const CliResult r = Inspect("'" + file_.string() + "'", dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* needle : {"vres 32", "depth 5", "distribution vmf", "sections", "geometry",
                             "per voxel", "levels", "not verified", "svolod tests"})
    EXPECT_NE(r.out.find(needle), std::string::npos) << needle;
}

TEST_F(InspectCli, JsonHasTheDocumentedKeys) {
  const CliResult r = Inspect("--json --verify '" + file_.string() + "'", dir_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"format_version", "vres", "depth", "distribution", "voxels",
                          "inner_nodes", "brdf_entries", "levels", "bytes", "metadata"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["format_version"], "2.1");
  EXPECT_EQ(j["vres"], 32);
  EXPECT_EQ(j["verified"], true);
  for (const char* key :
       {"header", "nodes", "geometry", "normals", "brdf", "inner_attributes", "metadata", "total"})
    EXPECT_TRUE(j["bytes"].contains(key)) << key;
  EXPECT_EQ(j["bytes"]["total"], bytes_.size());
  EXPECT_EQ(j["bytes"]["geometry"], 6 * j["voxels"].get<int>());  // format 2.0: 6 B per voxel
  EXPECT_EQ(j["bytes"]["normals"], 1 * j["voxels"].get<int>());   // vMF: 1 B
  std::uint64_t voxels = 0, nodes = 0;
  for (const auto& l : j["levels"]) {
    voxels += l["voxels"].get<std::uint64_t>();
    nodes += l["nodes"].get<std::uint64_t>();
  }
  EXPECT_EQ(voxels, j["voxels"]);
  EXPECT_EQ(nodes, j["voxels"].get<std::uint64_t>() + j["inner_nodes"].get<std::uint64_t>());
  EXPECT_EQ(j["metadata"]["tool"], "svolod tests");
}

TEST_F(InspectCli, MissingFileAndDirectory) {
  ExpectRejected(dir_.path() / "missing.svo", "", "no such file");
  ExpectRejected(dir_.path(), "", "directory");
}

TEST_F(InspectCli, NotAnSvoFile) {
  const auto obj = dir_.path() / "mesh.obj";
  std::ofstream(obj) << "v 0 0 0\n";
  ExpectRejected(obj, "", "not an .svo file");
}

TEST_F(InspectCli, TruncatedFlippedAndNewer) {
  const auto truncated = dir_.path() / "truncated.svo";
  test_support::WriteFile(truncated, test_support::Bytes(bytes_.begin(), bytes_.end() - 100));
  ExpectRejected(truncated, "", "truncated");

  auto flipped_bytes = bytes_;
  flipped_bytes[flipped_bytes.size() - 3] ^= std::byte{0x10};  // in the metadata or BRDF
  const auto flipped = dir_.path() / "flipped.svo";
  test_support::WriteFile(flipped, flipped_bytes);
  ExpectRejected(flipped, "--verify", "checksum mismatch");

  auto newer_bytes = bytes_;
  format::StoreU16(newer_bytes.data() + format::header_offset::kVersionMajor,
                   format::kVersionMajor + 1);
  test_support::ResealHeader(newer_bytes);
  const auto newer = dir_.path() / "newer.svo";
  test_support::WriteFile(newer, newer_bytes);
  ExpectRejected(newer, "", "newer");
}

TEST_F(InspectCli, BadMetadataIsRejected) {
  test_support::RandomOctreeOptions o;
  o.metadata = "[1, 2";  // not a JSON object
  const auto bad = dir_.path() / "badmeta.svo";
  format::WriteSvo(bad, test_support::MakeRandomOctree(o).contents());
  ExpectRejected(bad, "", "metadata");
}

TEST_F(InspectCli, UsageErrorsExitTwo) {
  EXPECT_EQ(Inspect("", dir_).exit_code, 2);
  EXPECT_EQ(Inspect("--no-such-flag x", dir_).exit_code, 2);
}

}  // namespace
}  // namespace svolod
