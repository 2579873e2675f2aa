// A count of voxels a bake must produce, from the triangles alone: what lets a caller skip a bake
// whose result it would throw away (an SVO larger than the triangles it replaces) without paying
// for the BVH and the rays first.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "svolod/baker/sample.h"

namespace svolod::baker {
namespace {

// Above this the column bitmap (vres^2 bits) grows past 2 MiB; such bakes cost far more than the
// bound saves, so the bound gives up (0) rather than allocate.
constexpr std::uint32_t kMaxBoundedVres = 4096;

struct Point2 {
  double u, v;
};

double EdgeFunction(const Point2& a, const Point2& b, double u, double v) {
  return (b.u - a.u) * (v - a.v) - (b.v - a.v) * (u - a.u);
}

// Columns along `axis` whose whole face lies inside one triangle's projection, added to
// `covered` (a vres x vres bitmap); returns the new total, stopping at stop_at.
std::uint64_t CoverColumns(const TriangleMesh& mesh, const SampleOptions& options, int axis,
                           std::vector<std::uint64_t>& covered, std::uint64_t stop_at) {
  const int b = (axis + 1) % 3, c = (axis + 2) % 3;
  const std::int64_t vres = options.vres;
  const double cell = static_cast<double>(options.root_size) / static_cast<double>(vres);
  std::uint64_t count = 0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    // Rays pass through where a material's coverage says so (cut-out leaves, d < 1): such a
    // triangle guarantees no hit.
    const std::uint32_t m = mesh.triangle_materials.empty() ? 0 : mesh.triangle_materials[t];
    if (m < mesh.materials.size() && HasCoverage(mesh.materials[m])) continue;
    Point2 p[3];
    for (int k = 0; k < 3; ++k) {
      const Vec3f& x = mesh.positions[tri[k]];
      p[k] = {(x[b] - options.root_min[b]) / cell, (x[c] - options.root_min[c]) / cell};
    }
    const double area = EdgeFunction(p[0], p[1], p[2].u, p[2].v);
    if (!(std::abs(area) > 0)) continue;
    const double sign = area > 0 ? 1 : -1;
    // Cells [i, i+1] x [j, j+1] with all four corners in the triangle (convex: the whole face).
    const auto lo = [&](double x) {
      return std::clamp<std::int64_t>(static_cast<std::int64_t>(std::ceil(x)), 0, vres);
    };
    const auto hi = [&](double x) {
      return std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor(x)), 0, vres);
    };
    const std::int64_t i0 = lo(std::min({p[0].u, p[1].u, p[2].u}));
    const std::int64_t i1 = hi(std::max({p[0].u, p[1].u, p[2].u}));
    const std::int64_t j0 = lo(std::min({p[0].v, p[1].v, p[2].v}));
    const std::int64_t j1 = hi(std::max({p[0].v, p[1].v, p[2].v}));
    const auto inside = [&](std::int64_t i, std::int64_t j) {
      const auto u = static_cast<double>(i), v = static_cast<double>(j);
      return sign * EdgeFunction(p[0], p[1], u, v) >= 0 &&
             sign * EdgeFunction(p[1], p[2], u, v) >= 0 &&
             sign * EdgeFunction(p[2], p[0], u, v) >= 0;
    };
    for (std::int64_t j = j0; j < j1; ++j)
      for (std::int64_t i = i0; i < i1; ++i) {
        if (!inside(i, j) || !inside(i + 1, j) || !inside(i, j + 1) || !inside(i + 1, j + 1))
          continue;
        const auto bit = static_cast<std::uint64_t>(j * vres + i);
        std::uint64_t& word = covered[bit / 64];
        const std::uint64_t mask = std::uint64_t{1} << (bit % 64);
        if (word & mask) continue;
        word |= mask;
        if (++count >= stop_at) return count;
      }
  }
  return count;
}

}  // namespace

std::uint64_t LeafVoxelLowerBound(const TriangleMesh& mesh, const SampleOptions& options,
                                  std::uint64_t stop_at) {
  if (mesh.triangles.empty() || stop_at == 0 || options.vres == 0 ||
      options.vres > kMaxBoundedVres || !(options.root_size > 0))
    return 0;
  // The rays' origins are floats in world space: far from the origin their spacing in a column
  // loses precision, and rays could collapse into fewer columns than counted here.
  float far = 0;
  for (int a = 0; a < 3; ++a)
    far = std::max(far, std::abs(options.root_min[a]) + options.root_size);
  const float cell = options.root_size / static_cast<float>(options.vres);
  if (!(std::nextafter(far, INFINITY) - far < cell / 64)) return 0;
  const std::uint64_t cells = std::uint64_t{options.vres} * options.vres;
  std::uint64_t best = 0;
  std::vector<std::uint64_t> covered;
  for (int axis = 0; axis < 3 && best < stop_at; ++axis) {
    covered.assign((cells + 63) / 64, 0);
    best = std::max(best, CoverColumns(mesh, options, axis, covered, stop_at));
  }
  return best;
}

}  // namespace svolod::baker
