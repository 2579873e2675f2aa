// The constants of the .svo file format. format/SPEC.md is the normative description; this header
// mirrors it for code, and every value here is cited there.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace svolod::format {

inline constexpr std::array<std::uint8_t, 8> kMagic = {0x89, 'S', 'V', 'O', '\r', '\n', 0x1A, '\n'};
inline constexpr std::uint16_t kVersionMajor = 2;
inline constexpr std::uint16_t kVersionMinor = 1;

inline constexpr std::size_t kHeaderSize = 128;
inline constexpr std::size_t kSectionEntrySize = 32;
inline constexpr std::size_t kSectionAlignment = 64;
inline constexpr std::uint32_t kMaxSections = 64;
inline constexpr std::uint32_t kMaxDepth = 20;
inline constexpr std::uint32_t kMaxBrdfEntries = 65536;
inline constexpr std::size_t kBrdfEntrySize = 15;
inline constexpr std::size_t kGeometryRecordSize = 6;
// NODES holds one child mask per inner node, in whole groups of kNodeGroupSize (zero-padded);
// NODE_GROUPS one u32 link per group, relative to a base stored once per block of kNodeBlockSize
// nodes in NODE_BLOCKS (SPEC.md, NODES).
inline constexpr unsigned kNodeGroupShift = 3;
inline constexpr std::uint64_t kNodeGroupSize = std::uint64_t{1} << kNodeGroupShift;
inline constexpr unsigned kNodeBlockShift = 16;
inline constexpr std::uint64_t kNodeBlockSize = std::uint64_t{1} << kNodeBlockShift;
inline constexpr std::size_t kNodeGroupLinkSize = 4;

// The byte offset of every field of the fixed layouts, as SPEC.md's tables give them (each
// field's type beside it; all little-endian). The reader, the writer, the runtime and the tests
// address the bytes through these alone. Fields are loaded one by one (codecs.h), not read in
// place as structs, because a section's records need not be aligned.

// The header (SPEC.md, "Header"): kHeaderSize bytes at offset 0.
namespace header_offset {
inline constexpr std::size_t kMagic = 0;                // u8[8]
inline constexpr std::size_t kVersionMajor = 8;         // u16
inline constexpr std::size_t kVersionMinor = 10;        // u16
inline constexpr std::size_t kHeaderSize = 12;          // u32
inline constexpr std::size_t kFlags = 16;               // u32
inline constexpr std::size_t kSectionCount = 20;        // u32
inline constexpr std::size_t kSectionTableOffset = 24;  // u64
inline constexpr std::size_t kBboxMin = 32;             // f32[3]
inline constexpr std::size_t kBboxMax = 44;             // f32[3]
inline constexpr std::size_t kRootMin = 56;             // f32[3]
inline constexpr std::size_t kRootSize = 68;            // f32
inline constexpr std::size_t kVres = 72;                // u32
inline constexpr std::size_t kDepth = 76;               // u32
inline constexpr std::size_t kDistribution = 80;        // u8
inline constexpr std::size_t kBrdfEntrySize = 81;       // u8
inline constexpr std::size_t kBrdfEntryCount = 84;      // u32
inline constexpr std::size_t kInnerNodeCount = 88;      // u64
inline constexpr std::size_t kVoxelCount = 96;          // u64
inline constexpr std::size_t kFileSize = 104;           // u64
inline constexpr std::size_t kHeaderChecksum = 120;     // u64, over bytes 0..119 and the table
}  // namespace header_offset

// One entry of the section table (SPEC.md, "Section table"): kSectionEntrySize bytes.
namespace section_entry_offset {
inline constexpr std::size_t kKind = 0;       // u32
inline constexpr std::size_t kOffset = 8;     // u64
inline constexpr std::size_t kSize = 16;      // u64
inline constexpr std::size_t kChecksum = 24;  // u64
}  // namespace section_entry_offset

// One record of GEOMETRY and INNER_GEOMETRY (SPEC.md, "GEOMETRY"): kGeometryRecordSize bytes.
namespace geometry_offset {
inline constexpr std::size_t kPlaneNear = 0;  // u8
inline constexpr std::size_t kPlaneFar = 1;   // u8
inline constexpr std::size_t kNormal = 2;     // u16, octahedral
inline constexpr std::size_t kBrdfIndex = 4;  // u16
}  // namespace geometry_offset

// Header flags. Bits 0-15 are required (a reader refuses unknown ones), 16-31 optional.
enum HeaderFlags : std::uint32_t {
  kFlagContours = 1u << 0,
  kFlagInnerAttributes = 1u << 1,
  kFlagCoverage = 1u << 2,
};
inline constexpr std::uint32_t kKnownRequiredFlags =
    kFlagContours | kFlagInnerAttributes | kFlagCoverage;
inline constexpr std::uint32_t kRequiredFlagMask = 0xFFFFu;

// Normal distribution kind of a file (Section 5.3 of the paper).
enum class Distribution : std::uint8_t { kVmf = 0, kEllipse = 1, kGauss = 2 };

// Number of values in one normal-distribution record: vMF kappa (8-bit log scale); ellipse alpha
// and two extents and Gauss's six covariance terms (half floats): 1, 6 and 12 bytes.
constexpr std::size_t DistributionParamCount(Distribution d) {
  switch (d) {
    case Distribution::kVmf:
      return 1;
    case Distribution::kEllipse:
      return 3;
    case Distribution::kGauss:
      return 6;
  }
  return 0;
}
constexpr std::size_t DistributionRecordSize(Distribution d) {
  return d == Distribution::kVmf ? 1 : 2 * DistributionParamCount(d);
}
std::string_view DistributionName(Distribution d);
// Parses "vmf", "ellipse" or "gauss"; returns false for anything else.
bool ParseDistribution(std::string_view name, Distribution* out);

enum class SectionKind : std::uint32_t {
  kLevels = 1,
  kNodes = 2,
  kNodeBlocks = 3,
  kGeometry = 4,
  kNormals = 5,
  kBrdf = 6,
  kInnerGeometry = 7,
  kInnerNormals = 8,
  kMetadata = 9,
  kNodeGroups = 10,
  kCoverage = 11,
};
inline constexpr std::uint32_t kFirstOptionalSectionKind = 0x8000;
inline constexpr std::uint32_t kLastKnownSectionKind = 11;

// COVERAGE (SPEC.md): a node's code c stands for the fraction c / 255 of the rays through it that
// its content stops; 255, every ray.
inline constexpr std::uint8_t kFullCoverage = 255;
std::string_view SectionName(SectionKind kind);

}  // namespace svolod::format
