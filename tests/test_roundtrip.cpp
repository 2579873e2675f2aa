// Writer -> reader round trips of synthetic octrees, through memory and through the file system.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>

#include <bit>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>

#include "support/figures.h"
#include "support/file_bytes.h"
#include "support/random_octree.h"
#include "svolod/format/atomic_file.h"
#include "svolod/format/error.h"
#include "svolod/format/reader.h"
#include "svolod/format/writer.h"

namespace svolod::format {
namespace {

using test_support::MakeRandomOctree;
using test_support::RandomOctree;
using test_support::RandomOctreeOptions;

// Descends by Morton code, as a renderer's point query would.
std::optional<std::uint64_t> FindVoxel(const SvoFile& f, std::uint64_t code) {
  std::uint64_t node = 0;
  for (std::uint32_t level = 0; level < f.depth(); ++level) {
    const auto children = f.Children(node, level);
    if (!children) return std::nullopt;
    const unsigned octant = (code >> (3 * (f.depth() - 1 - level))) & 7u;
    if (!(children->mask & (1u << octant))) return std::nullopt;
    node = children->first + static_cast<unsigned>(std::popcount(static_cast<std::uint8_t>(
                                 children->mask & ((1u << octant) - 1u))));
  }
  return node;
}

void ExpectSameRecords(const SvoFile& f, const RandomOctree& t) {
  const std::uint64_t n = t.topology.inner_node_count();
  const Distribution d = t.options.distribution;
  for (std::size_t v = 0; v < t.codes.size(); ++v) {
    const auto node = FindVoxel(f, t.codes[v]);
    ASSERT_TRUE(node.has_value());
    ASSERT_EQ(*node, n + v);
    const GeometryRecord g = *f.Geometry(*node);
    EXPECT_EQ(g.plane_near, t.geometry[v].plane_near);
    EXPECT_EQ(g.plane_far, t.geometry[v].plane_far);
    EXPECT_EQ(g.normal, t.geometry[v].normal);
    EXPECT_EQ(g.brdf_index, t.geometry[v].brdf_index);
    const NormalParams p = *f.Normal(*node);
    if (d == Distribution::kVmf) {
      EXPECT_EQ(p[0], DecodeKappa(EncodeKappa(t.normals[v][0])));
    } else {
      for (std::size_t k = 0; k < DistributionParamCount(d); ++k)
        EXPECT_NEAR(p[k], t.normals[v][k], std::abs(t.normals[v][k]) * std::exp2(-11.0f) + 1e-7f);
    }
  }
  for (std::uint64_t i = 0; i < n; ++i) {
    if (t.inner_geometry.empty()) {
      EXPECT_FALSE(f.Geometry(i).has_value());
    } else {
      EXPECT_EQ(f.Geometry(i)->normal, t.inner_geometry[i].normal);
      EXPECT_EQ(f.Normal(i)->at(0), d == Distribution::kVmf
                                        ? DecodeKappa(EncodeKappa(t.inner_normals[i][0]))
                                        : DecodeHalf(EncodeHalf(t.inner_normals[i][0])));
    }
  }
  for (std::size_t b = 0; b < t.brdf.size(); ++b) {
    const DisneyParams p = *f.Brdf(static_cast<std::uint32_t>(b));
    EXPECT_NEAR(p.base_color[1], t.brdf[b].base_color[1], std::exp2(-11.0f));
    EXPECT_NEAR(p.roughness, t.brdf[b].roughness, std::exp2(-11.0f));
    EXPECT_NEAR(p.clearcoat_gloss, t.brdf[b].clearcoat_gloss, 0.5f / 255 + 1e-6f);
  }
  EXPECT_FALSE(f.Brdf(static_cast<std::uint32_t>(t.brdf.size())).has_value());
  EXPECT_FALSE(f.Geometry(f.node_count()).has_value());
}

class RoundTrip : public ::testing::TestWithParam<std::tuple<Distribution, bool>> {};

TEST_P(RoundTrip, MemoryImageVerifiesAndMatches) {
  RandomOctreeOptions o;
  o.distribution = std::get<0>(GetParam());
  o.inner_attributes = std::get<1>(GetParam());
  o.depth = 6;
  o.voxels = 3000;
  const RandomOctree t = MakeRandomOctree(o);
  const auto bytes = SerializeSvo(t.contents());
  const SvoFile f = SvoFile::FromBytes(bytes, "memory.svo");
  EXPECT_NO_THROW(f.Verify());
  const SvoHeader& h = f.header();
  EXPECT_EQ(h.version_major, kVersionMajor);
  EXPECT_EQ(h.vres, 64u);
  EXPECT_EQ(h.distribution, o.distribution);
  EXPECT_EQ(h.has_inner_attributes(), o.inner_attributes);
  EXPECT_EQ(h.voxel_count, t.codes.size());
  EXPECT_EQ(h.inner_node_count, t.topology.inner_node_count());
  EXPECT_EQ(h.root_size, 2.0f);
  EXPECT_EQ(f.Metadata(), o.metadata);
  for (const SectionInfo& s : f.sections()) EXPECT_EQ(s.offset % kSectionAlignment, 0u);
  ExpectSameRecords(f, t);
  // Empty space is empty.
  const std::uint64_t missing = t.codes.back() + 1;
  if (missing < (std::uint64_t{1} << 18)) {
    EXPECT_FALSE(FindVoxel(f, missing).has_value());
  }
}

INSTANTIATE_TEST_SUITE_P(AllDistributions, RoundTrip,
                         ::testing::Combine(::testing::Values(Distribution::kVmf,
                                                              Distribution::kEllipse,
                                                              Distribution::kGauss),
                                            ::testing::Bool()),
                         [](const auto& param_info) {
                           return std::string(DistributionName(std::get<0>(param_info.param))) +
                                  (std::get<1>(param_info.param) ? "_inner" : "_leaves");
                         });

TEST(RoundTripEdge, EmptyAndSingleVoxel) {
  RandomOctreeOptions o;
  o.voxels = 0;
  o.brdf_entries = 1;
  const RandomOctree empty = MakeRandomOctree(o);
  const auto bytes = SerializeSvo(empty.contents());
  const SvoFile f = SvoFile::FromBytes(bytes, "empty.svo");
  EXPECT_NO_THROW(f.Verify());
  EXPECT_EQ(f.node_count(), 0u);
  EXPECT_FALSE(FindVoxel(f, 0).has_value());

  o.voxels = 1;
  o.depth = 0;
  const RandomOctree one = MakeRandomOctree(o);
  const auto one_bytes = SerializeSvo(one.contents());
  const SvoFile g = SvoFile::FromBytes(one_bytes, "one.svo");
  EXPECT_NO_THROW(g.Verify());
  EXPECT_EQ(g.node_count(), 1u);
  EXPECT_EQ(FindVoxel(g, 0), 0u);
}

TEST(RoundTripEdge, DeterministicBytes) {
  RandomOctreeOptions o;
  o.distribution = Distribution::kEllipse;
  const auto a = SerializeSvo(MakeRandomOctree(o).contents());
  const auto b = SerializeSvo(MakeRandomOctree(o).contents());
  EXPECT_EQ(a, b);
}

TEST(RoundTripEdge, WriterRejectsInconsistentInput) {
  RandomOctree t = MakeRandomOctree({});
  SvoContents c = t.contents();
  c.geometry = c.geometry.first(c.geometry.size() - 1);
  EXPECT_THROW(SerializeSvo(c), std::invalid_argument);
  t.geometry[0].brdf_index = 60000;
  EXPECT_THROW(SerializeSvo(t.contents()), std::invalid_argument);
}

TEST(FileRoundTrip, ManyBlocksThroughMmapAndNoTemporaryLeftBehind) {
  RandomOctreeOptions o;
  o.depth = 9;
  o.voxels = 400000;  // > 65,536 inner nodes: links cross NODE_BLOCKS bases
  o.distribution = Distribution::kGauss;
  const RandomOctree t = MakeRandomOctree(o);
  ASSERT_GT(t.topology.inner_node_count(), 2 * kNodeBlockSize);
  const test_support::TempDir dir;
  const auto path = dir.path() / "big.svo";
  WriteSvo(path, t.contents());
  const SvoFile f = SvoFile::Open(path);
  EXPECT_NO_THROW(f.Verify());
  ExpectSameRecords(f, t);
  std::size_t entries = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) {
    (void)e;
    ++entries;
  }
  EXPECT_EQ(entries, 1u);
  // Overwriting replaces atomically and the old mapping stays valid.
  WriteSvo(path, MakeRandomOctree({}).contents());
  EXPECT_NO_THROW(f.Verify());
  EXPECT_EQ(SvoFile::Open(path).header().vres, 32u);
}

// A hint (Durability::kHint: no fsync) is written whole and atomically all the same: it replaces
// the old content and leaves no temporary.
TEST(FileRoundTrip, HintsAreWrittenWholeAndReplaceTheOldContent) {
  const test_support::TempDir dir;
  const auto path = dir.path() / "k.verified";
  WriteFileAtomically(path, std::string(5000, 'a'), Durability::kHint);
  WriteFileAtomically(path, "svolod verified 1\n", Durability::kHint);
  std::ifstream in(path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "svolod verified 1\n");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()),
                          std::filesystem::directory_iterator()),
            1);
}

