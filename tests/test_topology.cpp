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

// NODE_BLOCKS as the file holds it: the bases as little-endian u64 (records.cpp asserts a
// little-endian host).
const std::byte* AsBytes(const std::vector<std::uint64_t>& block_bases) {
  return reinterpret_cast<const std::byte*>(block_bases.data());
}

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
  std::vector<std::uint32_t> groups;
  std::vector<std::uint64_t> blocks;
  EncodeLinks(t.child_masks, &groups, &blocks);
  ASSERT_EQ(blocks, (std::vector<std::uint64_t>{1}));  // root -> global 1
  ASSERT_EQ(groups, (std::vector<std::uint32_t>{0}));  // one group, starting at its block's base
  EXPECT_EQ(FirstChildIndices(t.child_masks), (std::vector<std::uint64_t>{1, 3, 5}));
  // The stored links give the same: the group's link plus the masks before each node.
  std::vector<std::byte> masks(kNodeGroupSize, std::byte{0}), links(kNodeGroupLinkSize);
  for (std::size_t i = 0; i < t.child_masks.size(); ++i) masks[i] = std::byte{t.child_masks[i]};
  StoreU32(links.data(), groups[0]);
  for (std::uint64_t i = 0; i < 3; ++i)
    EXPECT_EQ(StoredFirstChild(masks.data(), links.data(), AsBytes(blocks), i), 1 + 2 * i);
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

TEST(Topology, PopCount64MatchesTheStandardOne) {
  EXPECT_EQ(PopCount64(0), 0u);
  EXPECT_EQ(PopCount64(~std::uint64_t{0}), 64u);
  EXPECT_EQ(PopCount64(std::uint64_t{1} << 63), 1u);
  std::uint64_t x = 0x9E3779B97F4A7C15ull;  // a splitmix sequence of words
  for (int i = 0; i < 100000; ++i) {
    x += 0x9E3779B97F4A7C15ull;
    std::uint64_t z = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    ASSERT_EQ(PopCount64(z), static_cast<unsigned>(std::popcount(z))) << z;
  }
}

TEST(Topology, LinksFollowTheIdentityAcrossBlocks) {
  // 300,001 nodes (a partial last group): every stored first child, from its group's link
  // relative to its block's base, equals the breadth-first identity.
  std::vector<std::uint8_t> masks(300001);
  for (std::size_t i = 0; i < masks.size(); ++i)
    masks[i] = static_cast<std::uint8_t>(i % 5 == 0 ? 0xFF : 1u << (i % 8));
  std::vector<std::uint32_t> groups;
  std::vector<std::uint64_t> blocks;
  EncodeLinks(masks, &groups, &blocks);
  ASSERT_EQ(blocks.size(), (masks.size() + kNodeBlockSize - 1) / kNodeBlockSize);
  ASSERT_EQ(groups.size(), (masks.size() + kNodeGroupSize - 1) / kNodeGroupSize);
  std::vector<std::byte> mask_bytes(groups.size() * kNodeGroupSize, std::byte{0});
  for (std::size_t i = 0; i < masks.size(); ++i) mask_bytes[i] = std::byte{masks[i]};
  std::vector<std::byte> link_bytes(groups.size() * kNodeGroupLinkSize);
  for (std::size_t g = 0; g < groups.size(); ++g)
    StoreU32(link_bytes.data() + kNodeGroupLinkSize * g, groups[g]);
  std::uint64_t expected = 1;
  for (std::size_t i = 0; i < masks.size(); ++i) {
    ASSERT_EQ(StoredFirstChild(mask_bytes.data(), link_bytes.data(), AsBytes(blocks), i), expected)
        << i;
    expected += static_cast<unsigned>(std::popcount(masks[i]));
  }
}

}  // namespace
}  // namespace svolod::format
