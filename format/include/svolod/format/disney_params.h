// The Disney BRDF parameters (Burley 2012; the paper's Section 5.2) and the one table of them
// that every stage iterates: the filter averages, the BRDF table encodes, decodes and clusters,
// the bake cache hashes, the runtime shades. A new parameter is a field here, a row of the table,
// and (if stored) a row of format/SPEC.md's BRDF table.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <utility>

namespace svolod::format {

// All eleven parameters, linear, each in [0, 1]; base_color is linear RGB. The defaults are
// Disney's, and a file's BRDF entry stores ten values (SPEC.md, BRDF): the three it does not
// store keep these defaults when decoded.
struct DisneyParams {
  std::array<float, 3> base_color = {0.8f, 0.8f, 0.8f};
  float metallic = 0;
  float subsurface = 0;
  float specular = 0.5f;
  float specular_tint = 0;
  float roughness = 0.5f;
  float anisotropic = 0;
  float sheen = 0;
  float sheen_tint = 0.5f;
  float clearcoat = 0;
  float clearcoat_gloss = 1;
};

// How a BRDF entry stores a scalar (SPEC.md, BRDF, says why each).
enum class ParamStorage : std::uint8_t {
  kHalf,       // f16
  kUnorm8,     // 8-bit linear, code / 255
  kNotStored,  // decoded as its default
};

// One scalar of DisneyParams (base_color counts as three).
struct DisneyScalar {
  std::string_view name;  // as the JSON material file spells it (base_color: its channel)
  ParamStorage storage;
  std::uint8_t brdf_offset;  // byte offset in a BRDF entry, when stored
  const float& (*of)(const DisneyParams&);
};

// Every scalar, in the order of DisneyParams' fields (the bake cache hashes them in this order).
inline constexpr std::array<DisneyScalar, 13> kDisneyScalars = {{
    {"base_color.r", ParamStorage::kHalf, 0,
     [](const DisneyParams& p) -> const float& { return p.base_color[0]; }},
    {"base_color.g", ParamStorage::kHalf, 2,
     [](const DisneyParams& p) -> const float& { return p.base_color[1]; }},
    {"base_color.b", ParamStorage::kHalf, 4,
     [](const DisneyParams& p) -> const float& { return p.base_color[2]; }},
    {"metallic", ParamStorage::kHalf, 8,
     [](const DisneyParams& p) -> const float& { return p.metallic; }},
    {"subsurface", ParamStorage::kUnorm8, 10,
     [](const DisneyParams& p) -> const float& { return p.subsurface; }},
    {"specular", ParamStorage::kUnorm8, 11,
     [](const DisneyParams& p) -> const float& { return p.specular; }},
    {"specular_tint", ParamStorage::kNotStored, 0,
     [](const DisneyParams& p) -> const float& { return p.specular_tint; }},
    {"roughness", ParamStorage::kHalf, 6,
     [](const DisneyParams& p) -> const float& { return p.roughness; }},
    {"anisotropic", ParamStorage::kNotStored, 0,
     [](const DisneyParams& p) -> const float& { return p.anisotropic; }},
    {"sheen", ParamStorage::kUnorm8, 12,
     [](const DisneyParams& p) -> const float& { return p.sheen; }},
    {"sheen_tint", ParamStorage::kNotStored, 0,
     [](const DisneyParams& p) -> const float& { return p.sheen_tint; }},
    {"clearcoat", ParamStorage::kUnorm8, 13,
     [](const DisneyParams& p) -> const float& { return p.clearcoat; }},
    {"clearcoat_gloss", ParamStorage::kUnorm8, 14,
     [](const DisneyParams& p) -> const float& { return p.clearcoat_gloss; }},
}};

// The scalar's value in a set, to read, or in a set that is not const, to write (the cast is
// then of a reference into a non-const object, which is defined).
inline float Scalar(const DisneyParams& p, const DisneyScalar& s) {
  return s.of(p);
}
inline float& Scalar(DisneyParams& p, const DisneyScalar& s) {
  return const_cast<float&>(s.of(p));
}

// Every field is in the table: a field left out would be skipped by the encoder, the clamp and
// the cache key alike.
static_assert(sizeof(DisneyParams) == kDisneyScalars.size() * sizeof(float));

inline constexpr std::size_t StoredScalarCount() {
  std::size_t n = 0;
  for (const DisneyScalar& s : kDisneyScalars) n += s.storage != ParamStorage::kNotStored;
  return n;
}

// The stored scalars, as indices into kDisneyScalars, in the order of their bytes in a BRDF entry:
// the order the clustering compares them in.
inline constexpr std::array<std::size_t, StoredScalarCount()> kStoredScalars = [] {
  std::array<std::size_t, StoredScalarCount()> stored{};
  std::size_t n = 0;
  for (std::size_t k = 0; k < kDisneyScalars.size(); ++k)
    if (kDisneyScalars[k].storage != ParamStorage::kNotStored) stored[n++] = k;
  for (std::size_t i = 1; i < n; ++i)  // insertion sort by offset: constexpr, 10 entries
    for (std::size_t j = i;
         j > 0 && kDisneyScalars[stored[j]].brdf_offset < kDisneyScalars[stored[j - 1]].brdf_offset;
         --j)
      std::swap(stored[j], stored[j - 1]);
  return stored;
}();

}  // namespace svolod::format
