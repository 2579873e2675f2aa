// Synthetic octrees for tests and fuzz seeds: random occupied voxels with random, valid
// attributes. The struct owns its arrays; contents() views them for the writer.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "svolod/format/topology.h"
#include "svolod/format/writer.h"

namespace svolod::test_support {

struct RandomOctreeOptions {
  std::uint64_t seed = 1;
  std::uint32_t depth = 5;
  std::size_t voxels = 200;  // requested; fewer when the cube has fewer cells
  format::Distribution distribution = format::Distribution::kVmf;
  bool inner_attributes = true;
  std::size_t brdf_entries = 7;
  std::string metadata = R"({"tool": "svolod tests", "bake": {"seed": 1}})";
};

struct RandomOctree {
  RandomOctreeOptions options;
  std::vector<std::uint64_t> codes;  // voxel Morton codes, sorted
  format::Topology topology;
  std::vector<format::GeometryRecord> geometry, inner_geometry;
  std::vector<format::NormalParams> normals, inner_normals;
  std::vector<format::DisneyParams> brdf;

  format::SvoContents contents() const;
};

RandomOctree MakeRandomOctree(const RandomOctreeOptions& options);

}  // namespace svolod::test_support