TEST(FileRoundTrip, WriteIntoMissingDirectoryIsAnIoError) {
  const test_support::TempDir dir;
  EXPECT_THROW(WriteSvo(dir.path() / "no" / "such" / "x.svo", MakeRandomOctree({}).contents()),
               IoError);
}

// Interrupted writes: SIGTERM (and SIGINT, SIGHUP) remove the temporary being written; one that
// SIGKILL left behind (its process gone) is removed by the next process writing into its
// directory, while a live writer's is left alone.
TEST(FileRoundTrip, SignalsRemoveTheTemporaryAndStaleOnesAreCleanedUp) {
  const test_support::TempDir dir;
  const auto temporary = dir.path() / ".x.svo.tmp.test";
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    std::ofstream(temporary) << "partial";
    RemoveTemporariesOnSignals();
    TrackTemporary(temporary);
    raise(SIGTERM);
    _exit(0);  // not reached
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM);  // ends as the signal would
  EXPECT_FALSE(std::filesystem::exists(temporary));

  char host[256] = {};
  gethostname(host, sizeof host - 1);
  std::string host_name = host;
  for (char& c : host_name)
    if (c == '.' || c == '/') c = '_';
  // A pid that no process has: a child that has been reaped.
  const pid_t gone = fork();
  if (gone == 0) _exit(0);
  waitpid(gone, nullptr, 0);
  const auto stale =
      dir.path() / (".x.svo.tmp." + host_name + "." + std::to_string(gone) + ".AbCdEf");
  const auto live =
      dir.path() / (".x.svo.tmp." + host_name + "." + std::to_string(getpid()) + ".GhIjKl");
  std::ofstream(stale) << "left by SIGKILL";
  std::ofstream(live) << "being written";
  WriteSvo(dir.path() / "x.svo", MakeRandomOctree({}).contents());
  EXPECT_FALSE(std::filesystem::exists(stale));
  EXPECT_TRUE(std::filesystem::exists(live));
  EXPECT_NO_THROW(SvoFile::Open(dir.path() / "x.svo").Verify());
}

