#include "svolod/format/codecs.h"

#include <Imath/half.h>

#include <algorithm>
#include <cmath>

namespace svolod::format {

std::uint16_t EncodeHalf(float v) {
  return Imath::half(v).bits();
}

std::uint8_t EncodeUnorm8(float v) {
  if (!(v > 0.0f)) return 0;  // also maps NaN to 0
  return static_cast<std::uint8_t>(std::lround(std::min(v, 1.0f) * 255.0f));
}

float DecodeUnorm8(std::uint8_t code) {
  return static_cast<float>(code) / 255.0f;
}

namespace {

float SignNotZero(float v) {
  return v < 0.0f ? -1.0f : 1.0f;
}

NormalCode PackSnorm8(int qx, int qy) {
  return static_cast<NormalCode>(static_cast<std::uint8_t>(static_cast<std::int8_t>(qx)) |
                                 static_cast<std::uint8_t>(static_cast<std::int8_t>(qy)) << 8);
}

// log2(1 + kappa) per kappa code.
const double kKappaLog2Step = std::log2(1.0 + static_cast<double>(kMaxKappa)) / 255.0;

}  // namespace

Vec2f OctahedralProjection(Vec3f n) {
  const float l1 = std::abs(n.x) + std::abs(n.y) + std::abs(n.z);
  if (!(l1 > 0.0f) || !std::isfinite(l1)) return {0, 0};  // +z
  const float u = n.x / l1, v = n.y / l1;
  if (n.z >= 0.0f) return {u, v};
  return {(1.0f - std::abs(v)) * SignNotZero(u), (1.0f - std::abs(u)) * SignNotZero(v)};
}

NormalCode EncodeOctahedral(Vec3f n) {
  const auto [u, v] = OctahedralProjection(n);
  const Vec3f target = Normalize(n);
  // Cigolle et al. 2014, "precise" encoding: try floor/ceil in both coordinates.
  const float su = u * kOctahedralMax, sv = v * kOctahedralMax;
  NormalCode best = 0;
  double best_error = 1e30;
  for (int i = 0; i < 4; ++i) {
    const int qx = std::clamp(static_cast<int>((i & 1) ? std::ceil(su) : std::floor(su)),
                              -kOctahedralMax, kOctahedralMax);
    const int qy = std::clamp(static_cast<int>((i & 2) ? std::ceil(sv) : std::floor(sv)),
                              -kOctahedralMax, kOctahedralMax);
    const NormalCode code = PackSnorm8(qx, qy);
    // Squared distances, not dot products: near 1 a float dot loses the small differences.
    const Vec3f d = DecodeOctahedral(code);
    const double ex = d.x - target.x, ey = d.y - target.y, ez = d.z - target.z;
    const double error = ex * ex + ey * ey + ez * ez;
    if (error < best_error) {
      best_error = error;
      best = code;
    }
  }
  return best;
}

float VoxelHalfDiagonal(float size) {
  return size * 0.8660254037844386f;
}

namespace {

// d / r mapped from [-1, 1] to [0, kPlaneCodeMax], unrounded.
double PlaneScale(float d, float r) {
  const double t = (static_cast<double>(d) / r + 1.0) * 0.5 * kPlaneCodeMax;
  return std::clamp(t, 0.0, static_cast<double>(kPlaneCodeMax));
}

}  // namespace

PlaneCode EncodePlaneLower(float d, float r) {
  if (!(r > 0.0f) || std::isnan(d)) return 0;
  return static_cast<PlaneCode>(std::floor(PlaneScale(d, r)));
}

PlaneCode EncodePlaneUpper(float d, float r) {
  if (!(r > 0.0f) || std::isnan(d)) return kPlaneCodeMax;
  return static_cast<PlaneCode>(std::ceil(PlaneScale(d, r)));
}

std::uint8_t EncodeKappa(float kappa) {
  if (!(kappa > 0.0f)) return 0;  // also NaN
  const double code =
      std::log2(1.0 + std::min(static_cast<double>(kappa), double{kMaxKappa})) / kKappaLog2Step;
  return static_cast<std::uint8_t>(std::min(255L, std::lround(code)));
}

float DecodeKappa(std::uint8_t code) {
  return code == 255 ? kMaxKappa : static_cast<float>(std::exp2(code * kKappaLog2Step) - 1.0);
}

}  // namespace svolod::format
