// Bounds every layer enforces on its input, so that what it builds stays within what float rays
// resolve: Embree refuses rays whose origin is beyond about 1.8e18 (and asserts on them), and
// long before that a float cannot tell neighbouring surfaces apart.
#pragma once

namespace svolod::format {

// The largest coordinate magnitude a mesh vertex, a transformed instance or a camera may have.
inline constexpr float kMaxCoordinate = 1e15f;

}  // namespace svolod::format
