// Per-node coverage (format/SPEC.md, COVERAGE): the fraction of the six-axis rays through a node
// that its content stops, so that thin content (leaves, wires, grilles) seen from afar lets
// through what it does not cover instead of filling its voxels (the volumetric LOD bloat of
// Vicini et al. 2021). A node behind which a closed solid goes on is fully covered, so closed
// surfaces stay as tight against light leaks as without coverage.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "svolod/baker/sample.h"
#include "svolod/format/records.h"
#include "svolod/format/topology.h"

namespace svolod::baker {

// One code per node in global order (SPEC.md, COVERAGE), or empty when every node is fully
// covered, or so nearly (on average, within 1/64 of full) that the section would not be worth
// its byte a node. own_samples: per
// voxel, whether it holds samples of its own rather than only its neighbours' support samples
// (build_svo.cpp); a support-only voxel, which no ray hit, stops no ray unless it closes a
// solid's shell.
// voxel_records: the voxels' geometry records (their slabs: a ray that misses a voxel's slab is
// not stopped by it either way, so coverage counts the rays through the slab).
struct NodeCoverageCodes {
  std::vector<std::uint8_t> codes;   // empty: none written
  std::uint64_t partly_covered = 0;  // nodes below full coverage, written or not
};
NodeCoverageCodes NodeCoverage(const FirstHits& hits, const format::Topology& topology,
                               const std::vector<bool>& own_samples,
                               std::span<const format::GeometryRecord> voxel_records);

}  // namespace svolod::baker
