#include "svolod/format/writer.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "checksum.h"
#include "svolod/format/atomic_file.h"
#include "svolod/format/topology.h"

namespace svolod::format {

namespace {

std::uint64_t AlignUp(std::uint64_t v) {
  return (v + kSectionAlignment - 1) / kSectionAlignment * kSectionAlignment;
}

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("svo writer: " + what);
}

void CheckContents(const SvoContents& c) {
  Require(c.depth <= kMaxDepth, "depth exceeds " + std::to_string(kMaxDepth));
  Require(c.level_counts.size() == c.depth + 1, "level_counts must have depth + 1 entries");
  std::uint64_t inner = 0;
  for (std::uint32_t l = 0; l < c.depth; ++l) inner += c.level_counts[l];
  const std::uint64_t voxels = c.level_counts[c.depth];
  Require(inner == c.child_masks.size(), "level_counts disagree with child_masks");
  Require(voxels == c.geometry.size() && voxels == c.normals.size(),
          "geometry and normals need one record per voxel");
  const bool inner_attributes = !c.inner_geometry.empty() || !c.inner_normals.empty();
  Require(
      !inner_attributes || (c.inner_geometry.size() == inner && c.inner_normals.size() == inner),
      "inner attributes need one record per inner node");
  Require(c.coverage.empty() || c.coverage.size() == inner + voxels,
          "coverage needs one code per node");
  Require(c.brdf.size() <= kMaxBrdfEntries, "the BRDF table holds at most 65536 entries");
  Require(voxels == 0 || !c.brdf.empty(), "voxels need a BRDF table");
  for (const auto* records : {&c.geometry, &c.inner_geometry}) {
    for (const GeometryRecord& g : *records) {
      Require(g.brdf_index < c.brdf.size(), "brdf_index out of range");
      Require(g.plane_near <= g.plane_far, "plane_near > plane_far");
    }
  }
  const float box[] = {c.bbox_min.x, c.bbox_min.y, c.bbox_min.z, c.bbox_max.x, c.bbox_max.y,
                       c.bbox_max.z, c.root_min.x, c.root_min.y, c.root_min.z, c.root_size};
  Require(std::all_of(std::begin(box), std::end(box), [](float v) { return std::isfinite(v); }),
          "bounds must be finite");
  Require(c.root_size > 0, "root_size must be positive");
}

struct PendingSection {
  SectionKind kind;
  std::vector<std::byte> bytes;
};

template <typename Record, typename Encode>
std::vector<std::byte> EncodeRecords(std::span<const Record> records, std::size_t size,
                                     Encode encode) {
  std::vector<std::byte> out(records.size() * size);
  for (std::size_t i = 0; i < records.size(); ++i) encode(records[i], out.data() + i * size);
  return out;
}

template <typename T>
std::vector<std::byte> EncodeIntegers(std::span<const T> values) {
  static_assert(sizeof(T) == 4 || sizeof(T) == 8);
  std::vector<std::byte> out(values.size() * sizeof(T));
  for (std::size_t i = 0; i < values.size(); ++i) {
    if constexpr (sizeof(T) == 8)
      StoreU64(out.data() + 8 * i, values[i]);
    else
      StoreU32(out.data() + 4 * i, values[i]);
  }
  return out;
}

}  // namespace

