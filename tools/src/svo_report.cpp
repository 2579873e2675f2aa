#include "svo_report.h"

#include <string>

#include "svolod/format/error.h"

namespace svolod::tools {

namespace {

using format::SectionKind;
using format::SvoFile;
using nlohmann::json;

std::uint64_t SectionSize(const SvoFile& f, SectionKind kind) {
  const format::SectionInfo* s = f.FindSection(kind);
  return s ? s->size : 0;
}

json Vec(Vec3f v) {
  return json::array({v.x, v.y, v.z});
}

}  // namespace

json SvoReport(const SvoFile& f, bool verified) {
  const format::SvoHeader& h = f.header();
  json r;
  r["file"] = f.name();
  r["format_version"] = std::to_string(h.version_major) + "." + std::to_string(h.version_minor);
  r["flags"] = {{"contours", h.has_contours()},
                {"inner_attributes", h.has_inner_attributes()},
                {"coverage", h.has_coverage()}};
  r["bbox"] = {{"min", Vec(h.bbox_min)}, {"max", Vec(h.bbox_max)}};
  r["root"] = {{"min", Vec(h.root_min)}, {"size", h.root_size}};
  r["vres"] = h.vres;
  r["depth"] = h.depth;
  r["distribution"] = std::string(format::DistributionName(h.distribution));
  r["voxels"] = h.voxel_count;
  r["inner_nodes"] = h.inner_node_count;
  r["brdf_entries"] = h.brdf_entry_count;

  json levels = json::array();
  for (std::uint32_t l = 0; l <= h.depth; ++l) {
    const std::uint64_t count = f.level_counts()[l];
    levels.push_back({{"level", l}, {"nodes", count}, {"voxels", l == h.depth ? count : 0}});
  }
  r["levels"] = levels;

  json sections = json::array();
  std::uint64_t in_sections = 0;
  for (const format::SectionInfo& s : f.sections()) {
    const std::string name =
        s.kind <= format::kLastKnownSectionKind
            ? std::string(format::SectionName(static_cast<SectionKind>(s.kind)))
            : "optional-" + std::to_string(s.kind);
    sections.push_back(
        {{"kind", name}, {"offset", s.offset}, {"size", s.size}, {"checksum", s.checksum}});
    in_sections += s.size;
  }
  r["sections"] = sections;

  const std::uint64_t header =
      format::kHeaderSize + f.sections().size() * format::kSectionEntrySize;
  json bytes;
  bytes["header"] = header;
  bytes["nodes"] = SectionSize(f, SectionKind::kNodes) + SectionSize(f, SectionKind::kNodeBlocks) +
                   SectionSize(f, SectionKind::kNodeGroups) + SectionSize(f, SectionKind::kLevels);
  bytes["geometry"] = SectionSize(f, SectionKind::kGeometry);
  bytes["normals"] = SectionSize(f, SectionKind::kNormals);
  bytes["brdf"] = SectionSize(f, SectionKind::kBrdf);
  bytes["inner_attributes"] =
      SectionSize(f, SectionKind::kInnerGeometry) + SectionSize(f, SectionKind::kInnerNormals);
  bytes["coverage"] = SectionSize(f, SectionKind::kCoverage);
  bytes["metadata"] = SectionSize(f, SectionKind::kMetadata);
  bytes["padding"] = h.file_size - header - in_sections;
  bytes["total"] = h.file_size;
  r["bytes"] = bytes;

  // Table 1 of the paper: bytes per voxel by component (totals divided by the voxel count).
  json per_voxel;
  const double v = static_cast<double>(h.voxel_count);
  for (const char* key :
       {"nodes", "geometry", "normals", "brdf", "inner_attributes", "coverage", "total"})
    per_voxel[key] = v > 0 ? bytes[key].get<double>() / v : 0.0;
  r["bytes_per_voxel"] = per_voxel;

  const std::string_view text = f.Metadata();
  if (text.empty()) {
    r["metadata"] = json::object();
  } else {
    json meta = json::parse(text.begin(), text.end(), nullptr, false);
    if (meta.is_discarded() || !meta.is_object())
      throw format::FormatError(f.name() + ": the metadata section is not a JSON object");
    r["metadata"] = meta;
  }
  r["verified"] = verified;
  return r;
}

}  // namespace svolod::tools
