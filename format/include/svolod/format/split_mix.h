// Stateless hashing shared by the baker and the runtime (both depend on format alone): random
// numbers that depend only on what they are for, so bakes stay byte-identical and images the
// same whatever the thread count or the order work is done in.
#pragma once

#include <bit>
#include <cstdint>

namespace svolod::format {

// SplitMix64's finalizer (Steele, Lea and Flood 2014).
constexpr std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// The top 24 bits as a float in [0, 1).
constexpr float UnitFloat(std::uint64_t bits) {
  return static_cast<float>(bits >> 40) * 0x1p-24f;
}

// Stochastic coverage (alpha BLEND): the number in [0, 1) a ray draws against a triangle's
// alpha, from the triangle and the ray's origin and direction alone.
inline float CoverageDraw(std::uint32_t triangle, const float (&origin_direction)[6]) {
  std::uint64_t h = SplitMix64(triangle);
  for (const float x : origin_direction) h = SplitMix64(h ^ std::bit_cast<std::uint32_t>(x));
  return UnitFloat(h);
}

}  // namespace svolod::format
