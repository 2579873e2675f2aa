// Serializes an octree to the .svo layout of SPEC.md. Plain spans in, bytes out; the writer
// validates its input (counts, ranges) and throws std::invalid_argument on inconsistent data, so a
// file it writes always passes the reader's verify.
#pragma once

#include <cstddef>
#include <filesystem>
#include <span>
#include <string_view>
#include <vector>

#include "svolod/format/codecs.h"
#include "svolod/format/records.h"
#include "svolod/format/spec.h"
#include "svolod/format/topology.h"

namespace svolod::format {

struct SvoContents {
  Vec3f bbox_min, bbox_max;  // tight object bounds
  Vec3f root_min;            // root cube, containing the bounds
  float root_size = 1;
  std::uint32_t depth = 0;
  Distribution distribution = Distribution::kVmf;
  bool contours = true;

  std::span<const std::uint64_t> level_counts;  // Topology::level_counts
  std::span<const std::uint8_t> child_masks;    // Topology::child_masks
  std::span<const GeometryRecord> geometry;     // one per voxel
  std::span<const NormalParams> normals;        // one per voxel
  std::span<const DisneyParams> brdf;           // the clustered table
  // Filtered attributes of the inner nodes: both empty, or one per inner node.
  std::span<const GeometryRecord> inner_geometry;
  std::span<const NormalParams> inner_normals;
  // One code per node in global order (inner nodes, then voxels; SPEC.md, COVERAGE), or empty:
  // every node fully covered.
  std::span<const std::uint8_t> coverage;
  std::string_view metadata_json;  // a JSON object, or empty for none

  // Views of an octree's topology and records, which must outlive the contents.
  void SetOctree(const Topology& topology, std::span<const GeometryRecord> geometry_records,
                 std::span<const NormalParams> normal_records,
                 std::span<const DisneyParams> brdf_table,
                 std::span<const GeometryRecord> inner_geometry_records,
                 std::span<const NormalParams> inner_normal_records) {
    level_counts = topology.level_counts;
    child_masks = topology.child_masks;
    geometry = geometry_records;
    normals = normal_records;
    brdf = brdf_table;
    inner_geometry = inner_geometry_records;
    inner_normals = inner_normal_records;
  }
};

// The complete file image.
std::vector<std::byte> SerializeSvo(const SvoContents& contents);

// SerializeSvo, then WriteFileAtomically. Throws IoError on I/O failure.
void WriteSvo(const std::filesystem::path& path, const SvoContents& contents);

}  // namespace svolod::format
