// ChooseSubdivLevel: the coarsest uniform level whose micro-edges reach the bake's target.
#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "refiner.h"
#include "svolod/baker/error.h"
#include "svolod/baker/tessellate.h"

namespace svolod::baker {

// The lower median of the unique edges' lengths (lower: never finer than needed), computed in
// parallel into one array beside the edges, which nth_element partitions.
double MedianEdgeLength(const PolyMesh& cage) {
  const tessellate_detail::UniqueEdges edges = tessellate_detail::FindUniqueEdges(cage);
  if (edges.higher.empty()) return 0;
  std::vector<double> lengths(edges.higher.size());
  oneapi::tbb::parallel_for(
      oneapi::tbb::blocked_range<std::size_t>(0, edges.first.size() - 1), [&](const auto& range) {
        for (std::size_t v = range.begin(); v != range.end(); ++v) {
          const Vec3f& a = cage.positions[v];
          for (std::uint32_t k = edges.first[v]; k < edges.first[v + 1]; ++k) {
            const Vec3f& b = cage.positions[edges.higher[k]];
            double s = 0;
            for (int c = 0; c < 3; ++c) {
              const double d = static_cast<double>(a[c]) - static_cast<double>(b[c]);
              s += d * d;
            }
            lengths[k] = std::sqrt(s);
          }
        }
      });
  const auto mid = lengths.begin() + static_cast<std::ptrdiff_t>((lengths.size() - 1) / 2);
  std::nth_element(lengths.begin(), mid, lengths.end());
  return *mid;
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
