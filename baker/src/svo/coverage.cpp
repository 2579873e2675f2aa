// Four phases: the voxels from their first hits, the support-only voxels from their neighbours,
// each inner level from the one below, then the codes.
#include "coverage.h"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <span>

#include "svolod/format/codecs.h"
#include "svolod/format/morton.h"
#include "svolod/format/spec.h"

namespace svolod::baker {

namespace {

// The section costs a byte a node, about a tenth of a vMF bake. Where its nodes miss less than
// this fraction of full coverage on average (a closed surface's stray voxels, where its solid
// is thinner than a voxel; a solid assembly with a few thin parts), the bake leaves it out and
// those nodes are fully covered, as without coverage: a lower-poly mesh of that tenth of memory
// more would gain more.
constexpr double kWorthOneByteANode = 1.0 / 64;

// A node's coverage before it is coded, and whether a solid continues behind it.
struct Covered {
  float fraction = 1;
  bool solid = false;
};

std::uint8_t Code(const Covered& c) {
  if (c.solid) return format::kFullCoverage;
  return static_cast<std::uint8_t>(std::lround(std::clamp(c.fraction, 0.0f, 1.0f) * 255));
}

// A voxel's slab (SPEC.md, GEOMETRY) in voxel units about its centre.
struct VoxelSlab {
  float n[3];
  float d_near, d_far;
  explicit VoxelSlab(const format::GeometryRecord& g) {
    const Vec3f normal = format::DecodeOctahedral(g.normal);
    n[0] = normal.x, n[1] = normal.y, n[2] = normal.z;
    const float r = format::VoxelHalfDiagonal(1.0f);
    d_near = format::DecodePlane(g.plane_near, r);
    d_far = format::DecodePlane(g.plane_far, r);
  }
  // Whether the line along axis a through (u_b, u_c) from the centre meets the slab in the voxel.
  bool Crosses(int a, float u_b, float u_c) const {
    const float base = n[(a + 1) % 3] * u_b + n[(a + 2) % 3] * u_c;
    const float half = 0.5f * std::abs(n[a]);
    return base + half >= d_near && base - half <= d_far;
  }
};

// Calls f(face, i, j, code) for the rays of both faces of axis a through the voxel's column.
template <class F>
void ForEachColumnRay(const FirstHits& hits, const std::uint32_t cell[3], int a, F&& f) {
  const int b = (a + 1) % 3, c = (a + 2) % 3;
  const std::uint32_t row_length = hits.hi[c] - hits.lo[c] + 1;
  const std::uint32_t i0 = std::max(cell[b] * hits.n, hits.lo[b]);
  const std::uint32_t i1 = std::min(cell[b] * hits.n + hits.n - 1, hits.hi[b]);
  const std::uint32_t j0 = std::max(cell[c] * hits.n, hits.lo[c]);
  const std::uint32_t j1 = std::min(cell[c] * hits.n + hits.n - 1, hits.hi[c]);
  for (int face = 2 * a; face <= 2 * a + 1; ++face)
    for (std::uint32_t i = i0; i <= i1; ++i)
      for (std::uint32_t j = j0; j <= j1; ++j)
        f(face, i, j,
          hits.codes[hits.face_first[face] + std::uint64_t{i - hits.lo[b]} * row_length +
                     (j - hits.lo[c])]);
}

// A voxel's coverage along each axis: of the rays of both directions through its column that
// reach it (hit it first, or pass it with their first hit beyond or none) and cross its slab,
// those that hit it. The rays stopped before it say nothing about it, and those beside its slab
// pass it in the renderer whatever its coverage. The voxel is covered as much as along its most
// covered axis: a flat leaf across the voxel covers it along its normal's axis and not at all
// edge-on. A voxel no first hit lands in (all-hits bakes reach cavities with later hits) counts
// as covered.
Covered VoxelCoverage(const FirstHits& hits, const std::uint32_t cell[3], const VoxelSlab& slab) {
  // A solid behind settles it, and is the common case: test that before the fractions.
  bool solid = false;
  for (int a = 0; a < 3 && !solid; ++a)
    ForEachColumnRay(hits, cell, a, [&](int, std::uint32_t, std::uint32_t, std::uint32_t code) {
      solid |= code == (cell[a] | FirstHits::kEntersSolid);
    });
  if (solid) return {1, true};
  Covered out{0, false};
  bool any_hit = false;
  const float cell_width = 1.0f / static_cast<float>(hits.n);
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    std::uint32_t hit = 0, reached = 0;
    ForEachColumnRay(
        hits, cell, a, [&](int face, std::uint32_t i, std::uint32_t j, std::uint32_t code) {
          const std::uint32_t at = code & ~FirstHits::kEntersSolid;
          if (at == cell[a]) {
            ++hit, ++reached;
          } else if (at == FirstHits::kMiss || (face % 2 == 0 ? at > cell[a] : at < cell[a])) {
            // Where the ray runs, from the voxel's centre in voxel units.
            const auto [jitter_b, jitter_c] = RayJitter(hits.seed, face, i, j);
            const float u_b =
                (static_cast<float>(i - cell[b] * hits.n) + jitter_b) * cell_width - 0.5f;
            const float u_c =
                (static_cast<float>(j - cell[c] * hits.n) + jitter_c) * cell_width - 0.5f;
            reached += slab.Crosses(a, u_b, u_c);
          }
        });
    if (hit > 0) {
      any_hit = true;
      out.fraction = std::max(out.fraction, static_cast<float>(hit) / static_cast<float>(reached));
    }
  }
  if (!any_hit) out.fraction = 1;
  return out;
}

// Octants 0..7 (bit a: +a half) as the two children of each column along axis a.
constexpr std::array<std::array<std::array<int, 2>, 4>, 3> kColumns = [] {
  std::array<std::array<std::array<int, 2>, 4>, 3> t{};
  for (int a = 0; a < 3; ++a) {
    int column = 0;
    for (int o = 0; o < 8; ++o)
      if (!(o >> a & 1)) t[a][column++] = {o, o | 1 << a};
  }
  return t;
}();

// An inner node from its children: along each axis, each of the four columns of two children
// stops a ray that either child stops (independently: 1 - (1 - c0)(1 - c1)), and the node is
// covered as its columns' mean along its most covered axis. A solid behind any child is behind
// the node.
Covered InnerCoverage(const std::array<Covered, 8>& child, std::uint8_t mask) {
  Covered out{0, false};
  for (int o = 0; o < 8; ++o)
    if (mask >> o & 1) out.solid |= child[static_cast<std::size_t>(o)].solid;
  for (int a = 0; a < 3; ++a) {
    float sum = 0;
    for (const auto& [o0, o1] : kColumns[static_cast<std::size_t>(a)]) {
      const float c0 = mask >> o0 & 1 ? child[static_cast<std::size_t>(o0)].fraction : 0;
      const float c1 = mask >> o1 & 1 ? child[static_cast<std::size_t>(o1)].fraction : 0;
      sum += 1 - (1 - c0) * (1 - c1);
    }
    out.fraction = std::max(out.fraction, sum / 4);
  }
  return out;
}

// A support-only voxel: no first hit lands in it, so no ray found content there and it stops
// none, unless it closes the shell of a solid behind a neighbour with samples of its own (it is
// there for that shell's watertightness, build_svo.cpp's AddSupportKeys).
Covered SupportCoverage(const std::uint32_t cell[3], std::span<const std::uint64_t> voxel_cells,
                        const std::vector<bool>& own_samples, std::span<const Covered> voxels,
                        std::uint32_t vres) {
  for (int d = 0; d < 27; ++d) {
    const std::int64_t nb[3] = {std::int64_t{cell[0]} + d % 3 - 1,
                                std::int64_t{cell[1]} + d / 3 % 3 - 1,
                                std::int64_t{cell[2]} + d / 9 - 1};
    if (d == 13 || std::any_of(std::begin(nb), std::end(nb),
                               [&](std::int64_t x) { return x < 0 || x >= vres; }))
      continue;
    const std::uint64_t code =
        format::MortonEncode(static_cast<std::uint32_t>(nb[0]), static_cast<std::uint32_t>(nb[1]),
                             static_cast<std::uint32_t>(nb[2]));
    const auto it = std::lower_bound(voxel_cells.begin(), voxel_cells.end(), code);
    if (it == voxel_cells.end() || *it != code) continue;
    const auto u = static_cast<std::size_t>(it - voxel_cells.begin());
    if (own_samples[u] && voxels[u].solid) return {1, true};
  }
  return {0, false};
}

}  // namespace

