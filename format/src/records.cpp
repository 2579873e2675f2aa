#include "svolod/format/records.h"

#include <bit>

#include "svolod/format/codecs.h"

namespace svolod::format {

static_assert(std::endian::native == std::endian::little,
              "svolod maps files in place and assumes a little-endian host");

void EncodeGeometry(const GeometryRecord& g, std::byte* out) {
  StoreU16(out + geometry_offset::kPlaneNear, g.plane_near);
  StoreU16(out + geometry_offset::kPlaneFar, g.plane_far);
  StoreU32(out + geometry_offset::kNormal, g.normal);
  StoreU16(out + geometry_offset::kBrdfIndex, g.brdf_index);
}

GeometryRecord DecodeGeometry(const std::byte* in) {
  return {LoadU16(in + geometry_offset::kPlaneNear), LoadU16(in + geometry_offset::kPlaneFar),
          LoadU32(in + geometry_offset::kNormal), LoadU16(in + geometry_offset::kBrdfIndex)};
}

void EncodeBrdf(const BrdfParams& p, std::byte* out) {
  const float halves[5] = {p.base_color[0], p.base_color[1], p.base_color[2], p.roughness,
                           p.metallic};
  for (int i = 0; i < 5; ++i) StoreU16(out + 2 * i, EncodeHalf(halves[i]));
  const float bytes[5] = {p.subsurface, p.specular, p.sheen, p.clearcoat, p.clearcoat_gloss};
  for (int i = 0; i < 5; ++i) out[10 + i] = static_cast<std::byte>(EncodeUnorm8(bytes[i]));
}

BrdfParams DecodeBrdf(const std::byte* in) {
  BrdfParams p;
  for (int i = 0; i < 3; ++i) p.base_color[i] = DecodeHalf(LoadU16(in + 2 * i));
  p.roughness = DecodeHalf(LoadU16(in + 6));
  p.metallic = DecodeHalf(LoadU16(in + 8));
  auto u8 = [&](int i) { return DecodeUnorm8(static_cast<std::uint8_t>(in[10 + i])); };
  p.subsurface = u8(0);
  p.specular = u8(1);
  p.sheen = u8(2);
  p.clearcoat = u8(3);
  p.clearcoat_gloss = u8(4);
  return p;
}

void EncodeNormalParams(Distribution d, const NormalParams& p, std::byte* out) {
  for (std::size_t i = 0; i < DistributionParamCount(d); ++i)
    StoreU16(out + 2 * i, EncodeHalf(p[i]));
}

NormalParams DecodeNormalParams(Distribution d, const std::byte* in) {
  NormalParams p{};
  for (std::size_t i = 0; i < DistributionParamCount(d); ++i)
    p[i] = DecodeHalf(LoadU16(in + 2 * i));
  return p;
}

}  // namespace svolod::format
