// Three phases over plain arrays: weld vertices by position, join each triangle's vertices into
// components (union-find), then XOR a hash of every edge into its component: each edge of a
// closed component occurs an even number of times and cancels.
#include "svolod/baker/mesh_components.h"

#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <numeric>

#include "svolod/format/split_mix.h"

namespace svolod::baker {

namespace {

// Relative to the largest coordinate's magnitude: some ten float roundings.
constexpr float kWeldTolerance = 1e-6f;

struct UnionFind {
  std::vector<std::uint32_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) {
    std::iota(parent.begin(), parent.end(), std::uint32_t{0});
  }
  std::uint32_t Find(std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];  // path halving
    return x;
  }
  void Join(std::uint32_t a, std::uint32_t b) {
    a = Find(a), b = Find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

// Vertices closer than `tolerance` along every axis are one vertex: a seam's copies computed
// along different paths (a UV sphere's first and last meridians) differ in their last bits.
// Each vertex is listed under the cell of a grid 64 * tolerance wide that holds it, and under the
// neighbouring cell along each axis where it lies within the tolerance of the cell's face; the
// list sorted by cell (in parallel, and the same on any thread count), the vertices listed under
// one cell are compared.
UnionFind WeldByPosition(const std::vector<Vec3f>& positions, float tolerance,
                         const std::vector<std::uint8_t>& candidate) {
  const std::size_t n = positions.size();
  const double cell_size = 64.0 * std::max(tolerance, std::numeric_limits<float>::min());
  struct Entry {
    std::uint64_t cell;  // a hash of the cell's coordinates
    std::uint32_t vertex;
    bool operator<(const Entry& o) const {
      return cell != o.cell ? cell < o.cell : vertex < o.vertex;
    }
  };
  auto hash = [](const std::int64_t c[3]) {
    return format::SplitMix64(
        static_cast<std::uint64_t>(c[0]) ^
        format::SplitMix64(static_cast<std::uint64_t>(c[1]) ^
                           format::SplitMix64(static_cast<std::uint64_t>(c[2]))));
  };
  // Per vertex, its cell and the axes (bit a) along which it is listed in the neighbour, whose
  // direction is bit 3 + a.
  auto place = [&](const Vec3f& p, std::int64_t cell[3]) {
    unsigned near = 0;
    for (int a = 0; a < 3; ++a) {
      const double t = p[a] / cell_size;
      cell[a] = static_cast<std::int64_t>(std::floor(t));
      const double offset = (t - static_cast<double>(cell[a])) * cell_size;
      if (offset < tolerance)
        near |= 1u << a;
      else if (cell_size - offset < tolerance)
        near |= 1u << a | 8u << a;
    }
    return near;
  };
  std::vector<std::uint8_t> entries_of(n);
  oneapi::tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
    std::int64_t cell[3];
    entries_of[i] = static_cast<std::uint8_t>(
        candidate[i] ? 1u << std::popcount(place(positions[i], cell) & 7u) : 0u);
  });
  std::vector<std::size_t> first(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) first[i + 1] = first[i] + entries_of[i];
  std::vector<std::uint8_t>().swap(entries_of);
  std::vector<Entry> entries(first[n]);
  oneapi::tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
    if (!candidate[i]) return;
    std::int64_t cell[3];
    const unsigned near = place(positions[i], cell);
    std::size_t next = first[i];
    for (unsigned subset = 0; subset < 8; ++subset) {
      if (subset & ~near & 7u) continue;
      std::int64_t c[3];
      for (int a = 0; a < 3; ++a)
        c[a] = cell[a] + (subset >> a & 1 ? (near >> (3 + a) & 1 ? 1 : -1) : 0);
      entries[next++] = {hash(c), static_cast<std::uint32_t>(i)};
    }
  });
  std::vector<std::size_t>().swap(first);
  oneapi::tbb::parallel_sort(entries.begin(), entries.end());
  UnionFind weld(n);
  auto close = [&](const Vec3f& p, const Vec3f& q) {
    for (int a = 0; a < 3; ++a)
      if (!(std::abs(p[a] - q[a]) <= tolerance)) return false;
    return true;
  };
  for (std::size_t begin = 0, end = 0; begin < entries.size(); begin = end) {
    for (end = begin + 1; end < entries.size() && entries[end].cell == entries[begin].cell; ++end) {
    }
    for (std::size_t a = begin; a < end; ++a)
      for (std::size_t b = a + 1; b < end; ++b)
        if (close(positions[entries[a].vertex], positions[entries[b].vertex]))
          weld.Join(entries[a].vertex, entries[b].vertex);
  }
  return weld;
}

}  // namespace