std::vector<std::byte> SerializeSvo(const SvoContents& c) {
  CheckContents(c);
  const Distribution dist = c.distribution;
  const std::size_t normal_size = DistributionRecordSize(dist);
  auto encode_geometry = [](const GeometryRecord& g, std::byte* out) { EncodeGeometry(g, out); };
  auto encode_normal = [dist](const NormalParams& p, std::byte* out) {
    EncodeNormalParams(dist, p, out);
  };

  std::vector<std::uint32_t> node_groups;
  std::vector<std::uint64_t> node_blocks;
  EncodeLinks(c.child_masks, &node_groups, &node_blocks);
  std::vector<std::byte> masks(node_groups.size() * kNodeGroupSize, std::byte{0});  // whole groups
  std::transform(c.child_masks.begin(), c.child_masks.end(), masks.begin(),
                 [](std::uint8_t m) { return std::byte{m}; });

  std::vector<PendingSection> sections;
  sections.push_back({SectionKind::kLevels, EncodeIntegers(c.level_counts)});
  sections.push_back({SectionKind::kNodes, std::move(masks)});
  sections.push_back(
      {SectionKind::kNodeBlocks, EncodeIntegers(std::span<const std::uint64_t>(node_blocks))});
  sections.push_back(
      {SectionKind::kNodeGroups, EncodeIntegers(std::span<const std::uint32_t>(node_groups))});
  sections.push_back(
      {SectionKind::kGeometry, EncodeRecords(c.geometry, kGeometryRecordSize, encode_geometry)});
  sections.push_back({SectionKind::kNormals, EncodeRecords(c.normals, normal_size, encode_normal)});
  sections.push_back({SectionKind::kBrdf, EncodeRecords(c.brdf, kBrdfEntrySize,
                                                        [](const DisneyParams& p, std::byte* out) {
                                                          EncodeBrdf(p, out);
                                                        })});
  const bool inner_attributes = !c.inner_geometry.empty() || !c.inner_normals.empty();
  if (inner_attributes) {
    sections.push_back({SectionKind::kInnerGeometry,
                        EncodeRecords(c.inner_geometry, kGeometryRecordSize, encode_geometry)});
    sections.push_back(
        {SectionKind::kInnerNormals, EncodeRecords(c.inner_normals, normal_size, encode_normal)});
  }
  if (!c.coverage.empty()) {
    const auto* p = reinterpret_cast<const std::byte*>(c.coverage.data());
    sections.push_back({SectionKind::kCoverage, {p, p + c.coverage.size()}});
  }
  if (!c.metadata_json.empty()) {
    const auto* p = reinterpret_cast<const std::byte*>(c.metadata_json.data());
    sections.push_back({SectionKind::kMetadata, {p, p + c.metadata_json.size()}});
  }

  const std::uint64_t table_end = kHeaderSize + sections.size() * kSectionEntrySize;
  std::uint64_t offset = AlignUp(table_end);
  std::vector<std::uint64_t> offsets;
  for (const auto& s : sections) {
    offsets.push_back(offset);
    offset = AlignUp(offset + s.bytes.size());
  }
  const std::uint64_t file_size =
      sections.empty() ? table_end : offsets.back() + sections.back().bytes.size();

  std::vector<std::byte> out(file_size, std::byte{0});
  std::byte* h = out.data();
  std::copy(kMagic.begin(), kMagic.end(), reinterpret_cast<std::uint8_t*>(h));
  StoreU16(h + header_offset::kVersionMajor, kVersionMajor);
  StoreU16(h + header_offset::kVersionMinor, kVersionMinor);
  StoreU32(h + header_offset::kHeaderSize, kHeaderSize);
  std::uint32_t flags = 0;
  if (c.contours) flags |= kFlagContours;
  if (inner_attributes) flags |= kFlagInnerAttributes;
  if (!c.coverage.empty()) flags |= kFlagCoverage;
  StoreU32(h + header_offset::kFlags, flags);
  StoreU32(h + header_offset::kSectionCount, static_cast<std::uint32_t>(sections.size()));
  StoreU64(h + header_offset::kSectionTableOffset, kHeaderSize);
  auto store_vec = [h](std::size_t at, Vec3f v) {
    StoreF32(h + at, v.x), StoreF32(h + at + 4, v.y), StoreF32(h + at + 8, v.z);
  };
  store_vec(header_offset::kBboxMin, c.bbox_min);
  store_vec(header_offset::kBboxMax, c.bbox_max);
  store_vec(header_offset::kRootMin, c.root_min);
  StoreF32(h + header_offset::kRootSize, c.root_size);
  StoreU32(h + header_offset::kVres, std::uint32_t{1} << c.depth);
  StoreU32(h + header_offset::kDepth, c.depth);
  h[header_offset::kDistribution] = static_cast<std::byte>(dist);
  h[header_offset::kBrdfEntrySize] = static_cast<std::byte>(kBrdfEntrySize);
  StoreU32(h + header_offset::kBrdfEntryCount, static_cast<std::uint32_t>(c.brdf.size()));
  StoreU64(h + header_offset::kInnerNodeCount, c.child_masks.size());
  StoreU64(h + header_offset::kVoxelCount, c.level_counts[c.depth]);
  StoreU64(h + header_offset::kFileSize, file_size);

  for (std::size_t i = 0; i < sections.size(); ++i) {
    std::byte* e = h + kHeaderSize + i * kSectionEntrySize;
    const auto& bytes = sections[i].bytes;
    StoreU32(e + section_entry_offset::kKind, static_cast<std::uint32_t>(sections[i].kind));
    StoreU64(e + section_entry_offset::kOffset, offsets[i]);
    StoreU64(e + section_entry_offset::kSize, bytes.size());
    StoreU64(e + section_entry_offset::kChecksum, Checksum(bytes));
    std::copy(bytes.begin(), bytes.end(), out.begin() + static_cast<std::ptrdiff_t>(offsets[i]));
  }
  StoreU64(h + header_offset::kHeaderChecksum,
           HeaderChecksum(h, {h + kHeaderSize, sections.size() * kSectionEntrySize}));
  return out;
}

void WriteSvo(const std::filesystem::path& path, const SvoContents& contents) {
  WriteFileAtomically(path, SerializeSvo(contents));
}

}  // namespace svolod::format
