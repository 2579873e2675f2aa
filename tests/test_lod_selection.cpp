// LOD selection (the paper's Section 4): Eq. (1) and (2) against hand-computed answers, the
// off-screen multiplier, the two-step aggregation on synthetic hierarchies with a known
// grouping, and the per-node overrides.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "svolod/scene/lod_selection.h"

namespace {

using namespace svolod;
using scene::BakeResolution;
using scene::DistanceToBox;
using scene::LodGroup;
using scene::LodItem;
using scene::LodMode;
using scene::LodNode;
using scene::LodSettings;
using scene::PassesLodTest;
using scene::PinholeView;
using scene::RayDiameter;
using scene::RequiredResolution;
using svolod::Box3d;

// Eye at the origin looking down -z, 90 degrees vertical field of view (tan 45 = 1), a square
// image of 100 pixels: one pixel at distance t is 2 t / 100 wide.
scene::LodView View() {
  runtime::Camera c;
  c.eye = {0, 0, 0};
  c.target = {0, 0, -1};
  c.up = {0, 1, 0};
  c.vertical_fov_degrees = 90;
  return scene::MakeLodView(c, 100, 100);
}

svolod::Box3d Cube(double x, double y, double z, double size) {
  svolod::Box3d b;
  const double c[3] = {x, y, z};
  for (int a = 0; a < 3; ++a) b.min[a] = c[a] - size / 2, b.max[a] = c[a] + size / 2;
  return b;
}

TEST(Resolution, HandComputedEquationOne) {
  // A 2 m box 10 m in front of a 90-degree camera of 500 rows: one pixel spans
  // 10 * 2 tan(45 deg) / 500 = 0.04 m, so vres = 2 / 0.04 = 50.
  PinholeView view;
  view.eye[2] = 12;
  view.vertical_fov_radians = M_PI / 2;
  view.image_height = 500;
  Box3d box;
  for (int a = 0; a < 3; ++a) box.min[a] = -1, box.max[a] = 1;
  EXPECT_NEAR(DistanceToBox(view.eye, box), 11.0, 1e-12);
  view.eye[2] = 11;
  EXPECT_NEAR(RayDiameter(view, 10.0), 0.04, 1e-12);
  EXPECT_NEAR(RequiredResolution(view, box), 50.0, 1e-9);
  // The eye inside the box needs infinite resolution: never an SVO.
  view.eye[2] = 0;
  EXPECT_TRUE(std::isinf(RequiredResolution(view, box)));
  EXPECT_FALSE(PassesLodTest(RequiredResolution(view, box), 1e6, 256));
}

TEST(Resolution, DistanceToBoxCorner) {
  Box3d box;
  for (int a = 0; a < 3; ++a) box.min[a] = 0, box.max[a] = 1;
  const Vec3d p{2, 3, -1};
  EXPECT_NEAR(DistanceToBox(p, box), std::sqrt(1.0 + 4.0 + 1.0), 1e-12);
}

TEST(Resolution, EquationTwoAndBakeResolution) {
  EXPECT_TRUE(PassesLodTest(256, 1, 256));
  EXPECT_FALSE(PassesLodTest(257, 1, 256));
  EXPECT_TRUE(PassesLodTest(700, 3, 256));
  EXPECT_FALSE(PassesLodTest(1, 0, 256));  // lambda 0: ground truth, nothing passes
  EXPECT_EQ(BakeResolution(50, 1, 256), 50u);
  EXPECT_EQ(BakeResolution(700, 3, 256), 234u);  // 233.3 rounded up
  EXPECT_EQ(BakeResolution(100, 4, 256), 25u);
  EXPECT_EQ(BakeResolution(0.1, 1, 256), 1u);
  EXPECT_EQ(BakeResolution(200, 1, 300), 200u);
  EXPECT_EQ(BakeResolution(290, 1, 256), 256u);  // never above vmax
}

TEST(LodSelection, EquationsOneAndTwoByHand) {
  const scene::LodView view = View();
  LodGroup g;
  // Extent 2, nearest point 10 away: d = 0.2, vres = 2 / 0.2 = 10 (Eq. 1).
  g.box = Cube(0, 0, -11, 2);
  LodSettings s;
  s.lambda = 1;
  s.vmax = 256;
  EXPECT_TRUE(scene::TestGroup(view, s, 1, g));
  EXPECT_NEAR(g.vres, 10, 1e-9);
  EXPECT_FALSE(g.offscreen);
  EXPECT_EQ(g.bake_vres, 10u);  // voxels of one pixel: exactly Eq. 1's vres
  s.vmax = 8;                   // 10 <= 1 * 8 fails (Eq. 2) ...
  EXPECT_FALSE(scene::TestGroup(view, s, 1, g));
  EXPECT_TRUE(scene::TestGroup(view, s, 2, g));  // ... 10 <= 2 * 8 passes
  EXPECT_EQ(g.bake_vres, 5u);                    // vres / lambda = 5, within vmax
  // The eye inside the box needs infinite resolution and never passes.
  g.box = Cube(0, 0, 0, 2);
  EXPECT_FALSE(scene::TestGroup(view, s, 100, g));
}

TEST(LodSelection, OffscreenMultiplierAppliesOnlyOutsideTheFrustum) {
  const scene::LodView view = View();
  LodSettings s;
  s.lambda = 1;
  s.vmax = 4;
  s.offscreen_multiplier = 4;
  LodGroup behind, side, front;
  behind.box = Cube(0, 0, 11, 2);  // vres 10 behind the eye
  side.box = Cube(30, 0, -11, 2);  // 45-degree half-angle: x = 30 at z = -11 is outside
  front.box = Cube(0, 0, -11, 2);
  EXPECT_TRUE(scene::TestGroup(view, s, 1, behind));  // 10 <= 1 * 4 * 4
  EXPECT_TRUE(behind.offscreen);
  EXPECT_DOUBLE_EQ(behind.lambda, 4);
  EXPECT_TRUE(scene::TestGroup(view, s, 1, side));
  EXPECT_TRUE(side.offscreen);
  EXPECT_FALSE(scene::TestGroup(view, s, 1, front));  // 10 > 4
  EXPECT_FALSE(front.offscreen);
  // A box straddling the frustum's edge is on screen.
  EXPECT_FALSE(scene::OutsideFrustum(view, Cube(11, 0, -11, 2)));
}

// A street: four near boxes that fail alone and four far boxes that pass together; the root
// fails, so the spatial hierarchy must separate near from far and group the far four.
TEST(LodSelection, AggregatesFarSiblingsIntoOneGroup) {
  std::vector<LodItem> items;
  std::vector<LodNode> nodes(9);
  nodes[0].children = {1, 2, 3, 4, 5, 6, 7, 8};
  for (int k = 0; k < 8; ++k) {
    const bool far = k >= 4;
    const double z = far ? -400.0 - 3.0 * (k - 4) : -5.0 - 2.0 * k;
    items.push_back({Cube(k % 2 ? 1.5 : -1.5, 0, z, 1), true});
    nodes[static_cast<std::size_t>(k + 1)].items = {k};
  }
  LodSettings s;
  s.lambda = 1;
  s.vmax = 4;  // near boxes need vres 4.8 to 11, the far cluster (extent 10 at 400) 1.25
  const auto sel = scene::SelectLod(nodes, std::vector<int>{0}, items, View(), s);
  ASSERT_EQ(sel.groups.size(), 1u);
  std::vector<int> grouped = sel.groups[0].items;
  std::sort(grouped.begin(), grouped.end());
  EXPECT_EQ(grouped, (std::vector<int>{4, 5, 6, 7}));
  EXPECT_EQ(sel.groups[0].node, 0);  // aggregated among node 0's children
  std::vector<int> triangles = sel.triangle_items;
  std::sort(triangles.begin(), triangles.end());
  EXPECT_EQ(triangles, (std::vector<int>{0, 1, 2, 3}));
}

TEST(LodSelection, WholeLogicalNodeBecomesOneGroup) {
  // A far block of four buildings under one node: the block itself passes and is one group.
  std::vector<LodItem> items;
  std::vector<LodNode> nodes(6);
  nodes[0].children = {1};
  nodes[1].children = {2, 3, 4, 5};
  for (int k = 0; k < 4; ++k) {
    items.push_back({Cube(k, 0, -500, 1), true});
    nodes[static_cast<std::size_t>(k + 2)].items = {k};
  }
  LodSettings s;
  const auto sel = scene::SelectLod(nodes, std::vector<int>{0}, items, View(), s);
  ASSERT_EQ(sel.groups.size(), 1u);
  EXPECT_EQ(sel.groups[0].items.size(), 4u);
  EXPECT_EQ(sel.groups[0].node, 0);  // the root passes as a whole first
  EXPECT_TRUE(sel.triangle_items.empty());
}

TEST(LodSelection, OverridesNeverAlwaysLambdaAndEmissive) {
  // Root with five far children (each passes alone) and one near child (fails alone).
  std::vector<LodItem> items;
  std::vector<LodNode> nodes(7);
  nodes[0].children = {1, 2, 3, 4, 5, 6};
  for (int k = 0; k < 5; ++k) {
    items.push_back({Cube(10.0 * k, 0, -500, 1), true});
    nodes[static_cast<std::size_t>(k + 1)].items = {k};
  }
  items.push_back({Cube(0, 0, -3, 1), true});  // item 5, near
  nodes[6].items = {5};
  nodes[1].mode = LodMode::kNever;   // far but never: triangles
  nodes[6].mode = LodMode::kAlways;  // near but always: a forced group
  nodes[2].lambda = 0;               // its own lambda 0: triangles
  items[3].bakeable = false;         // emissive: triangles whatever passes
  LodSettings s;
  s.vmax = 16;
  const auto sel = scene::SelectLod(nodes, std::vector<int>{0}, items, View(), s);
  std::vector<int> triangles = sel.triangle_items;
  std::sort(triangles.begin(), triangles.end());
  EXPECT_EQ(triangles, (std::vector<int>{0, 1, 3}));
  int forced = 0, grouped_items = 0;
  for (const auto& g : sel.groups) {
    grouped_items += static_cast<int>(g.items.size());
    if (g.forced) {
      ++forced;
      EXPECT_EQ(g.items, std::vector<int>{5});
      EXPECT_LE(g.bake_vres, 16u);  // "always" still never bakes above vmax
    }
  }
  EXPECT_EQ(forced, 1);
  EXPECT_EQ(grouped_items, 3);  // items 2, 4 (together or apart) and 5

  // A child that says "auto" under a "never" parent is decided again.
  std::vector<LodNode> tree(3);
  tree[0].children = {1};
  tree[0].mode = LodMode::kNever;
  tree[1].children = {2};
  tree[1].mode = LodMode::kAuto;
  tree[2].items = {0};
  const std::vector<LodItem> one = {{Cube(0, 0, -500, 1), true}};
  const auto sel2 = scene::SelectLod(tree, std::vector<int>{0}, one, View(), LodSettings{});
  ASSERT_EQ(sel2.groups.size(), 1u);
  EXPECT_TRUE(sel2.triangle_items.empty());
}

TEST(LodSelection, LambdaZeroIsTheGroundTruth) {
  std::vector<LodNode> nodes(1);
  nodes[0].items = {0, 1};
  nodes[0].mode = LodMode::kAlways;
  const std::vector<LodItem> items = {{Cube(0, 0, -500, 1), true}, {Cube(5, 0, -500, 1), true}};
  LodSettings s;
  s.lambda = 0;
  const auto sel = scene::SelectLod(nodes, std::vector<int>{0}, items, View(), s);
  EXPECT_TRUE(sel.groups.empty());
  EXPECT_EQ(sel.triangle_items.size(), 2u);
}

TEST(LodSelection, EveryItemEndsUpExactlyOnce) {
  // A random deep hierarchy: whatever is grouped, each item is in one group or triangles.
  std::uint64_t state = 12345;
  auto next = [&]() {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) * 0x1p-53;
  };
  std::vector<LodNode> nodes(1);
  std::vector<LodItem> items;
  for (int n = 1; n < 300; ++n) {
    const int parent = static_cast<int>(next() * n);
    nodes.emplace_back();
    nodes[static_cast<std::size_t>(parent)].children.push_back(n);
    if (next() < 0.7) {
      nodes.back().items.push_back(static_cast<int>(items.size()));
      items.push_back(
          {Cube(next() * 200 - 100, 0, -next() * 600, 0.5 + 4 * next()), next() > 0.05});
    }
    if (next() < 0.05) nodes.back().mode = next() < 0.5 ? LodMode::kNever : LodMode::kAlways;
  }
  for (double lambda : {0.5, 1.0, 4.0}) {
    LodSettings s;
    s.lambda = lambda;
    const auto sel = scene::SelectLod(nodes, std::vector<int>{0}, items, View(), s);
    std::vector<int> count(items.size(), 0);
    for (int i : sel.triangle_items) ++count[static_cast<std::size_t>(i)];
    for (const auto& g : sel.groups)
      for (int i : g.items) {
        ++count[static_cast<std::size_t>(i)];
        EXPECT_TRUE(items[static_cast<std::size_t>(i)].bakeable);
      }
    for (std::size_t i = 0; i < items.size(); ++i) EXPECT_EQ(count[i], 1) << "item " << i;
  }
}

}  // namespace
