// The fixed-size records of the .svo sections (SPEC.md, Sections) and their byte codecs. Records
// are packed and little-endian; Encode* writes exactly the record size, Decode* reads it.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "svolod/format/disney_params.h"
#include "svolod/format/spec.h"

namespace svolod::format {

// One voxel's (or inner node's) geometry: the contour-plane codes, the octahedral n_geom and the
// index of its BRDF parameter set (10 bytes, Table 1 "Geometry").
struct GeometryRecord {
  std::uint16_t plane_near = 0;
  std::uint16_t plane_far = 65535;
  std::uint32_t normal = 0;
  std::uint16_t brdf_index = 0;
};
void EncodeGeometry(const GeometryRecord& g, std::byte* out);
GeometryRecord DecodeGeometry(const std::byte* in);

// A BRDF entry (SPEC.md, BRDF): the stored scalars of kDisneyScalars at their offsets. Decoded,
// the three not stored take DisneyParams' defaults.
void EncodeBrdf(const DisneyParams& p, std::byte* out);
DisneyParams DecodeBrdf(const std::byte* in);

// A normal distribution's parameters; how many are used and what they mean depends on the file's
// Distribution: vMF {kappa}, ellipse {alpha, sigma_major, sigma_minor}, Gauss {xx,xy,xz,yy,yz,zz}.
using NormalParams = std::array<float, 6>;
void EncodeNormalParams(Distribution d, const NormalParams& p, std::byte* out);
NormalParams DecodeNormalParams(Distribution d, const std::byte* in);

// Child descriptor of an inner node (SPEC.md, NODES): 8-bit child mask, 24-bit link offset.
constexpr std::uint32_t MakeChildDescriptor(std::uint8_t mask, std::uint32_t link_offset) {
  return std::uint32_t{mask} | (link_offset << 8);
}
constexpr std::uint8_t ChildMask(std::uint32_t descriptor) {
  return static_cast<std::uint8_t>(descriptor & 0xFFu);
}
constexpr std::uint32_t LinkOffset(std::uint32_t descriptor) {
  return descriptor >> 8;
}

// Little-endian loads and stores, for unaligned fields of mapped data (records.cpp asserts a
// little-endian host). Inline: shading decodes a BRDF entry and a normal record at every SVO
// hit, and a call per field was a tenth of that.
template <class T>
inline T LoadLittle(const std::byte* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
template <class T>
inline void StoreLittle(std::byte* p, T v) {
  std::memcpy(p, &v, sizeof v);
}
inline std::uint16_t LoadU16(const std::byte* p) {
  return LoadLittle<std::uint16_t>(p);
}
inline std::uint32_t LoadU32(const std::byte* p) {
  return LoadLittle<std::uint32_t>(p);
}
inline std::uint64_t LoadU64(const std::byte* p) {
  return LoadLittle<std::uint64_t>(p);
}
inline float LoadF32(const std::byte* p) {
  return LoadLittle<float>(p);
}
inline void StoreU16(std::byte* p, std::uint16_t v) {
  StoreLittle(p, v);
}
inline void StoreU32(std::byte* p, std::uint32_t v) {
  StoreLittle(p, v);
}
inline void StoreU64(std::byte* p, std::uint64_t v) {
  StoreLittle(p, v);
}
inline void StoreF32(std::byte* p, float v) {
  StoreLittle(p, v);
}

}  // namespace svolod::format
