// The paper's Eq. (1) and (2) against hand-computed answers, and the vMF fit (Section 5.3).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "svolod/baker/normal_fit.h"
#include "svolod/baker/resolution.h"

namespace svolod::baker {
namespace {

TEST(Resolution, HandComputedEquationOne) {
  // A 2 m box 10 m in front of a 90-degree camera of 500 rows: one pixel spans
  // 10 * 2 tan(45 deg) / 500 = 0.04 m, so vres = 2 / 0.04 = 50.
  PinholeView view;
  view.eye[2] = 12;
  view.vertical_fov_radians = M_PI / 2;
  view.image_height = 500;
  Box3 box;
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
  Box3 box;
  for (int a = 0; a < 3; ++a) box.min[a] = 0, box.max[a] = 1;
  const double p[3] = {2, 3, -1};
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

// Samples a vMF around +z with Jakob's stable inversion (Jakob 2012, "Numerically stable sampling
// of the von Mises Fisher distribution on S2").
std::vector<Normal3> SampleVmf(float kappa, int count, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Normal3> out;
  for (int i = 0; i < count; ++i) {
    const double xi = u(rng);
    const double w = 1.0 + std::log(xi + (1.0 - xi) * std::exp(-2.0 * kappa)) / kappa;
    const double phi = 2 * M_PI * u(rng);
    const double s = std::sqrt(std::max(0.0, 1 - w * w));
    out.push_back({static_cast<float>(s * std::cos(phi)), static_cast<float>(s * std::sin(phi)),
                   static_cast<float>(w)});
  }
  return out;
}

TEST(VmfFit, RecoversKnownKappaWithinTwoPercent) {
  std::mt19937 rng(21);
  for (float kappa : {2.0f, 10.0f, 50.0f, 300.0f}) {
    const auto normals = SampleVmf(kappa, 200000, rng);
    const VmfFit fit = FitVmf(normals);
    EXPECT_NEAR(fit.kappa, kappa, 0.02 * kappa) << kappa;
    EXPECT_NEAR(fit.mean_direction[2], 1.0f, 1e-3f);
  }
}

TEST(VmfFit, Limits) {
  const std::vector<Normal3> same(10, Normal3{0, 1, 0});
  const VmfFit sharp = FitVmf(same);
  EXPECT_EQ(sharp.kappa, kMaxKappa);
  EXPECT_FLOAT_EQ(sharp.mean_direction[1], 1.0f);
  const std::vector<Normal3> opposite = {{0, 0, 1}, {0, 0, -1}};
  EXPECT_EQ(FitVmf(opposite).kappa, 0.0f);
  EXPECT_EQ(FitVmf({}).kappa, 0.0f);
}

}  // namespace
}  // namespace svolod::baker
