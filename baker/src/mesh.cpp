#include "svolod/baker/mesh.h"

#include <algorithm>

namespace svolod::baker {

bool PolyMesh::all_triangles() const {
  return std::all_of(face_sizes.begin(), face_sizes.end(), [](std::uint32_t n) { return n == 3; });
}

Box3f ComputeBounds(const std::vector<Vec3f>& positions) {
  Box3f b;
  if (positions.empty()) return b;
  b.min = b.max = positions[0];
  for (const Vec3f& p : positions)
    for (int a = 0; a < 3; ++a) {
      b.min[a] = std::min(b.min[a], p[a]);
      b.max[a] = std::max(b.max[a], p[a]);
    }
  return b;
}

}  // namespace svolod::baker
