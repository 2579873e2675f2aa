// AreaWeightedNormals: n_shade of a triangle mesh from its own faces.
#include <cmath>

#include "detail.h"

namespace svolod::baker::tessellate_detail {

std::vector<Vec3f> AreaWeightedNormals(const std::vector<Vec3f>& positions,
                                       const std::vector<std::array<std::uint32_t, 3>>& triangles) {
  // The unnormalized cross product is twice the triangle's area times its normal, so summing it
  // weights each face by its area. It is taken in double (the edges of a tiny micro-triangle
  // far from the origin are exact differences there), then summed in the float result itself:
  // a vertex sums its few faces, and a double array beside it was a quarter of a level-0 bake's
  // peak, held while the cage and the mesh both were.
  std::vector<Vec3f> normals(positions.size(), Vec3f{0, 0, 0});
  for (const auto& t : triangles) {
    const Vec3f& a = positions[t[0]];
    const Vec3f& b = positions[t[1]];
    const Vec3f& c = positions[t[2]];
    const Vec3f n =
        Cast<float>(Cross(Cast<double>(b) - Cast<double>(a), Cast<double>(c) - Cast<double>(a)));
    for (std::uint32_t v : t) normals[v] += n;
  }
  for (Vec3f& n : normals) {
    const double len = std::sqrt(double(n[0]) * n[0] + double(n[1]) * n[1] + double(n[2]) * n[2]);
    if (len > 0 && std::isfinite(len))
      for (int a = 0; a < 3; ++a) n[a] = static_cast<float>(n[a] / len);
    else
      n = {0, 0, 0};
  }
  return normals;
}

}  // namespace svolod::baker::tessellate_detail
