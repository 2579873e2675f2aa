#include "svolod/runtime/math.h"

#include "svolod/format/frame.h"

namespace svolod::runtime {

Frame Frame::FromNormal(Vec3f n) {
  Vec3f t, b;
  format::TangentFrame({n.x, n.y, n.z}, &t, &b);
  return {{t.x, t.y, t.z}, {b.x, b.y, b.z}, n};
}

}  // namespace svolod::runtime