// Resident bytes of the mapping that contains `address`, from /proc/self/smaps: the pages this
// process has actually touched (or the kernel mapped around a touch).
std::uint64_t ResidentBytes(const void* address) {
  std::ifstream smaps("/proc/self/smaps");
  const auto target = reinterpret_cast<std::uintptr_t>(address);
  std::string line;
  bool in_mapping = false;
  while (std::getline(smaps, line)) {
    unsigned long long lo = 0, hi = 0;
    if (std::sscanf(line.c_str(), "%llx-%llx ", &lo, &hi) == 2 && line.find(':') > 8) {
      in_mapping = target >= lo && target < hi;
    } else if (in_mapping && line.rfind("Rss:", 0) == 0) {
      return std::stoull(line.substr(4)) * 1024;
    }
  }
  return 0;
}

TEST(Mapping, OpeningALargeFileTouchesOnlyAFewPages) {
  RandomOctreeOptions o;
  o.depth = 9;
  o.voxels = 1500000;
  o.distribution = Distribution::kGauss;
  const RandomOctree t = MakeRandomOctree(o);
  const test_support::TempDir dir;
  const auto path = dir.path() / "large.svo";
  WriteSvo(path, t.contents());
  const auto size = std::filesystem::file_size(path);
  ASSERT_GT(size, 40u << 20);
  const SvoFile f = SvoFile::Open(path);
  const void* mapped = f.SectionBytes(f.sections()[0]).data();
  const std::uint64_t on_open = ResidentBytes(mapped);
  EXPECT_LT(on_open, size / 20) << "resident after open, of " << size;
  f.Verify();  // reads everything: now the mapping is resident
  const std::uint64_t on_verify = ResidentBytes(mapped);
  EXPECT_GT(on_verify, size / 2);
  test_support::RecordFigure("file_bytes", size);
  test_support::RecordFigure("resident_after_open", on_open);
  test_support::RecordFigure("resident_after_verify", on_verify);
}

