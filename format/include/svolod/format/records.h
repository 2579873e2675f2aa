// The fixed-size records of the .svo sections (SPEC.md, Sections) and their byte codecs. Records
// are packed and little-endian; Encode* writes exactly the record size, Decode* reads it.
#pragma once

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "svolod/format/codecs.h"
#include "svolod/format/disney_params.h"
#include "svolod/format/spec.h"

namespace svolod::format {

// One voxel's (or inner node's) geometry: the contour-plane codes, the octahedral n_geom and the
// index of its BRDF parameter set (kGeometryRecordSize bytes, Table 1 "Geometry").
struct GeometryRecord {
  PlaneCode plane_near = 0;
  PlaneCode plane_far = kPlaneCodeMax;
  NormalCode normal = 0;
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

// The bits set in x, in a handful of register operations (Hacker's Delight 5-2): the build
// targets baseline x86-64, where std::popcount of 64 bits is a library call, and this one is in
// every node expansion of the renderer's traversal.
constexpr unsigned PopCount64(std::uint64_t x) {
  x -= (x >> 1) & 0x5555555555555555ull;
  x = (x & 0x3333333333333333ull) + ((x >> 2) & 0x3333333333333333ull);
  x = (x + (x >> 4)) & 0x0F0F0F0F0F0F0F0Full;
  return static_cast<unsigned>((x * 0x0101010101010101ull) >> 56);
}

// The stored first child of inner node i (SPEC.md, NODES): the link of its group of eight,
// relative to its block's base, plus the children of the nodes before it in the group, counted
// in one 64-bit load of the group's masks. `masks`, `group_links` and `block_bases` are the
// NODES, NODE_GROUPS and NODE_BLOCKS sections; the caller has checked i against the inner node
// count. Saturates instead of wrapping, so that a corrupted base cannot alias a valid index.
inline std::uint64_t StoredFirstChild(const std::byte* masks, const std::byte* group_links,
                                      const std::byte* block_bases, std::uint64_t i) {
  const std::uint64_t block_base = LoadU64(block_bases + 8 * (i >> kNodeBlockShift));
  const std::uint64_t group = i >> kNodeGroupShift;
  const std::uint64_t word = LoadU64(masks + kNodeGroupSize * group);
  const unsigned before = 8 * static_cast<unsigned>(i & (kNodeGroupSize - 1));
  const std::uint64_t earlier = word & ((std::uint64_t{1} << before) - 1);
  const std::uint64_t offset =
      std::uint64_t{LoadU32(group_links + kNodeGroupLinkSize * group)} + PopCount64(earlier);
  return block_base > UINT64_MAX - offset ? UINT64_MAX : block_base + offset;
}

}  // namespace svolod::format
