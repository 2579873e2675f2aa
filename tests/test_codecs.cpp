// Codec round trips against the error bounds stated in format/SPEC.md and codecs.h.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "support/figures.h"
#include "svolod/format/codecs.h"
#include "svolod/format/morton.h"

namespace svolod::format {
namespace {

TEST(Half, RelativeErrorWithinBound) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> exponent(-14.0f, 15.9f);
  for (int i = 0; i < 200000; ++i) {
    const float v = std::exp2(exponent(rng)) * ((i & 1) ? -1.0f : 1.0f);
    const float back = DecodeHalf(EncodeHalf(v));
    EXPECT_LE(std::abs(back - v), std::abs(v) * std::exp2(-11.0f)) << v;
  }
  EXPECT_EQ(DecodeHalf(EncodeHalf(0.5f)), 0.5f);
  EXPECT_EQ(DecodeHalf(EncodeHalf(65504.0f)), 65504.0f);
  EXPECT_TRUE(std::isinf(DecodeHalf(EncodeHalf(1e6f))));
}

TEST(Unorm8, ErrorWithinHalfStepAndClamps) {
  for (int i = 0; i <= 100000; ++i) {
    const float v = static_cast<float>(i) / 100000.0f;
    EXPECT_LE(std::abs(DecodeUnorm8(EncodeUnorm8(v)) - v), 0.5f / 255.0f + 1e-7f) << v;
  }
  EXPECT_EQ(EncodeUnorm8(-3.0f), 0);
  EXPECT_EQ(EncodeUnorm8(7.0f), 255);
  EXPECT_EQ(EncodeUnorm8(std::nanf("")), 0);
  EXPECT_EQ(DecodeUnorm8(255), 1.0f);
}

// atan2(|a x b|, a . b) in double: acos of a dot product loses all precision near 0 degrees.
double AngleDegrees(Vec3f a, Vec3f b) {
  const double ax = a.x, ay = a.y, az = a.z, bx = b.x, by = b.y, bz = b.z;
  const double cx = ay * bz - az * by, cy = az * bx - ax * bz, cz = ax * by - ay * bx;
  return std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), ax * bx + ay * by + az * bz) * 180.0 /
         M_PI;
}

TEST(Octahedral, MillionRandomDirectionsWithinBound) {
  std::mt19937_64 rng(2);
  std::normal_distribution<double> g;
  double worst = 0;
  for (int i = 0; i < 1000000; ++i) {
    double x = g(rng), y = g(rng), z = g(rng);
    const double len = std::sqrt(x * x + y * y + z * z);
    const Vec3f n{static_cast<float>(x / len), static_cast<float>(y / len),
                  static_cast<float>(z / len)};
    worst = std::max(worst, AngleDegrees(n, DecodeOctahedral(EncodeOctahedral(n))));
  }
  EXPECT_LT(worst, kOctahedralMaxErrorDegrees);
  test_support::RecordFigure("worst_angle_degrees", worst);
}

TEST(Octahedral, AxesAndDegenerateInputs) {
  const Vec3f axes[] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (const Vec3f& a : axes)
    EXPECT_LT(AngleDegrees(a, DecodeOctahedral(EncodeOctahedral(a))), 1e-3);
  const Vec3f up = DecodeOctahedral(EncodeOctahedral({0, 0, 0}));
  EXPECT_FLOAT_EQ(up.z, 1.0f);
  const Vec3f nan_in = DecodeOctahedral(EncodeOctahedral({std::nanf(""), 0, 1}));
  EXPECT_FLOAT_EQ(nan_in.z, 1.0f);
  // Unnormalized input encodes its direction.
  EXPECT_LT(AngleDegrees({0, 0.6f, 0.8f}, DecodeOctahedral(EncodeOctahedral({0, 6, 8}))),
            kOctahedralMaxErrorDegrees);
}

TEST(Octahedral, EveryCodeDecodesToAUnitVector) {
  for (std::uint32_t i = 0; i <= 0xFFFFu; ++i) {
    const auto code = static_cast<NormalCode>(i);
    const Vec3f n = DecodeOctahedral(code);
    const float len = std::sqrt(n.x * n.x + n.y * n.y + n.z * n.z);
    ASSERT_NEAR(len, 1.0f, 1e-5f) << code;
  }
}

