#include "svolod/format/topology.h"

#include <bit>
#include <stdexcept>
#include <string>

#include "svolod/format/records.h"
#include "svolod/format/spec.h"

namespace svolod::format {

Topology BuildTopology(std::span<const std::uint64_t> voxel_codes, std::uint32_t depth) {
  if (depth > kMaxDepth)
    throw std::invalid_argument("octree depth " + std::to_string(depth) + " exceeds the maximum " +
                                std::to_string(kMaxDepth));
  const std::uint64_t limit = std::uint64_t{1} << (3 * depth);
  for (std::size_t i = 0; i < voxel_codes.size(); ++i) {
    if (voxel_codes[i] >= limit)
      throw std::invalid_argument("voxel Morton code outside the 2^depth cube");
    if (i > 0 && voxel_codes[i] <= voxel_codes[i - 1])
      throw std::invalid_argument("voxel Morton codes must be sorted and unique");
  }

  Topology t;
  t.depth = depth;
  if (voxel_codes.empty()) {
    t.level_counts.assign(depth + 1, 0);
    return t;
  }
  // Levels bottom-up: the parents of a sorted code list are the unique codes >> 3, still sorted,
  // and each parent's children are a contiguous run. Breadth-first order is the concatenation.
  std::vector<std::vector<std::uint64_t>> levels(depth + 1);
  std::vector<std::vector<std::uint8_t>> masks(depth);
  levels[depth].assign(voxel_codes.begin(), voxel_codes.end());
  for (std::uint32_t l = depth; l-- > 0;) {
    const auto& below = levels[l + 1];
    auto& here = levels[l];
    auto& m = masks[l];
    for (std::uint64_t code : below) {
      const std::uint64_t parent = code >> 3;
      if (here.empty() || here.back() != parent) {
        here.push_back(parent);
        m.push_back(0);
      }
      m.back() = static_cast<std::uint8_t>(m.back() | (1u << (code & 7)));
    }
  }
  t.level_counts.resize(depth + 1);
  for (std::uint32_t l = 0; l <= depth; ++l) {
    t.level_counts[l] = levels[l].size();
    t.cells.insert(t.cells.end(), levels[l].begin(), levels[l].end());
    if (l < depth) t.child_masks.insert(t.child_masks.end(), masks[l].begin(), masks[l].end());
  }
  return t;
}

std::vector<std::uint64_t> FirstChildIndices(std::span<const std::uint8_t> child_masks) {
  std::vector<std::uint64_t> first(child_masks.size());
  std::uint64_t next = 1;  // the breadth-first identity of SPEC.md, Indexing
  for (std::size_t i = 0; i < child_masks.size(); ++i) {
    first[i] = next;
    next += static_cast<unsigned>(std::popcount(child_masks[i]));
  }
  return first;
}

void EncodeLinks(std::span<const std::uint8_t> child_masks, std::vector<std::uint32_t>* node_groups,
                 std::vector<std::uint64_t>* node_blocks) {
  const std::uint64_t n = child_masks.size();
  const std::vector<std::uint64_t> first_child = FirstChildIndices(child_masks);
  node_groups->assign((n + kNodeGroupSize - 1) / kNodeGroupSize, 0);
  node_blocks->assign((n + kNodeBlockSize - 1) / kNodeBlockSize, 0);
  // A block's children span fewer than 8 * kNodeBlockSize = 2^19 indices: any link fits a u32.
  for (std::uint64_t i = 0; i < n; i += kNodeGroupSize) {
    if ((i & (kNodeBlockSize - 1)) == 0) (*node_blocks)[i >> kNodeBlockShift] = first_child[i];
    (*node_groups)[i >> kNodeGroupShift] =
        static_cast<std::uint32_t>(first_child[i] - (*node_blocks)[i >> kNodeBlockShift]);
  }
}

}  // namespace svolod::format