// spec.h's named offsets are SPEC.md's: each table row "| offset | type | name |" of the header,
// the section table and the geometry record gives the offset spec.h names the field by.
std::map<std::string, std::size_t> SpecTableOffsets(const std::string& heading) {
  std::ifstream spec(std::string(SVOLOD_SOURCE_DIR) + "/format/SPEC.md");
  EXPECT_TRUE(spec) << "format/SPEC.md";
  std::map<std::string, std::size_t> offsets;
  bool inside = false;
  for (std::string line; std::getline(spec, line);) {
    if (line.rfind("#", 0) == 0) inside = line.find(heading) != std::string::npos;
    unsigned offset = 0;
    char type[32], name[64];
    if (inside && std::sscanf(line.c_str(), "| %u | %31s | %63s |", &offset, type, name) == 3)
      offsets[name] = offset;
  }
  return offsets;
}

TEST(SpecOffsets, SpecHNamesTheOffsetsOfSpecMd) {
  const auto header = SpecTableOffsets("## Header");
  namespace h = header_offset;
  const std::map<std::string, std::size_t> named = {
      {"magic", h::kMagic},
      {"version_major", h::kVersionMajor},
      {"version_minor", h::kVersionMinor},
      {"header_size", h::kHeaderSize},
      {"flags", h::kFlags},
      {"section_count", h::kSectionCount},
      {"section_table_offset", h::kSectionTableOffset},
      {"bbox_min", h::kBboxMin},
      {"bbox_max", h::kBboxMax},
      {"root_min", h::kRootMin},
      {"root_size", h::kRootSize},
      {"vres", h::kVres},
      {"depth", h::kDepth},
      {"distribution", h::kDistribution},
      {"brdf_entry_size", h::kBrdfEntrySize},
      {"brdf_entry_count", h::kBrdfEntryCount},
      {"inner_node_count", h::kInnerNodeCount},
      {"voxel_count", h::kVoxelCount},
      {"file_size", h::kFileSize},
      {"header_checksum", h::kHeaderChecksum}};
  for (const auto& [name, offset] : named) {
    ASSERT_TRUE(header.count(name)) << name << " is not in SPEC.md's header table";
    EXPECT_EQ(header.at(name), offset) << name;
  }
  const auto entry = SpecTableOffsets("## Section table");
  namespace e = section_entry_offset;
  EXPECT_EQ(entry, (std::map<std::string, std::size_t>{{"kind", e::kKind},
                                                       {"reserved", 4},
                                                       {"offset", e::kOffset},
                                                       {"size", e::kSize},
                                                       {"checksum", e::kChecksum}}));
  const auto geometry = SpecTableOffsets("### GEOMETRY");
  namespace g = geometry_offset;
  EXPECT_EQ(geometry, (std::map<std::string, std::size_t>{{"plane_near", g::kPlaneNear},
                                                          {"plane_far", g::kPlaneFar},
                                                          {"normal", g::kNormal},
                                                          {"brdf_index", g::kBrdfIndex}}));
}

}  // namespace
}  // namespace svolod::format
