// The canonical breadth-first layout: known answers and the link identity across block bounds.
#include <gtest/gtest.h>

#include <bit>
#include <stdexcept>
#include <vector>

#include "svolod/format/morton.h"
#include "svolod/format/records.h"
#include "svolod/format/spec.h"
#include "svolod/format/topology.h"

namespace svolod::format {
namespace {

TEST(Topology, TwoOppositeCornersAtDepthOne) {
  const std::vector<std::uint64_t> codes = {0, 7};
  const Topology t = BuildTopology(codes, 1);
  EXPECT_EQ(t.level_counts, (std::vector<std::uint64_t>{1, 2}));
  ASSERT_EQ(t.child_masks.size(), 1u);
  EXPECT_EQ(t.child_masks[0], 0b10000001);
  EXPECT_EQ(t.cells, (std::vector<std::uint64_t>{0, 0, 7}));
}

TEST(Topology, DepthTwoKnownLayout) {
  // Voxels (0,0,0), (1,0,0) share parent cell 0; voxel (3,3,3) is in parent cell 7.
  const std::vector<std::uint64_t> codes = {MortonEncode(0, 0, 0), MortonEncode(1, 0, 0),
                                            MortonEncode(3, 3, 3)};
  const Topology t = BuildTopology(codes, 2);
  EXPECT_EQ(t.level_counts, (std::vector<std::uint64_t>{1, 2, 3}));
  EXPECT_EQ(t.child_masks, (std::vector<std::uint8_t>{0b10000001, 0b00000011, 0b10000000}));
  std::vector<std::uint32_t> nodes;
  std::vector<std::uint64_t> blocks;
  EncodeLinks(t.child_masks, &nodes, &blocks);
  ASSERT_EQ(blocks, (std::vector<std::uint64_t>{1}));
  EXPECT_EQ(LinkOffset(nodes[0]), 0u);  // root -> global 1
  EXPECT_EQ(LinkOffset(nodes[1]), 2u);  // -> global 3 (first voxel)
  EXPECT_EQ(LinkOffset(nodes[2]), 4u);  // -> global 5
  EXPECT_EQ(FirstChildIndices(t.child_masks), (std::vector<std::uint64_t>{1, 3, 5}));
}

TEST(Topology, SingleVoxelAndEmpty) {
  const std::vector<std::uint64_t> one = {0};
  const Topology t = BuildTopology(one, 0);
  EXPECT_EQ(t.level_counts, (std::vector<std::uint64_t>{1}));
  EXPECT_TRUE(t.child_masks.empty());
  const Topology e = BuildTopology({}, 3);
  EXPECT_EQ(e.level_counts, (std::vector<std::uint64_t>{0, 0, 0, 0}));
  EXPECT_EQ(e.voxel_count(), 0u);
}

TEST(Topology, RejectsBadInput) {
  const std::vector<std::uint64_t> unsorted = {5, 3};
  EXPECT_THROW(BuildTopology(unsorted, 2), std::invalid_argument);
  const std::vector<std::uint64_t> repeated = {3, 3};
  EXPECT_THROW(BuildTopology(repeated, 2), std::invalid_argument);
  const std::vector<std::uint64_t> outside = {64};
  EXPECT_THROW(BuildTopology(outside, 2), std::invalid_argument);
  EXPECT_THROW(BuildTopology({}, kMaxDepth + 1), std::invalid_argument);
}

TEST(Topology, LinksFollowTheIdentityAcrossBlocks) {
  // 300,000 nodes: links must stay within 24 bits relative to each block's base.
  std::vector<std::uint8_t> masks(300000);
  for (std::size_t i = 0; i < masks.size(); ++i)
    masks[i] = static_cast<std::uint8_t>(i % 5 == 0 ? 0xFF : 1u << (i % 8));
  std::vector<std::uint32_t> nodes;
  std::vector<std::uint64_t> blocks;
  EncodeLinks(masks, &nodes, &blocks);
  ASSERT_EQ(blocks.size(), (masks.size() + kNodeBlockSize - 1) / kNodeBlockSize);
  std::uint64_t expected = 1;
  for (std::size_t i = 0; i < masks.size(); ++i) {
    ASSERT_EQ(ChildMask(nodes[i]), masks[i]);
    ASSERT_EQ(blocks[i >> kNodeBlockShift] + LinkOffset(nodes[i]), expected) << i;
    expected += static_cast<unsigned>(std::popcount(masks[i]));
  }
}

}  // namespace
}  // namespace svolod::format