namespace {

// Phases 2 and 3 with vertex v standing for weld(v): each triangle's component, | open.
template <class Weld>
std::vector<std::uint32_t> LabelComponents(const TriangleMesh& mesh, const Weld& weld) {
  UnionFind components(mesh.positions.size());
  for (const auto& t : mesh.triangles) {
    components.Join(weld(t[0]), weld(t[1]));
    components.Join(weld(t[0]), weld(t[2]));
  }
  // Join links a root to a smaller index, so every vertex's root is its parent's, found in one
  // pass upwards.
  std::vector<std::uint32_t>& root = components.parent;
  for (std::size_t v = 0; v < root.size(); ++v) root[v] = root[root[v]];
  std::vector<std::uint32_t> out(mesh.triangles.size());
  // In blocks of triangles in parallel, each block's hashes summed while its triangles stay in
  // one component (meshes list a component's triangles together); then per component, in block
  // order.
  constexpr std::size_t kBlock = 1 << 14;
  const std::size_t blocks = (mesh.triangles.size() + kBlock - 1) / kBlock;
  std::vector<std::vector<std::pair<std::uint32_t, std::uint64_t>>> sums(blocks);
  oneapi::tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t block) {
    auto& block_sums = sums[block];
    const std::size_t end = std::min(mesh.triangles.size(), (block + 1) * kBlock);
    for (std::size_t f = block * kBlock; f < end; ++f) {
      const auto& t = mesh.triangles[f];
      const std::uint32_t r = root[weld(t[0])];
      std::uint64_t hash = 0;
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = weld(t[k]), b = weld(t[(k + 1) % 3]);
        if (a != b)
          hash ^= format::SplitMix64(std::uint64_t{std::min(a, b)} << 32 | std::max(a, b));
      }
      if (block_sums.empty() || block_sums.back().first != r) block_sums.push_back({r, 0});
      block_sums.back().second ^= hash;
      out[f] = r;
    }
  });
  std::vector<std::pair<std::uint32_t, std::uint64_t>> all;
  for (const auto& block_sums : sums) all.insert(all.end(), block_sums.begin(), block_sums.end());
  std::vector<std::vector<std::pair<std::uint32_t, std::uint64_t>>>().swap(sums);
  std::sort(all.begin(), all.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  std::vector<std::uint32_t> open;  // sorted
  for (std::size_t i = 0, j = 0; i < all.size(); i = j) {
    std::uint64_t hash = 0;
    for (j = i; j < all.size() && all[j].first == all[i].first; ++j) hash ^= all[j].second;
    if (hash != 0) open.push_back(all[i].first);
  }
  oneapi::tbb::parallel_for(std::size_t{0}, out.size(), [&](std::size_t f) {
    const bool is_open = !open.empty() && std::binary_search(open.begin(), open.end(), out[f]);
    out[f] = (out[f] & kComponentIdMask) | (is_open ? kOpenComponentBit : 0u);
  });
  return out;
}

}  // namespace

// The mesh as indexed first: closed as it is (an indexed closed mesh, a tessellated cage), it
// needs no weld, which costs more than the rest. Else the vertices of its open components are
// welded and it is labelled again.
std::vector<std::uint32_t> MeshComponents(const TriangleMesh& mesh) {
  std::vector<std::uint32_t> labels = LabelComponents(mesh, [](std::uint32_t v) { return v; });
  std::vector<std::uint8_t> candidate(mesh.positions.size(), 0);
  bool any_open = false;
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    if (!(labels[f] & kOpenComponentBit)) continue;
    any_open = true;
    for (const std::uint32_t v : mesh.triangles[f]) candidate[v] = 1;
  }
  if (!any_open) return labels;
  const Box3f bounds = ComputeBounds(mesh.positions);
  float extent = 0;
  for (int a = 0; a < 3; ++a)
    extent = std::max({extent, std::abs(bounds.min[a]), std::abs(bounds.max[a])});
  UnionFind welded = WeldByPosition(mesh.positions, kWeldTolerance * extent, candidate);
  std::vector<std::uint32_t>().swap(labels);
  std::vector<std::uint8_t>().swap(candidate);
  std::vector<std::uint32_t>& weld = welded.parent;
  for (std::size_t v = 0; v < weld.size(); ++v) weld[v] = weld[weld[v]];  // as in LabelComponents
  return LabelComponents(mesh, [&](std::uint32_t v) { return weld[v]; });
}

}  // namespace svolod::baker
