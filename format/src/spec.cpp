#include "svolod/format/spec.h"

namespace svolod::format {

std::string_view DistributionName(Distribution d) {
  switch (d) {
    case Distribution::kVmf:
      return "vmf";
    case Distribution::kEllipse:
      return "ellipse";
    case Distribution::kGauss:
      return "gauss";
  }
  return "unknown";
}

bool ParseDistribution(std::string_view name, Distribution* out) {
  for (Distribution d : {Distribution::kVmf, Distribution::kEllipse, Distribution::kGauss}) {
    if (name == DistributionName(d)) {
      *out = d;
      return true;
    }
  }
  return false;
}

std::string_view SectionName(SectionKind kind) {
  switch (kind) {
    case SectionKind::kLevels:
      return "levels";
    case SectionKind::kNodes:
      return "nodes";
    case SectionKind::kNodeBlocks:
      return "node_blocks";
    case SectionKind::kNodeGroups:
      return "node_groups";
    case SectionKind::kGeometry:
      return "geometry";
    case SectionKind::kNormals:
      return "normals";
    case SectionKind::kBrdf:
      return "brdf";
    case SectionKind::kInnerGeometry:
      return "inner_geometry";
    case SectionKind::kInnerNormals:
      return "inner_normals";
    case SectionKind::kMetadata:
      return "metadata";
    case SectionKind::kCoverage:
      return "coverage";
  }
  return "unknown";
}

}  // namespace svolod::format
