// Scalar and vector codecs of the .svo format, each with the error bound SPEC.md states and
// tests/test_codecs.cpp measures. Plain functions over plain values, no state.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <Imath/half.h>

#include "svolod/math/vecmath.h"

namespace svolod::format {

// IEEE binary16 through Imath::half: relative error <= 2^-11 for |v| in [6.1e-5, 65504]. The
// decoder is inline (Imath's table or F16C): shading decodes five halves at every SVO hit.
std::uint16_t EncodeHalf(float v);
inline float DecodeHalf(std::uint16_t bits) {
  return imath_half_to_float(bits);
}

// 8-bit linear quantization of a value in [0, 1] (clamped): error <= 0.5 / 255.
std::uint8_t EncodeUnorm8(float v);
float DecodeUnorm8(std::uint8_t code);

// The stored widths of the geometry record's codes (SPEC.md, GEOMETRY).
using NormalCode = std::uint16_t;
using PlaneCode = std::uint8_t;
inline constexpr int kOctahedralMax = 127;  // snorm8 per coordinate
inline constexpr int kPlaneCodeMax = 255;

// 16-bit octahedral unit vector (Meyer et al. 2010), two snorm8 coordinates, in the "precise"
// variant of Cigolle et al. 2014: of the four roundings of the projected point the one decoding
// closest to n is kept, so the angular error stays below kOctahedralMaxErrorDegrees. n need not
// be normalized; a zero vector encodes +z. A voxel's n_geom needs no more: the contour planes
// are fitted around the decoded normal, so its error widens a slab (by 2r sin(error), under 2.2%
// of a voxel) but never lets it miss a sample.
inline constexpr double kOctahedralMaxErrorDegrees = 0.7;
NormalCode EncodeOctahedral(Vec3f n);
// The octahedral map itself, unquantized: the point of [-1, 1]^2 that n projects to.
Vec2f OctahedralProjection(Vec3f n);
inline Vec3f DecodeOctahedral(NormalCode code);

// Contour-plane offsets relative to a voxel (Section 5.1). d is a signed distance from the voxel
// centre along n_geom, r the voxel's half diagonal (voxel_size * sqrt(3) / 2). Lower planes round
// down and upper planes round up so the decoded slab contains the encoded one; error <= 2r/255,
// under 0.7% of the voxel per plane and outward.
PlaneCode EncodePlaneLower(float d, float r);
PlaneCode EncodePlaneUpper(float d, float r);
inline float DecodePlane(PlaneCode code, float r);

// The vMF concentration kappa in [0, kMaxKappa] on a log scale of 8 bits: kappa = 2^(code * step)
// - 1 with step = log2(1 + kMaxKappa) / 255, so 1 + kappa is off by at most a factor 2^(step/2)
// (2.2%), and the lobe's angular width, about 1/sqrt(kappa), by 1.1%. kMaxKappa is the largest
// half float, which the fit clamps to (a voxel of identical normals, R = 1, kappa -> infinity).
inline constexpr float kMaxKappa = 65504.0f;
std::uint8_t EncodeKappa(float kappa);
float DecodeKappa(std::uint8_t code);

// Half diagonal of a cube of edge `size`: the bound r of every |dot(n, x - c)| inside it.
float VoxelHalfDiagonal(float size);

// The decoders are inline: the runtime's traversal decodes a normal and two planes for every
// slab it tests, and a call each was a tenth of its time.
inline Vec3f DecodeOctahedral(NormalCode code) {
  const auto qx = static_cast<std::int8_t>(code & 0xFFu);
  const auto qy = static_cast<std::int8_t>(code >> 8);
  constexpr float kScale = kOctahedralMax;
  float x = std::clamp(static_cast<float>(qx) / kScale, -1.0f, 1.0f);
  float y = std::clamp(static_cast<float>(qy) / kScale, -1.0f, 1.0f);
  const float z = 1.0f - std::abs(x) - std::abs(y);
  if (z < 0.0f) {
    const float fx = (1.0f - std::abs(y)) * (x < 0.0f ? -1.0f : 1.0f);
    const float fy = (1.0f - std::abs(x)) * (y < 0.0f ? -1.0f : 1.0f);
    x = fx;
    y = fy;
  }
  const float len = std::sqrt(x * x + y * y + z * z);
  return {x / len, y / len, z / len};
}

inline float DecodePlane(PlaneCode code, float r) {
  return static_cast<float>(r * (2.0 * code / kPlaneCodeMax - 1.0));
}

}  // namespace svolod::format
