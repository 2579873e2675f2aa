// Corrupted files are rejected cleanly: by open, by Verify, or (for links in unverified files) by
// traversal, which must stay in bounds. Run under the sanitizer build too.
#include <gtest/gtest.h>

#include <bit>
#include <functional>
#include <random>

#include "support/figures.h"
#include "support/file_bytes.h"
#include "support/random_octree.h"
#include "svolod/format/error.h"
#include "svolod/format/reader.h"
#include "svolod/format/writer.h"

namespace svolod::format {
namespace {

using test_support::Bytes;
using test_support::Reseal;
using test_support::ResealHeader;
using test_support::SectionEntry;
using test_support::SectionOffset;

Bytes ValidFile(Distribution d = Distribution::kEllipse) {
  test_support::RandomOctreeOptions o;
  o.depth = 4;
  o.voxels = 150;
  o.distribution = d;
  return SerializeSvo(test_support::MakeRandomOctree(o).contents());
}

// Opens and verifies; returns the error message, or "" when the file was accepted.
std::string Reject(const Bytes& bytes) {
  try {
    SvoFile::FromBytes(bytes, "bad.svo").Verify();
  } catch (const FormatError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("bad.svo: ", 0), 0u) << what;  // names the file first
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    return what;
  }
  return "";
}

// Visits every node reachable through the links, without verifying first: the traversal of an
// untrusted file. Returns the number of voxel visits; corrupted links may share children, so a
// voxel can be visited more than once, but every visited leaf must be a real voxel.
std::uint64_t WalkAll(const SvoFile& f) {
  std::uint64_t voxels = 0;
  std::function<void(std::uint64_t, std::uint32_t)> walk = [&](std::uint64_t node,
                                                               std::uint32_t level) {
    if (level == f.depth()) {
      EXPECT_TRUE(f.Geometry(node).has_value() && f.Normal(node).has_value()) << node;
      ++voxels;
      return;
    }
    (void)f.Geometry(node);
    const auto children = f.Children(node, level);
    if (!children) return;
    for (int k = 0; k < std::popcount(children->mask); ++k)
      walk(children->first + static_cast<unsigned>(k), level + 1);
  };
  if (f.node_count() > 0) walk(0, 0);
  return voxels;
}

TEST(Corruption, ValidFileIsAccepted) {
  const Bytes file = ValidFile();
  EXPECT_EQ(Reject(file), "");
  EXPECT_EQ(WalkAll(SvoFile::FromBytes(file, "ok.svo")),
            SvoFile::FromBytes(file, "ok.svo").header().voxel_count);
}

TEST(Corruption, TruncationAtEveryBoundaryAndRandomOffsets) {
  const Bytes file = ValidFile();
  std::vector<std::size_t> cuts = {0, 1, 7, 8, 9, 127, 128, 129};
  const std::uint32_t count = LoadU32(file.data() + 20);
  for (std::uint32_t i = 0; i < count; ++i) {
    const std::byte* e = file.data() + kHeaderSize + i * kSectionEntrySize;
    const std::uint64_t offset = LoadU64(e + 8), size = LoadU64(e + 16);
    for (std::uint64_t c : {offset - 1, offset, offset + 1, offset + size - 1, offset + size})
      if (c < file.size()) cuts.push_back(c);
  }
  std::mt19937 rng(11);
  for (int i = 0; i < 300; ++i) cuts.push_back(rng() % file.size());
  for (std::size_t cut : cuts) {
    const Bytes truncated(file.begin(), file.begin() + static_cast<std::ptrdiff_t>(cut));
    EXPECT_NE(Reject(truncated), "") << "cut at " << cut;
  }
  // Truncations land on "truncated" or, below 8 bytes, on a magic/size message.
  EXPECT_NE(Reject(Bytes(file.begin(), file.end() - 1)).find("truncated"), std::string::npos);
}

TEST(Corruption, EveryFlippedByteIsCaught) {
  for (Distribution d : {Distribution::kVmf, Distribution::kEllipse, Distribution::kGauss}) {
    const Bytes file = ValidFile(d);
    std::mt19937 rng(12);
    // Every byte of the header and table, then random bytes of the rest.
    std::vector<std::size_t> where;
    for (std::size_t i = 0; i < kHeaderSize + 10 * kSectionEntrySize && i < file.size(); ++i)
      where.push_back(i);
    for (int i = 0; i < 1500; ++i) where.push_back(rng() % file.size());
    for (std::size_t at : where) {
      Bytes bad = file;
      bad[at] ^= static_cast<std::byte>(1u << (rng() % 8));
      EXPECT_NE(Reject(bad), "") << "flip at " << at;
    }
  }
}

TEST(Corruption, ExtendedFileIsCaught) {
  Bytes file = ValidFile();
  file.push_back(std::byte{0});
  EXPECT_NE(Reject(file).find("size mismatch"), std::string::npos);
}

TEST(Corruption, NotAnSvoFile) {
  const std::string text = "v 0 0 0\nv 1 0 0\nf 1 2 3\n";
  Bytes bytes;
  for (char c : text) bytes.push_back(static_cast<std::byte>(c));
  EXPECT_NE(Reject(bytes).find("not an .svo file"), std::string::npos);
  EXPECT_NE(Reject({}).find("empty"), std::string::npos);
}

TEST(Corruption, NewerMajorVersionIsRefusedByName) {
  Bytes file = ValidFile();
  StoreU16(file.data() + header_offset::kVersionMajor, kVersionMajor + 1);
  ResealHeader(file);
  const std::string why = Reject(file);
  EXPECT_NE(why.find("version " + std::to_string(kVersionMajor + 1) + "." +
                     std::to_string(kVersionMinor) + " is newer"),
            std::string::npos)
      << why;
  // An older major (a 1.0 file, 10-byte geometry records) is refused with the way out.
  Bytes old = ValidFile();
  StoreU16(old.data() + header_offset::kVersionMajor, 1);
  ResealHeader(old);
  EXPECT_NE(Reject(old).find("version 1." + std::to_string(kVersionMinor) + " is not supported"),
            std::string::npos);
  EXPECT_NE(Reject(old).find("bake the source again"), std::string::npos);
  // Even without resealing: the version is checked before the checksum.
  Bytes raw = ValidFile();
  StoreU16(raw.data() + 8, 7);
  EXPECT_NE(Reject(raw).find("newer"), std::string::npos);
  // A newer minor version is read.
  Bytes minor = ValidFile();
  StoreU16(minor.data() + 10, 9);
  ResealHeader(minor);
  EXPECT_EQ(Reject(minor), "");
}

// Structural corruptions with valid checksums: each must trip its own check.
struct Patch {
  const char* name;
  std::function<void(Bytes&)> apply;
  const char* expect;
};

TEST(Corruption, StructuralChecksWithResealedChecksums) {
  const std::size_t geom = SectionEntry(ValidFile(), SectionKind::kGeometry);
  const std::size_t nodes_entry = SectionEntry(ValidFile(), SectionKind::kNodes);
  ASSERT_NE(geom, 0u);
  const std::vector<Patch> patches = {
      {"offset past the end", [&](Bytes& b) { StoreU64(b.data() + geom + 8, 1u << 30); },
       "past the end"},
      {"huge size", [&](Bytes& b) { StoreU64(b.data() + geom + 16, ~0ull - 10); }, "past the end"},
      {"misaligned",
       [&](Bytes& b) { StoreU64(b.data() + geom + 8, LoadU64(b.data() + geom + 8) + 8); },
       "aligned"},
      {"overlap",
       [&](Bytes& b) { StoreU64(b.data() + geom + 8, LoadU64(b.data() + nodes_entry + 8)); },
       "overlaps"},
      {"wrong size",
       [&](Bytes& b) { StoreU64(b.data() + geom + 16, LoadU64(b.data() + geom + 16) - 10); },
       "expected"},
      {"unknown required kind", [&](Bytes& b) { StoreU32(b.data() + geom, 77); },
       "unknown required"},
      {"duplicate kind", [&](Bytes& b) { StoreU32(b.data() + geom, 2); }, "twice"},
      {"unknown flag", [](Bytes& b) { StoreU32(b.data() + 16, LoadU32(b.data() + 16) | 0x80); },
       "unknown required flags"},
      {"depth", [](Bytes& b) { StoreU32(b.data() + 76, 31); }, "depth"},
      {"vres", [](Bytes& b) { StoreU32(b.data() + 72, 17); }, "vres"},
      {"distribution", [](Bytes& b) { b[80] = std::byte{9}; }, "distribution"},
      {"brdf count", [](Bytes& b) { StoreU32(b.data() + 84, 70000); }, "BRDF"},
      {"voxel count", [](Bytes& b) { StoreU64(b.data() + 96, LoadU64(b.data() + 96) + 1); },
       "expected"},
      {"node count overflow", [](Bytes& b) { StoreU64(b.data() + 88, 1ull << 62); }, "exceed"},
      {"nan bounds", [](Bytes& b) { StoreF32(b.data() + 68, std::nanf("")); }, "finite"},
      {"inverted bbox", [](Bytes& b) { StoreF32(b.data() + 32, 5.0f); }, "bounding box"},
      {"section count", [](Bytes& b) { StoreU32(b.data() + 20, 1000); }, "section count"},
  };
  for (const Patch& p : patches) {
    Bytes bad = ValidFile();
    p.apply(bad);
    ResealHeader(bad);
    const std::string why = Reject(bad);
    EXPECT_NE(why.find(p.expect), std::string::npos) << p.name << ": " << why;
  }
}

TEST(Corruption, LevelCountsAreChecked) {
  Bytes bad = ValidFile();
  const std::uint64_t levels = SectionOffset(bad, SectionKind::kLevels);
  StoreU64(bad.data() + levels + 8, 9);  // level 1 with 9 nodes under one root
  Reseal(bad);
  EXPECT_NE(Reject(bad), "");
}

TEST(Corruption, LinksOutsideTheirLevelSharedOrCyclic) {
  const Bytes file = ValidFile();
  const std::uint64_t nodes = SectionOffset(file, SectionKind::kNodes);
  const std::uint64_t blocks = SectionOffset(file, SectionKind::kNodeBlocks);
  const std::uint64_t groups = SectionOffset(file, SectionKind::kNodeGroups);
  const SvoFile good = SvoFile::FromBytes(file, "good.svo");
  const std::uint64_t n = good.header().inner_node_count;
  ASSERT_GT(n, 2 * kNodeGroupSize);  // a second group's link to corrupt
  // Links are stored per group of eight nodes (SPEC.md, NODES): corrupting one moves the group.
  auto link = [&](const Bytes& b, std::uint64_t group) {
    return LoadU32(b.data() + groups + kNodeGroupLinkSize * group);
  };
  auto set_link = [&](Bytes& b, std::uint64_t group, std::uint32_t value) {
    StoreU32(b.data() + groups + kNodeGroupLinkSize * group, value);
  };
  const std::uint64_t last = (n - 1) >> kNodeGroupShift;
  const std::vector<std::pair<const char*, std::function<void(Bytes&)>>> cases = {
      {"outside the file", [&](Bytes& b) { set_link(b, 1, 0xFFFFFFFF); }},
      {"to itself (a cycle)", [&](Bytes& b) { StoreU64(b.data() + blocks, 0); }},  // root -> 0
      {"back into its own level", [&](Bytes& b) { set_link(b, 1, link(b, 1) - 8); }},
      {"shared with the previous group", [&](Bytes& b) { set_link(b, 1, link(b, 1) - 1); }},
      {"a gap after the previous group", [&](Bytes& b) { set_link(b, 1, link(b, 1) + 1); }},
      {"empty mask", [&](Bytes& b) { b[nodes + 2] = std::byte{0}; }},
      {"one past", [&](Bytes& b) { set_link(b, last, link(b, last) + 1); }},
      {"a padding mask",
       [&](Bytes& b) {
         if (n % kNodeGroupSize != 0)
           b[nodes + n] = std::byte{1};
         else
           set_link(b, last, link(b, last) + 1);
       }},
  };
  for (const auto& [name, apply] : cases) {
    Bytes bad = file;
    apply(bad);
    Reseal(bad);
    EXPECT_NE(Reject(bad), "") << name;
    // Unverified traversal stays in bounds (the sanitizer build checks that) and terminates.
    const SvoFile f = SvoFile::FromBytes(bad, "unverified.svo");
    EXPECT_LE(WalkAll(f), std::uint64_t{1} << (3 * f.depth())) << name;
  }
  // A node block base pointing far away.
  Bytes bad = file;
  StoreU64(bad.data() + SectionOffset(bad, SectionKind::kNodeBlocks), ~0ull);
  Reseal(bad);
  EXPECT_NE(Reject(bad), "");
  EXPECT_EQ(WalkAll(SvoFile::FromBytes(bad, "unverified.svo")), 0u);
}

TEST(Corruption, RecordValuesAreChecked) {
  const Bytes file = ValidFile(Distribution::kVmf);
  const std::uint64_t geometry = SectionOffset(file, SectionKind::kGeometry);
  const std::uint64_t brdf = SectionOffset(file, SectionKind::kBrdf);
  const std::vector<std::pair<const char*, std::function<void(Bytes&)>>> cases = {
      {"brdf index",
       [&](Bytes& b) { StoreU16(b.data() + geometry + geometry_offset::kBrdfIndex, 5000); }},
      {"planes inverted",
       [&](Bytes& b) {
         b[geometry + geometry_offset::kPlaneNear] = std::byte{200};
         b[geometry + geometry_offset::kPlaneFar] = std::byte{3};
       }},
      {"negative colour", [&](Bytes& b) { StoreU16(b.data() + brdf, EncodeHalf(-1.0f)); }},
      {"roughness above one", [&](Bytes& b) { StoreU16(b.data() + brdf + 6, EncodeHalf(3.0f)); }},
      {"padding",
       [&](Bytes& b) {
         // The first byte past a section that does not end on the 64-byte alignment.
         const SvoFile f = SvoFile::FromBytes(b, "padding.svo");
         for (const SectionKind kind : {SectionKind::kLevels, SectionKind::kNodeGroups,
                                        SectionKind::kGeometry, SectionKind::kNormals}) {
           const SectionInfo* s = f.FindSection(kind);
           if (s && s->size % kSectionAlignment != 0) {
             b[s->offset + s->size] = std::byte{1};
             return;
           }
         }
         FAIL() << "no section ends off the alignment";
       }},
  };
  for (const auto& [name, apply] : cases) {
    Bytes bad = file;
    apply(bad);
    Reseal(bad);
    EXPECT_NE(Reject(bad), "") << name;
  }
  // Every vMF kappa code is a valid kappa; the halves of the other distributions are checked.
  const Bytes ellipse = ValidFile(Distribution::kEllipse);
  const std::uint64_t ellipse_normals = SectionOffset(ellipse, SectionKind::kNormals);
  for (const auto& [name, sigma] : {std::pair{"negative sigma", EncodeHalf(-2.0f)},
                                    std::pair{"nan sigma", std::uint16_t{0x7E00}}}) {
    Bytes bad = ellipse;
    StoreU16(bad.data() + ellipse_normals + 2, sigma);
    Reseal(bad);
    EXPECT_NE(Reject(bad), "") << name;
  }
}

TEST(Corruption, RandomFlipsWithResealedChecksumsNeverCrashTraversal) {
  const Bytes file = ValidFile(Distribution::kGauss);
  std::mt19937 rng(13);
  int rejected = 0;
  for (int i = 0; i < 2000; ++i) {
    Bytes bad = file;
    for (int k = 0; k < 4; ++k)
      bad[kHeaderSize + rng() % (bad.size() - kHeaderSize)] ^= std::byte{0x5A};
    Reseal(bad);
    try {
      const SvoFile f = SvoFile::FromBytes(bad, "fuzzed.svo");
      EXPECT_LE(WalkAll(f), std::uint64_t{1} << (3 * f.depth()));
      f.Verify();
    } catch (const FormatError&) {
      ++rejected;
    }
  }
  // Flips inside octahedral normals or plane codes can leave a valid file, most others not.
  EXPECT_GT(rejected, 1000);
  test_support::RecordFigure("rejected_of_2000", rejected);
}

}  // namespace
}  // namespace svolod::format
