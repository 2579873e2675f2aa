// The stability suite (svolod/tools/stability.h): each known failure mode's criterion, on the
// scenes `svolod bench` reports, and the normal divergence that two of them measure with.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "support/cli.h"
#include "support/figures.h"
#include "svolod/runtime/normal_divergence.h"
#include "svolod/tools/shapes.h"
#include "svolod/tools/stability.h"

namespace svolod::tools {
namespace {

// The case holds its criterion. Its figures become the test's properties; its failure mode,
// criterion and detail go with a failure.
void ExpectHolds(const StabilityCase& c) {
  std::string figures;  // in the failure's message too: a failure seen once must say its values
  for (const StabilityFigure& f : c.figures) {
    test_support::RecordFigure(f.name, f.value);
    figures += " " + f.name + "=" + std::to_string(f.value);
  }
  if (!c.detail.empty()) ::testing::Test::RecordProperty("detail", c.detail);
  EXPECT_TRUE(c.passed) << c.failure_mode << " (" << c.criterion << "): " << c.detail
                        << "; figures:" << figures;
}

TEST(NormalDivergence, KnownAnswers) {
  runtime::NormalHistogram a, b;
  EXPECT_EQ(runtime::JensenShannonDivergence(a, b), 0);  // both empty
  a.Add({0, 0, 1});
  EXPECT_EQ(runtime::JensenShannonDivergence(a, b), 1);  // one empty
  b.Add({0, 0, 1});
  EXPECT_EQ(runtime::JensenShannonDivergence(a, b), 0);
  runtime::NormalHistogram down;
  down.Add({0, 0, -1});
  EXPECT_NEAR(runtime::JensenShannonDivergence(a, down), 1, 1e-12);  // disjoint
  // {1, 0} against {1/2, 1/2}: M = {3/4, 1/4}, JSD = H(M) - (H(P) + H(Q)) / 2 = H(M) - 1/2.
  down.Add({0, 0, 1});
  const double hm = -(0.75 * std::log2(0.75) + 0.25 * std::log2(0.25));
  EXPECT_NEAR(runtime::JensenShannonDivergence(a, down), hm - 0.5, 1e-12);
  EXPECT_NE(runtime::NormalHistogram::CellOf({1, 0, 0}),
            runtime::NormalHistogram::CellOf({0, 1, 0}));
}

TEST(NormalDivergence, SceneAgainstItselfIsZeroAndAgainstNothingIsOne) {
  const baker::TriangleMesh sphere = UvSphere(1, 24, 48);
  runtime::RenderScene a, empty;
  std::vector<Vec3f> positions, normals;
  for (const auto& p : sphere.positions) positions.push_back({p[0], p[1], p[2]});
  for (const auto& n : sphere.normals) normals.push_back({n[0], n[1], n[2]});
  const runtime::DisneyMaterial material;
  a.AddTriangles(positions, normals, sphere.triangles, {}, {&material, 1}, Transform::Identity());
  a.Commit();
  empty.Commit();
  runtime::Camera camera;
  camera.eye = {0, 0, 4};
  const auto self = runtime::MeasureNormalDivergence(a, a, camera, 16, 16, 64);
  ASSERT_GT(self.pixels, 20u);
  EXPECT_EQ(self.mean_jsd, 0);        // the same rays find the same normals
  EXPECT_GT(self.mean_jsd_floor, 0);  // other rays: the finite count shows
  const auto none = runtime::MeasureNormalDivergence(empty, a, camera, 16, 16, 64);
  EXPECT_EQ(none.pixels, self.pixels);
  // Pixels the sphere covers wholly are disjoint (1); its edge pixels share their misses.
  EXPECT_EQ(none.jsd[8 * 16 + 8], 1.0f);
  EXPECT_GT(none.mean_jsd, 0.6);
  EXPECT_LT(none.mean_jsd, 1);
  const runtime::Image map = runtime::NormalDivergenceHeatMap(none);
  EXPECT_EQ(map.width, 16);
  // A missed pixel of the sphere reads red (JSD 1), a background pixel blue (0).
  const float* centre = &map.rgb[3 * (8 * 16 + 8)];
  EXPECT_EQ(centre[0], 1.0f);
  EXPECT_EQ(centre[2], 0.0f);
  EXPECT_EQ(map.rgb[2], 1.0f);
  EXPECT_THROW(runtime::MeasureNormalDivergence(a, a, camera, 0, 16), std::invalid_argument);
}

TEST(Stability, VmfCannotHoldAnAnisotropicVoxelEllipseAndGaussCan) {
  runtime::Image figure4;
  const StabilityCase c = AnisotropicVoxel(&figure4);
  ExpectHolds(c);
  EXPECT_GT(c.Figure("jsd_vmf"), 0.05);  // the failure is visible, not noise
  EXPECT_EQ(figure4.rgb.size(), 3u * figure4.width * figure4.height);
}

TEST(Stability, GroovesHaveALowerNormalDivergenceWithEllipseAndGauss) {
  const test_support::TempDir dir;
  const StabilityCase c = GroovedSurface(dir.path());
  ExpectHolds(c);
  EXPECT_GT(c.Figure("jsd_vmf"), c.Figure("jsd_floor"));
}

TEST(Stability, ThinSheetsKeepTheirPixelsWithinABoundedBloat) {
  const test_support::TempDir dir;
  const StabilityCase c = ThinSheets(dir.path());
  ExpectHolds(c);
  EXPECT_GT(c.Figure("covered_triangles"), 0.05);
  EXPECT_GE(c.Figure("bloat"), 1);  // slabs are conservative: never thinner than the sheet
}

TEST(Stability, ClosedSurfacesHaveNoHolesAndLittleLeakWithTwoContourPlanes) {
  const test_support::TempDir dir;
  const StabilityCase c = ClosedSurfaces(dir.path());
  ExpectHolds(c);
  EXPECT_EQ(c.Figure("holes_no_contours"), 0);  // whole voxels are watertight too
}

TEST(Stability, AllHitsFindsTheCavityFirstHitLoses) {
  const StabilityCase c = Cavity();
  ExpectHolds(c);
}

TEST(Stability, SlabsOccludeBounceAndShadowRaysAsTheTrianglesDo) {
  const test_support::TempDir dir;
  const StabilityCase c = OverOcclusion(dir.path());
  ExpectHolds(c);
  EXPECT_GT(c.Figure("bounce_hit_triangles"), 0.02);  // the scene has something to occlude
}

TEST(Stability, NoNonFinitePixelAndNoFireflyBeyondTheTriangles) {
  const test_support::TempDir dir;
  const StabilityCase c = Fireflies(dir.path());
  ExpectHolds(c);
  EXPECT_GT(c.Figure("brightest_triangles"), 0);
}

TEST(Stability, ExtremesBakeAndRenderFinitePixels) {
  const test_support::TempDir dir;
  const StabilityCase c = Extremes(dir.path());
  ExpectHolds(c);
}

}  // namespace
}  // namespace svolod::tools
