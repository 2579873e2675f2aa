// Reads .svo files in place: a read-only memory mapping (or a caller's buffer), validated as
// untrusted input. Opening reads the header, the section table and the LEVELS section only
// (SPEC.md, Validation); Verify() checks everything else. Accessors never read outside the file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "svolod/format/codecs.h"
#include "svolod/format/records.h"
#include "svolod/format/spec.h"

namespace svolod::format {

struct SvoHeader {
  std::uint16_t version_major = 0, version_minor = 0;
  std::uint32_t flags = 0;
  Vec3f bbox_min, bbox_max, root_min;
  float root_size = 0;
  std::uint32_t vres = 0, depth = 0;
  Distribution distribution = Distribution::kVmf;
  std::uint32_t brdf_entry_count = 0;
  std::uint64_t inner_node_count = 0, voxel_count = 0;
  std::uint64_t file_size = 0;
  bool has_contours() const { return flags & kFlagContours; }
  bool has_inner_attributes() const { return flags & kFlagInnerAttributes; }
  bool has_coverage() const { return flags & kFlagCoverage; }
};

struct SectionInfo {
  std::uint32_t kind = 0;  // a SectionKind, or an optional kind this reader does not know
  std::uint64_t offset = 0, size = 0, checksum = 0;
};

// Children of an inner node: the octants present and the global index of the first child.
struct NodeChildren {
  std::uint8_t mask = 0;
  std::uint64_t first = 0;
};

class SvoFile {
 public:
  // Maps `path` read-only. Throws FormatError (not an .svo file, corrupt, newer version) or
  // IoError (missing, unreadable), each naming the path.
  static SvoFile Open(const std::filesystem::path& path);
  // Validates a caller-owned buffer, which must outlive the SvoFile. `name` is used in messages.
  static SvoFile FromBytes(std::span<const std::byte> bytes, std::string name);

  SvoFile(SvoFile&&) noexcept;
  SvoFile& operator=(SvoFile&&) noexcept;
  ~SvoFile();

  const std::string& name() const { return name_; }
  const SvoHeader& header() const { return header_; }
  std::span<const SectionInfo> sections() const { return sections_; }
  const SectionInfo* FindSection(SectionKind kind) const;
  std::span<const std::byte> SectionBytes(const SectionInfo& s) const;

  std::uint32_t depth() const { return header_.depth; }
  std::uint64_t node_count() const { return header_.inner_node_count + header_.voxel_count; }
  std::span<const std::uint64_t> level_counts() const { return level_counts_; }
  // First global index of `level` (0..depth+1; depth+1 gives the total node count).
  std::uint64_t level_begin(std::uint32_t level) const { return level_begin_[level]; }

  // The children of inner node `node`, which the caller reached at `level`. Returns nullopt when
  // the node is not an inner node of that level or its stored link leaves the next level (a
  // corrupted file): traversal of an unverified file stays in bounds and terminates.
  std::optional<NodeChildren> Children(std::uint64_t node, std::uint32_t level) const noexcept;

  // Records by global index (inner nodes 0..N-1 need INNER_ATTRIBUTES, voxels N..N+V-1).
  // Return nullopt for an index without a record.
  std::optional<GeometryRecord> Geometry(std::uint64_t node) const noexcept;
  std::optional<NormalParams> Normal(std::uint64_t node) const noexcept;
  std::optional<DisneyParams> Brdf(std::uint32_t index) const noexcept;
  // The bytes Normal() decodes (nullptr where it returns nullopt): for a renderer that
  // prefetches a hit's record before it shades.
  const std::byte* NormalRecord(std::uint64_t node) const noexcept;

  // The COVERAGE code of node `node` (kFullCoverage without the section or for an index out of
  // range).
  std::uint8_t Coverage(std::uint64_t node) const noexcept;

  // The METADATA text ("" when absent). Its checksum is verified on each call (it is small);
  // throws FormatError on mismatch.
  std::string_view Metadata() const;

  // Every check of SPEC.md, Validation, that needs more than the header: all checksums, all
  // links, all record values. Throws FormatError naming the file and the first problem.
  void Verify() const;

  // How the mapping is about to be read, for the kernel's readahead (madvise; nothing for
  // FromBytes). A traversal reads scattered pages, and readahead then pulls in neighbours that no
  // ray asks for, which under a memory limit push out pages that rays do need. Verify reads
  // sequentially whatever is set, and sets it back.
  enum class Access { kNormal, kSequential, kRandom };
  void Advise(Access access) const;

 private:
  SvoFile() = default;
  void Parse();
  void CheckMagic() const;
  void CheckVersion();
  std::uint32_t CheckSizes();
  void CheckHeaderChecksum(std::uint32_t section_count) const;
  void ParseHeaderFields();
  void ReadSectionTable(std::uint32_t section_count);
  void MapSections();
  void ParseLevels();
  [[noreturn]] void Fail(const std::string& problem) const;
  std::uint64_t FirstChild(std::uint64_t node) const noexcept;

  std::string name_;
  std::span<const std::byte> bytes_;
  void* mapping_ = nullptr;  // owned mmap region when opened from a path
  std::size_t mapping_size_ = 0;
  mutable Access access_ = Access::kNormal;
  SvoHeader header_;
  std::vector<SectionInfo> sections_;
  std::vector<std::uint64_t> level_counts_;
  std::vector<std::uint64_t> level_begin_;
  // Resolved required sections (pointers into bytes_), empty spans when absent.
  std::span<const std::byte> nodes_, node_blocks_, node_groups_, geometry_, normals_, brdf_;
  std::span<const std::byte> inner_geometry_, inner_normals_, coverage_, metadata_;
};

}  // namespace svolod::format