NodeCoverageCodes NodeCoverage(const FirstHits& hits, const format::Topology& topology,
                               const std::vector<bool>& own_samples,
                               std::span<const format::GeometryRecord> voxel_records) {
  const std::uint64_t n_inner = topology.inner_node_count();
  const std::uint64_t n_voxels = topology.voxel_count();
  if (hits.empty() || n_voxels == 0) return {};
  std::vector<Covered> covered(n_inner + n_voxels);
  const auto voxel_cells = std::span(topology.cells).subspan(n_inner);
  const auto voxels = std::span(covered).subspan(n_inner);
  oneapi::tbb::parallel_for(std::uint64_t{0}, n_voxels, [&](std::uint64_t v) {
    if (!own_samples[v]) return;
    std::uint32_t cell[3];
    format::MortonDecode(voxel_cells[v], &cell[0], &cell[1], &cell[2]);
    voxels[v] = VoxelCoverage(hits, cell, VoxelSlab(voxel_records[v]));
  });
  oneapi::tbb::parallel_for(std::uint64_t{0}, n_voxels, [&](std::uint64_t v) {
    if (own_samples[v]) return;
    std::uint32_t cell[3];
    format::MortonDecode(voxel_cells[v], &cell[0], &cell[1], &cell[2]);
    voxels[v] = SupportCoverage(cell, voxel_cells, own_samples, voxels, 1u << topology.depth);
  });
  const std::vector<std::uint64_t> first_child = format::FirstChildIndices(topology.child_masks);
  std::uint64_t level_end = n_inner;
  for (std::uint32_t level = topology.depth; level-- > 0;) {
    const std::uint64_t level_begin = level_end - topology.level_counts[level];
    oneapi::tbb::parallel_for(level_begin, level_end, [&](std::uint64_t i) {
      const std::uint8_t mask = topology.child_masks[i];
      std::array<Covered, 8> child{};
      std::uint64_t next = first_child[i];
      for (int o = 0; o < 8; ++o)
        if (mask >> o & 1) child[static_cast<std::size_t>(o)] = covered[next++];
      covered[i] = InnerCoverage(child, mask);
    });
    level_end = level_begin;
  }
  std::vector<std::uint8_t> codes(covered.size());
  std::transform(covered.begin(), covered.end(), codes.begin(), Code);
  NodeCoverageCodes out;
  double uncovered = 0;
  for (const std::uint8_t c : codes) {
    uncovered += format::kFullCoverage - c;
    out.partly_covered += c != format::kFullCoverage;
  }
  if (uncovered >= kWorthOneByteANode * format::kFullCoverage * static_cast<double>(codes.size()))
    out.codes = std::move(codes);
  return out;
}

}  // namespace svolod::baker
