// The renderer's additions to the shared vector types (svolod/math/vecmath.h): luminance, the
// shading frame and pi.
#pragma once

#include "svolod/math/vecmath.h"

namespace svolod::runtime {

constexpr float Luminance(Vec3f c) {
  return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z;
}

// An orthonormal frame (t, b, n) around a unit normal n (Duff et al. 2017): the same frame the
// format uses for the ellipse distribution (format/frame.h).
struct Frame {
  Vec3f t, b, n;
  static Frame FromNormal(Vec3f n);
  Vec3f ToLocal(Vec3f v) const { return {Dot(v, t), Dot(v, b), Dot(v, n)}; }
  Vec3f ToWorld(Vec3f v) const { return t * v.x + b * v.y + n * v.z; }
};

inline constexpr float kPi = 3.14159265358979323846f;

}  // namespace svolod::runtime
