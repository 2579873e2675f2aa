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

std::uint32_t PackSnorm16(int qx, int qy) {
  return static_cast<std::uint32_t>(static_cast<std::uint16_t>(static_cast<std::int16_t>(qx))) |
         (static_cast<std::uint32_t>(static_cast<std::uint16_t>(static_cast<std::int16_t>(qy)))
          << 16);
}

}  // namespace

std::uint32_t EncodeOctahedral(Vec3f n) {
  const float l1 = std::abs(n.x) + std::abs(n.y) + std::abs(n.z);
  if (!(l1 > 0.0f) || !std::isfinite(l1)) return PackSnorm16(0, 0);  // +z
  float u = n.x / l1, v = n.y / l1;
  if (n.z < 0.0f) {
    const float fu = (1.0f - std::abs(v)) * SignNotZero(u);
    const float fv = (1.0f - std::abs(u)) * SignNotZero(v);
    u = fu;
    v = fv;
  }
  const Vec3f target = Normalize(n);
  // Cigolle et al. 2014, "precise" encoding: try floor/ceil in both coordinates.
  const float su = u * 32767.0f, sv = v * 32767.0f;
  std::uint32_t best = 0;
  double best_error = 1e30;
  for (int i = 0; i < 4; ++i) {
    const int qx =
        std::clamp(static_cast<int>((i & 1) ? std::ceil(su) : std::floor(su)), -32767, 32767);
    const int qy =
        std::clamp(static_cast<int>((i & 2) ? std::ceil(sv) : std::floor(sv)), -32767, 32767);
    const std::uint32_t code = PackSnorm16(qx, qy);
    // Compare squared distances, not dot products: near 1 a float dot cannot tell candidates
    // a few 1e-5 radians apart.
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

// d / r mapped from [-1, 1] to [0, 65535], unrounded.
double PlaneScale(float d, float r) {
  const double t = (static_cast<double>(d) / r + 1.0) * 0.5 * 65535.0;
  return std::clamp(t, 0.0, 65535.0);
}

}  // namespace

std::uint16_t EncodePlaneLower(float d, float r) {
  if (!(r > 0.0f) || std::isnan(d)) return 0;
  return static_cast<std::uint16_t>(std::floor(PlaneScale(d, r)));
}

std::uint16_t EncodePlaneUpper(float d, float r) {
  if (!(r > 0.0f) || std::isnan(d)) return 65535;
  return static_cast<std::uint16_t>(std::ceil(PlaneScale(d, r)));
}

}  // namespace svolod::format
