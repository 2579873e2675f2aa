#include "svolod/format/records.h"

#include <bit>

#include "svolod/format/codecs.h"

namespace svolod::format {

static_assert(std::endian::native == std::endian::little,
              "svolod maps files in place and assumes a little-endian host");

void EncodeGeometry(const GeometryRecord& g, std::byte* out) {
  out[geometry_offset::kPlaneNear] = static_cast<std::byte>(g.plane_near);
  out[geometry_offset::kPlaneFar] = static_cast<std::byte>(g.plane_far);
  StoreU16(out + geometry_offset::kNormal, g.normal);
  StoreU16(out + geometry_offset::kBrdfIndex, g.brdf_index);
}

GeometryRecord DecodeGeometry(const std::byte* in) {
  return {static_cast<PlaneCode>(in[geometry_offset::kPlaneNear]),
          static_cast<PlaneCode>(in[geometry_offset::kPlaneFar]),
          LoadU16(in + geometry_offset::kNormal), LoadU16(in + geometry_offset::kBrdfIndex)};
}

constexpr std::size_t StoredBytes(ParamStorage s) {
  return s == ParamStorage::kHalf ? 2 : s == ParamStorage::kUnorm8 ? 1 : 0;
}
static_assert(
    [] {
      std::size_t end = 0;
      for (const std::size_t k : kStoredScalars) {
        const DisneyScalar& s = kDisneyScalars[k];
        if (s.brdf_offset != end) return false;  // packed, in order, no gap
        end += StoredBytes(s.storage);
      }
      return end == kBrdfEntrySize;
    }(),
    "kDisneyScalars' offsets must tile the BRDF entry");

void EncodeBrdf(const DisneyParams& p, std::byte* out) {
  for (const std::size_t k : kStoredScalars) {
    const DisneyScalar& s = kDisneyScalars[k];
    if (s.storage == ParamStorage::kHalf)
      StoreU16(out + s.brdf_offset, EncodeHalf(Scalar(p, s)));
    else
      out[s.brdf_offset] = static_cast<std::byte>(EncodeUnorm8(Scalar(p, s)));
  }
}

DisneyParams DecodeBrdf(const std::byte* in) {
  DisneyParams p;
  for (const std::size_t k : kStoredScalars) {
    const DisneyScalar& s = kDisneyScalars[k];
    Scalar(p, s) = s.storage == ParamStorage::kHalf
                       ? DecodeHalf(LoadU16(in + s.brdf_offset))
                       : DecodeUnorm8(static_cast<std::uint8_t>(in[s.brdf_offset]));
  }
  return p;
}

void EncodeNormalParams(Distribution d, const NormalParams& p, std::byte* out) {
  if (d == Distribution::kVmf) {
    out[0] = static_cast<std::byte>(EncodeKappa(p[0]));
    return;
  }
  for (std::size_t i = 0; i < DistributionParamCount(d); ++i)
    StoreU16(out + 2 * i, EncodeHalf(p[i]));
}

NormalParams DecodeNormalParams(Distribution d, const std::byte* in) {
  NormalParams p{};
  if (d == Distribution::kVmf) {
    p[0] = DecodeKappa(static_cast<std::uint8_t>(in[0]));
    return p;
  }
  for (std::size_t i = 0; i < DistributionParamCount(d); ++i)
    p[i] = DecodeHalf(LoadU16(in + 2 * i));
  return p;
}

}  // namespace svolod::format
