// ChooseSubdivLevel: the coarsest uniform level whose micro-edges reach the bake's target.
#include <algorithm>
#include <bit>
#include <cmath>
#include <string>

#include "refiner.h"
#include "svolod/baker/error.h"
#include "svolod/baker/tessellate.h"

namespace svolod::baker {

// The lower median of the unique edges' lengths (lower: never finer than needed). Each key is
// overwritten by its length's bits, which order non-negative doubles as their values: a second
// array of lengths was a fifth of a dense scan's bake peak (13 MB for 1.1M triangles).
double MedianEdgeLength(const PolyMesh& cage) {
  std::vector<std::uint64_t> keys = tessellate_detail::UniqueEdgeKeys(cage);
  if (keys.empty()) return 0;
  for (std::uint64_t& key : keys) {
    const Vec3& a = cage.positions[static_cast<std::uint32_t>(key >> 32)];
    const Vec3& b = cage.positions[static_cast<std::uint32_t>(key & 0xffffffffu)];
    double s = 0;
    for (int k = 0; k < 3; ++k) {
      const double d = static_cast<double>(a[k]) - static_cast<double>(b[k]);
      s += d * d;
    }
    key = std::bit_cast<std::uint64_t>(std::sqrt(s));
  }
  const auto mid = keys.begin() + static_cast<std::ptrdiff_t>((keys.size() - 1) / 2);
  std::nth_element(keys.begin(), mid, keys.end());
  return std::bit_cast<double>(*mid);
}

int SubdivLevelForEdge(double median_edge_length, float target_edge_length, int max_level) {
  const double target = target_edge_length;
  // Each level halves the edges: go one level finer only while the halved edge still reaches
  // the target, so the micro-edge never drops below it (exact for powers of two).
  int level = 0;
  while (level < max_level && median_edge_length >= target * std::ldexp(1.0, level + 1)) ++level;
  return level;
}

int ChooseSubdivLevel(const PolyMesh& cage, float target_edge_length, int max_level) {
  ValidateCage(cage);
  if (!std::isfinite(target_edge_length) || target_edge_length <= 0)
    throw InputError(cage.source + ": target edge length " + std::to_string(target_edge_length) +
                     " for choosing the subdivision level is not positive");
  return SubdivLevelForEdge(MedianEdgeLength(cage), target_edge_length, max_level);
}

}  // namespace svolod::baker
