// The runtime's random numbers: PCG32, seeded per pixel and sample.
#pragma once

#include <algorithm>
#include <cstdint>

#include "svolod/runtime/math.h"

namespace svolod::runtime {

// PCG32 (O'Neill 2014): small, fast, and seeded per pixel and sample so that the image does not
// depend on the thread count or the tile order.
class Pcg32 {
 public:
  Pcg32(std::uint64_t seed, std::uint64_t stream) : inc_((stream << 1u) | 1u) {
    Next();
    state_ += seed;
    Next();
  }
  std::uint32_t Next() {
    const std::uint64_t old = state_;
    state_ = old * 6364136223846793005ull + inc_;
    const auto xorshifted = static_cast<std::uint32_t>(((old >> 18u) ^ old) >> 27u);
    const auto rot = static_cast<std::uint32_t>(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((32 - rot) & 31));
  }
  float Uniform() { return std::min(0.99999994f, static_cast<float>(Next()) * 0x1p-32f); }
  Vec2f Uniform2() { return {Uniform(), Uniform()}; }

 private:
  std::uint64_t state_ = 0, inc_;
};

}  // namespace svolod::runtime