TEST(ContourPlanes, ConservativeAndWithinBound) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> size(1e-4f, 100.0f), t(-1.0f, 1.0f);
  for (int i = 0; i < 200000; ++i) {
    const float r = VoxelHalfDiagonal(size(rng));
    const float d = t(rng) * r;
    const float lo = DecodePlane(EncodePlaneLower(d, r), r);
    const float hi = DecodePlane(EncodePlaneUpper(d, r), r);
    const float slack = 1e-6f * r;  // float rounding of the decoded value
    EXPECT_LE(lo, d + slack);
    EXPECT_GE(hi, d - slack);
    EXPECT_LE(d - lo, 2 * r / kPlaneCodeMax + slack);
    EXPECT_LE(hi - d, 2 * r / kPlaneCodeMax + slack);
  }
  // Values outside the voxel clamp to its bounds; "no contour" spans it exactly.
  EXPECT_EQ(EncodePlaneLower(-5.0f, 1.0f), 0);
  EXPECT_EQ(EncodePlaneUpper(5.0f, 1.0f), kPlaneCodeMax);
  EXPECT_FLOAT_EQ(DecodePlane(0, 2.0f), -2.0f);
  EXPECT_FLOAT_EQ(DecodePlane(kPlaneCodeMax, 2.0f), 2.0f);
}

TEST(Kappa, LogScaleWithinItsRelativeBound) {
  // 1 + kappa within a factor 2^(step / 2) of the input, step = log2(1 + kMaxKappa) / 255.
  const double factor = std::exp2(std::log2(1.0 + kMaxKappa) / 255.0 / 2.0);
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> log2_kappa(-10.0, std::log2(double{kMaxKappa}));
  double worst = 1;
  for (int i = 0; i < 200000; ++i) {
    const auto kappa = static_cast<float>(std::exp2(log2_kappa(rng)));
    const double back = DecodeKappa(EncodeKappa(kappa));
    const double ratio = (1.0 + back) / (1.0 + kappa);
    worst = std::max({worst, ratio, 1 / ratio});
  }
  EXPECT_LE(worst, factor * (1 + 1e-6));
  EXPECT_LT(factor, 1.023);
  test_support::RecordFigure("worst_one_plus_kappa_factor", worst);
  // The ends: uniform stays uniform, a voxel of identical normals keeps the largest kappa.
  EXPECT_EQ(DecodeKappa(EncodeKappa(0)), 0.0f);
  EXPECT_EQ(DecodeKappa(EncodeKappa(std::nanf(""))), 0.0f);
  EXPECT_EQ(DecodeKappa(EncodeKappa(-3)), 0.0f);
  EXPECT_EQ(DecodeKappa(EncodeKappa(kMaxKappa)), kMaxKappa);
  EXPECT_EQ(DecodeKappa(EncodeKappa(1e30f)), kMaxKappa);
  // Monotone: a larger code is a larger kappa.
  for (int c = 1; c < 256; ++c)
    EXPECT_GT(DecodeKappa(static_cast<std::uint8_t>(c)),
              DecodeKappa(static_cast<std::uint8_t>(c - 1)));
}

TEST(Morton, RoundTripAndOrder) {
  std::mt19937 rng(5);
  for (int i = 0; i < 100000; ++i) {
    const std::uint32_t x = rng() & 0x1FFFFF, y = rng() & 0x1FFFFF, z = rng() & 0x1FFFFF;
    std::uint32_t a, b, c;
    MortonDecode(MortonEncode(x, y, z), &a, &b, &c);
    ASSERT_EQ(a, x);
    ASSERT_EQ(b, y);
    ASSERT_EQ(c, z);
  }
  // x in bit 0, y in bit 1, z in bit 2 (SPEC.md, Indexing).
  EXPECT_EQ(MortonEncode(1, 0, 0), 1u);
  EXPECT_EQ(MortonEncode(0, 1, 0), 2u);
  EXPECT_EQ(MortonEncode(0, 0, 1), 4u);
  EXPECT_EQ(MortonEncode(2, 0, 0), 8u);
}

}  // namespace
}  // namespace svolod::format
