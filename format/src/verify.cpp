// SvoFile::Verify: the checks of SPEC.md, Validation, that read every record.
#include <bit>
#include <cmath>
#include <string>

#include "checksum.h"
#include "svolod/format/reader.h"

namespace svolod::format {

namespace {

std::string Index(std::uint64_t i) {
  return std::to_string(i);
}

// Returns an empty string when the parameters are valid for the distribution.
std::string CheckNormal(Distribution d, const NormalParams& p) {
  for (std::size_t i = 0; i < DistributionParamCount(d); ++i)
    if (!std::isfinite(p[i])) return "a non-finite normal-distribution value";
  switch (d) {
    case Distribution::kVmf:
      break;  // every 8-bit kappa code decodes to a kappa in [0, kMaxKappa]
    case Distribution::kEllipse:
      // pi rounds to 3.140625 or 3.142578 in half precision.
      if (std::abs(p[0]) > 3.1426f) return "an ellipse angle outside [-pi, pi]";
      if (p[2] < 0 || p[1] < p[2]) return "ellipse extents not major >= minor >= 0";
      break;
    case Distribution::kGauss:
      if (p[0] < 0 || p[3] < 0 || p[5] < 0) return "a negative Gauss variance";
      break;
  }
  return {};
}

// The f16 values can hold anything (8-bit ones are in [0, 1] by construction).
std::string CheckBrdf(const DisneyParams& p) {
  for (const DisneyScalar& s : kDisneyScalars) {
    if (s.storage != ParamStorage::kHalf) continue;
    const float h = Scalar(p, s);
    if (!std::isfinite(h) || h < 0) return "a BRDF value that is negative or not finite";
  }
  if (p.roughness > 1 || p.metallic > 1) return "roughness or metallic above 1";
  return {};
}

}  // namespace

void SvoFile::Verify() const {
  struct SequentialWhileVerifying {
    const SvoFile& file;
    Access before;
    ~SequentialWhileVerifying() { file.Advise(before); }
  } sequential{*this, access_};
  Advise(Access::kSequential);
  for (const SectionInfo& s : sections_) {
    if (!ChecksumMatches(Checksum(SectionBytes(s)), s.checksum)) {
      const std::string kind = s.kind <= kLastKnownSectionKind
                                   ? std::string(SectionName(static_cast<SectionKind>(s.kind)))
                                   : "kind " + std::to_string(s.kind);
      Fail(kind + " section checksum mismatch (the file is corrupted)");
    }
  }

  // Padding is zero bytes (SPEC.md, Section table), so that no byte of the file escapes a check.
  std::uint64_t covered = kHeaderSize + sections_.size() * kSectionEntrySize;
  auto check_zero = [&](std::uint64_t begin, std::uint64_t end) {
    for (std::uint64_t i = begin; i < end; ++i)
      if (bytes_[i] != std::byte{0}) Fail("non-zero padding at byte " + Index(i));
  };
  for (const SectionInfo& s : sections_) {
    check_zero(covered, s.offset);
    covered = s.offset + s.size;
  }
  check_zero(covered, bytes_.size());
  // So are the masks that fill NODES' last group.
  if (const SectionInfo* nodes = FindSection(SectionKind::kNodes))
    check_zero(nodes->offset + header_.inner_node_count, nodes->offset + nodes->size);

  // Links: each must equal the breadth-first identity (SPEC.md, Indexing), and each level's
  // children must fill exactly the next level.
  std::uint64_t expected_first = 1;
  for (std::uint32_t level = 0; level < header_.depth; ++level) {
    if (level_counts_[level] > 0 && expected_first != level_begin_[level + 1])
      Fail("the children of level " + std::to_string(level) + " do not start the next level");
    for (std::uint64_t i = level_begin_[level]; i < level_begin_[level + 1]; ++i) {
      const auto children = Children(i, level);
      if (!children) Fail("node " + Index(i) + " has an empty mask or a link outside its level");
      if (children->first != expected_first)
        Fail("node " + Index(i) + " links to " + Index(children->first) + ", expected " +
             Index(expected_first) + " (shared, skipped or cyclic children)");
      expected_first += static_cast<std::uint64_t>(std::popcount(children->mask));
    }
  }
  if (header_.voxel_count > 0 && header_.depth > 0 && expected_first != node_count())
    Fail("the links cover " + Index(expected_first) + " nodes, the file has " +
         Index(node_count()));

  const std::uint64_t first_record = header_.has_inner_attributes() ? 0 : header_.inner_node_count;
  for (std::uint64_t i = first_record; i < node_count(); ++i) {
    const GeometryRecord g = *Geometry(i);
    if (g.plane_near > g.plane_far) Fail("node " + Index(i) + " has plane_near > plane_far");
    if (g.brdf_index >= header_.brdf_entry_count)
      Fail("node " + Index(i) + " has BRDF index " + std::to_string(g.brdf_index) +
           " outside the table of " + std::to_string(header_.brdf_entry_count));
    const std::string problem = CheckNormal(header_.distribution, *Normal(i));
    if (!problem.empty()) Fail("node " + Index(i) + " has " + problem);
  }
  for (std::uint32_t i = 0; i < header_.brdf_entry_count; ++i) {
    const std::string problem = CheckBrdf(*Brdf(i));
    if (!problem.empty()) Fail("BRDF entry " + std::to_string(i) + " has " + problem);
  }
}

}  // namespace svolod::format
