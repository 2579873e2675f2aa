#include "svolod/format/reader.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <utility>

#include "checksum.h"
#include "svolod/format/error.h"

namespace svolod::format {

namespace {

std::string VersionString(unsigned major, unsigned minor) {
  return std::to_string(major) + "." + std::to_string(minor);
}

bool IsFinite(Vec3f v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// a * b, or false on overflow.
bool MulNoOverflow(std::uint64_t a, std::uint64_t b, std::uint64_t* out) {
  return !__builtin_mul_overflow(a, b, out);
}

// Where the section table of section_count entries ends.
std::uint64_t SectionTableEnd(std::uint32_t section_count) {
  return kHeaderSize + std::uint64_t{section_count} * kSectionEntrySize;
}

}  // namespace

SvoFile::SvoFile(SvoFile&& o) noexcept {
  *this = std::move(o);
}

SvoFile& SvoFile::operator=(SvoFile&& o) noexcept {
  if (this != &o) {
    if (mapping_) munmap(mapping_, mapping_size_);
    name_ = std::move(o.name_);
    bytes_ = o.bytes_;
    mapping_ = std::exchange(o.mapping_, nullptr);
    mapping_size_ = std::exchange(o.mapping_size_, 0);
    header_ = o.header_;
    sections_ = std::move(o.sections_);
    level_counts_ = std::move(o.level_counts_);
    level_begin_ = std::move(o.level_begin_);
    nodes_ = o.nodes_;
    node_blocks_ = o.node_blocks_;
    node_groups_ = o.node_groups_;
    geometry_ = o.geometry_;
    normals_ = o.normals_;
    brdf_ = o.brdf_;
    inner_geometry_ = o.inner_geometry_;
    inner_normals_ = o.inner_normals_;
    metadata_ = o.metadata_;
  }
  return *this;
}

SvoFile::~SvoFile() {
  if (mapping_) munmap(mapping_, mapping_size_);
}

void SvoFile::Fail(const std::string& problem) const {
  throw FormatError(name_ + ": " + problem);
}

SvoFile SvoFile::Open(const std::filesystem::path& path) {
  const std::string name = path.string();
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    if (err == ENOENT) throw IoError(name + ": no such file");
    throw IoError(name + ": cannot open: " + std::strerror(err));
  }
  struct stat st {};
  if (fstat(fd, &st) != 0) {
    const int err = errno;
    close(fd);
    throw IoError(name + ": cannot stat: " + std::strerror(err));
  }
  if (S_ISDIR(st.st_mode)) {
    close(fd);
    throw FormatError(name + ": is a directory, not an .svo file");
  }
  if (!S_ISREG(st.st_mode)) {
    close(fd);
    throw FormatError(name + ": is not a regular file");
  }
  SvoFile file;
  file.name_ = name;
  const auto size = static_cast<std::size_t>(st.st_size);
  if (size > 0) {
    // No MAP_POPULATE: opening must not touch every page (SPEC.md, Validation).
    void* p = mmap(nullptr, size, PROT_READ, MAP_SHARED, fd, 0);
    if (p == MAP_FAILED) {
      const int err = errno;
      close(fd);
      throw IoError(name + ": cannot map: " + std::strerror(err));
    }
    file.mapping_ = p;
    file.mapping_size_ = size;
    file.bytes_ = {static_cast<const std::byte*>(p), size};
  }
  close(fd);  // the mapping keeps the file alive
  file.Parse();
  return file;
}

void SvoFile::Advise(Access access) const {
  access_ = access;
  if (!mapping_) return;
  const int advice = access == Access::kRandom       ? MADV_RANDOM
                     : access == Access::kSequential ? MADV_SEQUENTIAL
                                                     : MADV_NORMAL;
  madvise(mapping_, mapping_size_, advice);  // a hint: its failure changes nothing but speed
}

SvoFile SvoFile::FromBytes(std::span<const std::byte> bytes, std::string name) {
  SvoFile file;
  file.name_ = std::move(name);
  file.bytes_ = bytes;
  file.Parse();
  return file;
}

// A short entry point over named phases. Each phase relies on what the ones before it checked:
// the magic before anything, the version before any field a newer version may have moved, the
// sizes before any read past the header, the checksum before any field is trusted.
void SvoFile::Parse() {
  CheckMagic();
  CheckVersion();
  const std::uint32_t section_count = CheckSizes();
  CheckHeaderChecksum(section_count);
  ParseHeaderFields();
  ReadSectionTable(section_count);
  MapSections();
  ParseLevels();
}

// Magic first: a file that is not ours gets "not an .svo file", not "truncated".
void SvoFile::CheckMagic() const {
  const std::byte* h = bytes_.data();
  const std::uint64_t size = bytes_.size();
  const std::size_t magic_checked = std::min<std::size_t>(size, kMagic.size());
  if (size == 0) Fail("empty file, not an .svo file");
  if (std::memcmp(h, kMagic.data(), magic_checked) != 0) Fail("not an .svo file (bad magic)");
  if (size < kHeaderSize)
    Fail("truncated: " + std::to_string(size) + " bytes, shorter than the 128-byte header");
}

// Version before anything else that a newer version may have changed.
void SvoFile::CheckVersion() {
  const std::byte* h = bytes_.data();
  header_.version_major = LoadU16(h + header_offset::kVersionMajor);
  header_.version_minor = LoadU16(h + header_offset::kVersionMinor);
  if (header_.version_major != kVersionMajor) {
    const std::string theirs = VersionString(header_.version_major, header_.version_minor);
    const std::string ours = VersionString(kVersionMajor, kVersionMinor);
    if (header_.version_major > kVersionMajor)
      Fail("format version " + theirs + " is newer than this reader (" + ours +
           "); upgrade svolod to read it");
    Fail("format version " + theirs + " is not supported (this reader reads " + ours +
         "); bake the source again");
  }
}

// The header's size, the file's, and the section table inside it.
std::uint32_t SvoFile::CheckSizes() {
  const std::byte* h = bytes_.data();
  const std::uint64_t size = bytes_.size();
  const std::uint32_t header_size = LoadU32(h + header_offset::kHeaderSize);
  if (header_size != kHeaderSize) Fail("bad header size " + std::to_string(header_size));
  header_.file_size = LoadU64(h + header_offset::kFileSize);
  if (header_.file_size != size) {
    if (size < header_.file_size)
      Fail("truncated: " + std::to_string(size) + " bytes, the header says " +
           std::to_string(header_.file_size));
    Fail("size mismatch: " + std::to_string(size) + " bytes, the header says " +
         std::to_string(header_.file_size));
  }
  const std::uint32_t section_count = LoadU32(h + header_offset::kSectionCount);
  if (LoadU64(h + header_offset::kSectionTableOffset) != kHeaderSize)
    Fail("bad section table offset");
  if (section_count == 0 || section_count > kMaxSections)
    Fail("bad section count " + std::to_string(section_count));
  const std::uint64_t table_end = SectionTableEnd(section_count);
  if (table_end > size) Fail("truncated inside the section table");
  return section_count;
}

// Header checksum: every later field is covered.
void SvoFile::CheckHeaderChecksum(std::uint32_t section_count) const {
  const std::byte* h = bytes_.data();
  const std::uint64_t table_end = SectionTableEnd(section_count);
  const std::span<const std::byte> table(h + kHeaderSize, table_end - kHeaderSize);
  if (!ChecksumMatches(HeaderChecksum(h, table), LoadU64(h + header_offset::kHeaderChecksum)))
    Fail("header checksum mismatch (the header or section table is corrupted)");
}

// The header's fields, each in its range.
void SvoFile::ParseHeaderFields() {
  const std::byte* h = bytes_.data();
  const std::uint64_t size = bytes_.size();
  header_.flags = LoadU32(h + header_offset::kFlags);
  const std::uint32_t unknown = header_.flags & kRequiredFlagMask & ~kKnownRequiredFlags;
  if (unknown) {
    char hex[16];
    std::snprintf(hex, sizeof hex, "%08x", unknown);
    Fail("unknown required flags 0x" + std::string(hex));
  }
  auto vec = [&](std::size_t at) -> Vec3f {
    return {LoadF32(h + at), LoadF32(h + at + 4), LoadF32(h + at + 8)};
  };
  header_.bbox_min = vec(header_offset::kBboxMin);
  header_.bbox_max = vec(header_offset::kBboxMax);
  header_.root_min = vec(header_offset::kRootMin);
  header_.root_size = LoadF32(h + header_offset::kRootSize);
  header_.vres = LoadU32(h + header_offset::kVres);
  header_.depth = LoadU32(h + header_offset::kDepth);
  const auto distribution = static_cast<std::uint8_t>(h[header_offset::kDistribution]);
  header_.brdf_entry_count = LoadU32(h + header_offset::kBrdfEntryCount);
  header_.inner_node_count = LoadU64(h + header_offset::kInnerNodeCount);
  header_.voxel_count = LoadU64(h + header_offset::kVoxelCount);
  if (header_.depth > kMaxDepth) Fail("depth " + std::to_string(header_.depth) + " exceeds 20");
  if (header_.vres != (std::uint32_t{1} << header_.depth)) Fail("vres is not 2^depth");
  if (distribution > 2) Fail("unknown normal distribution " + std::to_string(distribution));
  header_.distribution = static_cast<Distribution>(distribution);
  if (static_cast<std::uint8_t>(h[header_offset::kBrdfEntrySize]) != kBrdfEntrySize)
    Fail("bad BRDF entry size");
  if (header_.brdf_entry_count > kMaxBrdfEntries) Fail("BRDF table larger than 65536 entries");
  if (!IsFinite(header_.bbox_min) || !IsFinite(header_.bbox_max) || !IsFinite(header_.root_min) ||
      !std::isfinite(header_.root_size) || !(header_.root_size > 0))
    Fail("bounds are not finite or the root size is not positive");
  if (header_.bbox_min.x > header_.bbox_max.x || header_.bbox_min.y > header_.bbox_max.y ||
      header_.bbox_min.z > header_.bbox_max.z)
    Fail("bounding box minimum exceeds its maximum");
  const std::uint64_t n = header_.inner_node_count, v = header_.voxel_count;
  // Every node costs at least 4 bytes in the file, so no valid count exceeds its size.
  if (n > size || v > size) Fail("node counts exceed the file size");
}

// The section table: every entry aligned, in order, inside the file, each kind once.
void SvoFile::ReadSectionTable(std::uint32_t section_count) {
  const std::byte* h = bytes_.data();
  const std::uint64_t size = bytes_.size();
  const std::uint64_t table_end = SectionTableEnd(section_count);
  std::uint64_t previous_end = table_end;
  for (std::uint32_t i = 0; i < section_count; ++i) {
    const std::byte* e = h + kHeaderSize + std::uint64_t{i} * kSectionEntrySize;
    SectionInfo s{
        LoadU32(e + section_entry_offset::kKind), LoadU64(e + section_entry_offset::kOffset),
        LoadU64(e + section_entry_offset::kSize), LoadU64(e + section_entry_offset::kChecksum)};
    const std::string label =
        "section " + std::to_string(i) + " (kind " + std::to_string(s.kind) + ")";
    if (s.kind == 0 || (s.kind > kLastKnownSectionKind && s.kind < kFirstOptionalSectionKind))
      Fail(label + " is of an unknown required kind");
    if (s.offset % kSectionAlignment != 0) Fail(label + " is not 64-byte aligned");
    if (s.offset < previous_end) Fail(label + " overlaps the previous section or the table");
    if (s.size > size || s.offset > size - s.size) Fail(label + " extends past the end of file");
    for (const SectionInfo& other : sections_)
      if (other.kind == s.kind) Fail(label + " appears twice");
    previous_end = s.offset + s.size;
    sections_.push_back(s);
  }
}

// Each section the header announces, at the size its count and record size give.
void SvoFile::MapSections() {
  const std::uint64_t n = header_.inner_node_count, v = header_.voxel_count;
  const std::size_t normal_size = DistributionRecordSize(header_.distribution);
  const bool inner = header_.has_inner_attributes();
  const std::uint64_t groups = (n + kNodeGroupSize - 1) / kNodeGroupSize;
  struct Expected {
    SectionKind kind;
    std::uint64_t count, record_size;
    bool required;
    std::span<const std::byte>* target;
  };
  const Expected expected[] = {
      {SectionKind::kLevels, std::uint64_t{header_.depth} + 1, 8, true, nullptr},
      {SectionKind::kNodes, groups * kNodeGroupSize, 1, true, &nodes_},
      {SectionKind::kNodeBlocks, (n + kNodeBlockSize - 1) / kNodeBlockSize, 8, true, &node_blocks_},
      {SectionKind::kNodeGroups, groups, kNodeGroupLinkSize, true, &node_groups_},
      {SectionKind::kGeometry, v, kGeometryRecordSize, true, &geometry_},
      {SectionKind::kNormals, v, normal_size, true, &normals_},
      {SectionKind::kBrdf, header_.brdf_entry_count, kBrdfEntrySize, true, &brdf_},
      {SectionKind::kInnerGeometry, n, kGeometryRecordSize, inner, &inner_geometry_},
      {SectionKind::kInnerNormals, n, normal_size, inner, &inner_normals_},
      {SectionKind::kCoverage, n + v, 1, header_.has_coverage(), &coverage_},
  };
  for (const Expected& x : expected) {
    const SectionInfo* s = FindSection(x.kind);
    const std::string name(SectionName(x.kind));
    if (!s) {
      if (x.required) Fail("missing the " + name + " section");
      continue;
    }
    if (!x.required) Fail("has a " + name + " section its flags do not announce");
    std::uint64_t want = 0;
    if (!MulNoOverflow(x.count, x.record_size, &want) || s->size != want)
      Fail("the " + name + " section is " + std::to_string(s->size) + " bytes, expected " +
           std::to_string(want));
    if (x.target) *x.target = SectionBytes(*s);
  }
  if (const SectionInfo* m = FindSection(SectionKind::kMetadata)) metadata_ = SectionBytes(*m);
}

// LEVELS: small, read now and checksummed, since every index check depends on it.
void SvoFile::ParseLevels() {
  const std::uint64_t size = bytes_.size();
  const std::uint64_t n = header_.inner_node_count, v = header_.voxel_count;
  const SectionInfo* levels = FindSection(SectionKind::kLevels);
  const auto level_bytes = SectionBytes(*levels);
  if (!ChecksumMatches(Checksum(level_bytes), levels->checksum))
    Fail("levels section checksum mismatch");
  level_counts_.resize(header_.depth + 1);
  for (std::uint32_t l = 0; l <= header_.depth; ++l)
    level_counts_[l] = LoadU64(level_bytes.data() + 8 * l);
  level_begin_.assign(header_.depth + 2, 0);
  for (std::uint32_t l = 0; l <= header_.depth; ++l) {
    if (level_counts_[l] > size) Fail("level " + std::to_string(l) + " count exceeds file size");
    level_begin_[l + 1] = level_begin_[l] + level_counts_[l];
  }
  if (level_begin_[header_.depth] != n || level_counts_[header_.depth] != v)
    Fail("level counts disagree with the node and voxel counts");
  if (v == 0) {
    if (n != 0) Fail("inner nodes without voxels");
  } else {
    if (level_counts_[0] != 1) Fail("level 0 must hold exactly the root");
    if (header_.brdf_entry_count == 0) Fail("voxels but an empty BRDF table");
    for (std::uint32_t l = 0; l < header_.depth; ++l) {
      if (level_counts_[l + 1] < level_counts_[l] || level_counts_[l + 1] > 8 * level_counts_[l])
        Fail("level " + std::to_string(l + 1) + " count is impossible for its parent level");
    }
  }
}

const SectionInfo* SvoFile::FindSection(SectionKind kind) const {
  for (const SectionInfo& s : sections_)
    if (s.kind == static_cast<std::uint32_t>(kind)) return &s;
  return nullptr;
}

std::span<const std::byte> SvoFile::SectionBytes(const SectionInfo& s) const {
  return bytes_.subspan(s.offset, s.size);
}

std::uint64_t SvoFile::FirstChild(std::uint64_t node) const noexcept {
  return StoredFirstChild(nodes_.data(), node_groups_.data(), node_blocks_.data(), node);
}

std::optional<NodeChildren> SvoFile::Children(std::uint64_t node,
                                              std::uint32_t level) const noexcept {
  if (level >= header_.depth || node < level_begin_[level] || node >= level_begin_[level + 1])
    return std::nullopt;
  const auto mask = static_cast<std::uint8_t>(nodes_[node]);
  const std::uint64_t first = FirstChild(node);
  const auto count = static_cast<std::uint64_t>(std::popcount(mask));
  if (mask == 0 || first < level_begin_[level + 1] || first > level_begin_[level + 2] ||
      count > level_begin_[level + 2] - first)
    return std::nullopt;
  return NodeChildren{mask, first};
}

std::optional<GeometryRecord> SvoFile::Geometry(std::uint64_t node) const noexcept {
  const std::uint64_t n = header_.inner_node_count;
  if (node < n) {
    if (inner_geometry_.empty()) return std::nullopt;
    return DecodeGeometry(inner_geometry_.data() + kGeometryRecordSize * node);
  }
  if (node - n >= header_.voxel_count) return std::nullopt;
  return DecodeGeometry(geometry_.data() + kGeometryRecordSize * (node - n));
}

const std::byte* SvoFile::NormalRecord(std::uint64_t node) const noexcept {
  const std::uint64_t n = header_.inner_node_count;
  const std::size_t size = DistributionRecordSize(header_.distribution);
  if (node < n) return inner_normals_.empty() ? nullptr : inner_normals_.data() + size * node;
  if (node - n >= header_.voxel_count) return nullptr;
  return normals_.data() + size * (node - n);
}

std::optional<NormalParams> SvoFile::Normal(std::uint64_t node) const noexcept {
  const std::byte* record = NormalRecord(node);
  if (!record) return std::nullopt;
  return DecodeNormalParams(header_.distribution, record);
}

std::optional<DisneyParams> SvoFile::Brdf(std::uint32_t index) const noexcept {
  if (index >= header_.brdf_entry_count) return std::nullopt;
  return DecodeBrdf(brdf_.data() + kBrdfEntrySize * index);
}

std::uint8_t SvoFile::Coverage(std::uint64_t node) const noexcept {
  if (node >= coverage_.size()) return kFullCoverage;
  return static_cast<std::uint8_t>(coverage_[node]);
}

std::string_view SvoFile::Metadata() const {
  if (metadata_.empty()) return {};
  if (!ChecksumMatches(Checksum(metadata_), FindSection(SectionKind::kMetadata)->checksum))
    Fail("metadata section checksum mismatch");
  return {reinterpret_cast<const char*>(metadata_.data()), metadata_.size()};
}

}  // namespace svolod::format
