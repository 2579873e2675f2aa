// Builds the breadth-first node layout of SPEC.md from the set of occupied voxels. The baker and
// any third-party voxelizer use it so that every writer produces the same canonical order.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace svolod::format {

struct Topology {
  std::uint32_t depth = 0;
  std::vector<std::uint64_t> level_counts;  // depth + 1 entries (LEVELS section)
  std::vector<std::uint8_t> child_masks;    // one per inner node, global breadth-first order
  // Morton code of every node's cell at its own level, global order (inner nodes, then voxels).
  // Filtering bottom-up needs them; they are not stored in the file.
  std::vector<std::uint64_t> cells;
  std::uint64_t inner_node_count() const { return child_masks.size(); }
  std::uint64_t voxel_count() const { return level_counts.empty() ? 0 : level_counts.back(); }
};

// voxel_codes: Morton codes of the occupied voxels at level `depth`, sorted ascending and unique
// (checked: throws std::invalid_argument otherwise, and for codes outside the 2^depth cube).
// The voxel order of the result equals the input order.
Topology BuildTopology(std::span<const std::uint64_t> voxel_codes, std::uint32_t depth);

// The NODE_GROUPS and NODE_BLOCKS sections for the given child masks: links follow the
// breadth-first identity first_child(i) = 1 + sum_{j<i} popcount(mask_j). (NODES is the masks
// themselves, zero-padded to whole groups.)
void EncodeLinks(std::span<const std::uint8_t> child_masks, std::vector<std::uint32_t>* node_groups,
                 std::vector<std::uint64_t>* node_blocks);

// The global index of every inner node's first child, first_child(i) = 1 + sum_{j<i}
// popcount(mask_j) (SPEC.md, Indexing): its children are first_child(i) .. + popcount(mask_i) - 1.
// EncodeLinks stores these; bottom-up filtering walks them.
std::vector<std::uint64_t> FirstChildIndices(std::span<const std::uint8_t> child_masks);

}  // namespace svolod::format
