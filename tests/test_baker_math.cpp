// The vMF fit (Section 5.3) against known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "svolod/baker/normal_fit.h"

namespace svolod::baker {
namespace {

// Samples a vMF around +z with Jakob's stable inversion (Jakob 2012, "Numerically stable sampling
// of the von Mises Fisher distribution on S2").
std::vector<Vec3f> SampleVmf(float kappa, int count, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3f> out;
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
  const std::vector<Vec3f> same(10, Vec3f{0, 1, 0});
  const VmfFit sharp = FitVmf(same);
  EXPECT_EQ(sharp.kappa, kMaxKappa);
  EXPECT_FLOAT_EQ(sharp.mean_direction[1], 1.0f);
  const std::vector<Vec3f> opposite = {{0, 0, 1}, {0, 0, -1}};
  EXPECT_EQ(FitVmf(opposite).kappa, 0.0f);
  EXPECT_EQ(FitVmf({}).kappa, 0.0f);
}

}  // namespace
}  // namespace svolod::baker
