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

// 32-bit octahedral unit vector (Meyer et al. 2010), the "precise" variant of Cigolle et al. 2014:
// of the four roundings of the projected point the one decoding closest to n is kept, so the
// angular error stays below 0.003 degrees. n need not be normalized; a zero vector encodes +z.
std::uint32_t EncodeOctahedral(Vec3f n);
inline Vec3f DecodeOctahedral(std::uint32_t code);

// Contour-plane offsets relative to a voxel (Section 5.1). d is a signed distance from the voxel
// centre along n_geom, r the voxel's half diagonal (voxel_size * sqrt(3) / 2). Lower planes round
// down and upper planes round up so the decoded slab contains the encoded one; error <= 2r/65535.
std::uint16_t EncodePlaneLower(float d, float r);
std::uint16_t EncodePlaneUpper(float d, float r);
inline float DecodePlane(std::uint16_t code, float r);

// Half diagonal of a cube of edge `size`: the bound r of every |dot(n, x - c)| inside it.
float VoxelHalfDiagonal(float size);

// The decoders are inline: the runtime's traversal decodes a normal and two planes for every
// slab it tests, and a call each was a tenth of its time.
inline Vec3f DecodeOctahedral(std::uint32_t code) {
  const auto qx = static_cast<std::int16_t>(code & 0xFFFFu);
  const auto qy = static_cast<std::int16_t>(code >> 16);
  float x = std::clamp(static_cast<float>(qx) / 32767.0f, -1.0f, 1.0f);
  float y = std::clamp(static_cast<float>(qy) / 32767.0f, -1.0f, 1.0f);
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

inline float DecodePlane(std::uint16_t code, float r) {
  return static_cast<float>(r * (2.0 * code / 65535.0 - 1.0));
}

}  // namespace svolod::format
