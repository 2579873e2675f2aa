#include "svolod/runtime/svo_object.h"

#include <stdexcept>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "svolod/format/codecs.h"
#include "svolod/format/reader.h"
#include "svolod/format/split_mix.h"

namespace svolod::runtime {

namespace {

// Bits set in each byte value: the rank of an octant among a node's present children. A table,
// since the build targets baseline x86-64, where std::popcount is a library call.
constexpr std::array<std::uint8_t, 256> kPopCount = [] {
  std::array<std::uint8_t, 256> t{};
  for (unsigned i = 0; i < 256; ++i) t[i] = static_cast<std::uint8_t>(std::popcount(i));
  return t;
}();

// A node's integer coordinates at its level (the low bit is its octant in its parent), packed
// kCellBits to an axis so that a child's is one shift and one or: (cell << 1) |
// kOctantCell[octant], as a coordinate below 2^kMaxDepth never carries into the next axis.
constexpr unsigned kCellBits = 21;
static_assert(3 * kCellBits <= 64 && format::kMaxDepth < kCellBits);
constexpr std::uint64_t kOctantCell[8] = {0,
                                          1,
                                          1ull << kCellBits,
                                          1 | 1ull << kCellBits,
                                          1ull << 2 * kCellBits,
                                          1 | 1ull << 2 * kCellBits,
                                          1ull << kCellBits | 1ull << 2 * kCellBits,
                                          1 | 1ull << kCellBits | 1ull << 2 * kCellBits};
constexpr std::uint32_t CellCoordinate(std::uint64_t cell, int axis) {
  return static_cast<std::uint32_t>(cell >> kCellBits * axis & ((1u << kCellBits) - 1));
}

// How many subtrees an object gives RenderScene's BVH (SvoObject::subtree_count): their level
// is the deepest with at most one node per kVoxelsPerSubtree voxels, and at most kMaxSubtrees;
// below kMinVoxelsForSubtrees voxels, the root alone. Embree's BVH over them is counted in the
// scene's memory: about 1.1 KB once there are several, then about 100 B each, against the
// file's 10 B a voxel. So an object of 4,096 voxels (some 40 KB) pays under 3%, and a scene of
// thousands of small far groups keeps one primitive for each.
constexpr std::uint64_t kVoxelsPerSubtree = 512;
constexpr std::uint64_t kMinVoxelsForSubtrees = 4096;
constexpr std::uint64_t kMaxSubtrees = 512;

// kMirrored[mirror][mask]: the child mask renumbered from octants to i = octant ^ mirror.
constexpr std::array<std::array<std::uint8_t, 256>, 8> kMirrored = [] {
  std::array<std::array<std::uint8_t, 256>, 8> t{};
  for (unsigned m = 0; m < 8; ++m)
    for (unsigned mask = 0; mask < 256; ++mask)
      for (unsigned octant = 0; octant < 8; ++octant)
        if (mask >> octant & 1u) t[m][mask] |= static_cast<std::uint8_t>(1u << (octant ^ m));
  return t;
}();

}  // namespace

struct SvoObject::Impl {
  explicit Impl(format::SvoFile f) : file(std::move(f)) {
    const auto& h = file.header();
    auto section = [&](format::SectionKind kind) -> const std::byte* {
      const format::SectionInfo* s = file.FindSection(kind);
      return s && s->size > 0 ? file.SectionBytes(*s).data() : nullptr;
    };
    nodes = section(format::SectionKind::kNodes);
    node_blocks = section(format::SectionKind::kNodeBlocks);
    node_groups = section(format::SectionKind::kNodeGroups);
    geometry = section(format::SectionKind::kGeometry);
    brdf = section(format::SectionKind::kBrdf);
    brdf_count = h.brdf_entry_count;
    inner_geometry =
        h.has_inner_attributes() ? section(format::SectionKind::kInnerGeometry) : nullptr;
    coverage = h.has_coverage() ? section(format::SectionKind::kCoverage) : nullptr;
    inner_count = h.inner_node_count;
    voxel_count = h.voxel_count;
    depth = h.depth;
    for (std::uint32_t l = 0; l <= depth + 1; ++l) level_begin[l] = file.level_begin(l);
    for (std::uint32_t l = 0; l <= depth; ++l) {
      size[l] = static_cast<double>(h.root_size) / (1u << l);
      half_diagonal[l] = format::VoxelHalfDiagonal(static_cast<float>(size[l]));
    }
    if (voxel_count > 0) FindSubtrees();
  }

  // The nodes of the deepest inner level with few enough of them (kVoxelsPerSubtree), each with
  // its ancestors, walked from the root (a corrupt link drops what is below it, as traversal
  // would).
  void FindSubtrees() {
    const std::uint64_t most = voxel_count < kMinVoxelsForSubtrees
                                   ? 1
                                   : std::min(kMaxSubtrees, voxel_count / kVoxelsPerSubtree);
    for (std::uint32_t l = 1; l < depth; ++l)
      if (level_begin[l + 1] - level_begin[l] <= most) subtree_level = l;
    std::vector<NodeRef> level_nodes = {{0, 0}}, chains;  // chains: level l's ancestors
    for (std::uint32_t l = 0; l < subtree_level; ++l) {
      std::vector<NodeRef> next, next_chains;
      for (std::size_t k = 0; k < level_nodes.size(); ++k) {
        const auto children = Children(level_nodes[k].node, l);
        if (!children) continue;
        for (unsigned octant = 0; octant < 8; ++octant) {
          if (!(children->mask >> octant & 1u)) continue;
          next.push_back({children->first + kPopCount[children->mask & ((1u << octant) - 1u)],
                          level_nodes[k].cell << 1 | kOctantCell[octant]});
          next_chains.insert(next_chains.end(), chains.begin() + static_cast<std::ptrdiff_t>(k * l),
                             chains.begin() + static_cast<std::ptrdiff_t>((k + 1) * l));
          next_chains.push_back(level_nodes[k]);
        }
      }
      level_nodes = std::move(next);
      chains = std::move(next_chains);
    }
    subtrees = std::move(level_nodes);
    ancestors = std::move(chains);
  }

  // SvoFile::Children and SvoFile::Geometry inlined into traversal: they run once per visited
  // node and were a tenth of its time as calls into the validated reader. SvoFile::Open has
  // checked the section sizes against the header counts and the level counts against both
  // (level_begin[depth] == inner_count), so every index below is in bounds. Children takes an
  // inner node of `level` (level < depth) without checking it, as traversal only has the root
  // and nodes this check returned: the one check left is of the link, which puts a node's
  // children among level + 1's nodes.
  std::optional<format::NodeChildren> Children(std::uint64_t node,
                                               std::uint32_t level) const noexcept {
    const auto mask = static_cast<std::uint8_t>(nodes[node]);
    const std::uint64_t first = format::StoredFirstChild(nodes, node_groups, node_blocks, node);
    // The children, first .. first + count - 1, must lie among level + 1's n nodes: two unsigned
    // compares, as first - level_begin[level + 1] wraps for a first below them and count - 1 for
    // an empty mask.
    const std::uint64_t n = level_begin[level + 2] - level_begin[level + 1];
    const std::uint64_t count = kPopCount[mask];
    if (count - 1 >= n || first - level_begin[level + 1] > n - count) return std::nullopt;
    return format::NodeChildren{mask, first};
  }
  // The node's GEOMETRY or INNER_GEOMETRY record; nullptr where it has none.
  const std::byte* GeometryRecord(std::uint64_t node) const noexcept {
    if (node < inner_count)
      return inner_geometry ? inner_geometry + format::kGeometryRecordSize * node : nullptr;
    if (node - inner_count >= voxel_count) return nullptr;
    return geometry + format::kGeometryRecordSize * (node - inner_count);
  }

  format::SvoFile file;
  const std::byte *nodes = nullptr, *node_blocks = nullptr, *node_groups = nullptr;
  const std::byte *geometry = nullptr, *inner_geometry = nullptr, *brdf = nullptr;
  const std::byte* coverage = nullptr;  // one code per node, or null: all fully covered
  std::uint32_t brdf_count = 0;
  std::uint64_t inner_count = 0, voxel_count = 0;
  std::uint32_t depth = 0;
  std::array<std::uint64_t, format::kMaxDepth + 2> level_begin{};
  // Per level: the cube's edge (root_size / 2^level, exact) and its half diagonal.
  std::array<double, format::kMaxDepth + 1> size{};
  std::array<float, format::kMaxDepth + 1> half_diagonal{};
  // SvoObject::subtree_count's subtrees: the nodes of subtree_level, and for each in turn its
  // subtree_level ancestors, root first.
  struct NodeRef {
    std::uint64_t node, cell;
  };
  std::uint32_t subtree_level = 0;
  std::vector<NodeRef> subtrees, ancestors;
};

SvoObject::SvoObject(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SvoObject::~SvoObject() = default;

std::unique_ptr<SvoObject> SvoObject::Open(const std::filesystem::path& path) {
  auto impl = std::make_unique<Impl>(format::SvoFile::Open(path));
  impl->file.Advise(format::SvoFile::Access::kRandom);  // rays read scattered nodes
  return std::unique_ptr<SvoObject>(new SvoObject(std::move(impl)));
}

Bounds SvoObject::bounds() const {
  const auto& h = impl_->file.header();
  return {{h.bbox_min.x, h.bbox_min.y, h.bbox_min.z}, {h.bbox_max.x, h.bbox_max.y, h.bbox_max.z}};
}

float SvoObject::root_size() const {
  return impl_->file.header().root_size;
}
std::uint64_t SvoObject::file_bytes() const {
  return impl_->file.header().file_size;
}

std::uint64_t SvoObject::material_bytes() const {
  const format::SectionInfo* brdf = impl_->file.FindSection(format::SectionKind::kBrdf);
  return brdf ? brdf->size : 0;
}

std::uint32_t SvoObject::vres() const {
  return impl_->file.header().vres;
}
std::uint64_t SvoObject::voxel_count() const {
  return impl_->file.header().voxel_count;
}

std::optional<VoxelQuery> SvoObject::Locate(const std::array<float, 3>& p) const {
  const format::SvoFile& f = impl_->file;
  const auto& h = f.header();
  if (h.voxel_count == 0) return std::nullopt;
  const float origin[3] = {h.root_min.x, h.root_min.y, h.root_min.z};
  const double voxel_size = static_cast<double>(h.root_size) / h.vres;
  std::array<std::uint32_t, 3> cell{};
  for (int a = 0; a < 3; ++a) {
    const double t = std::floor((p[a] - origin[a]) / voxel_size);
    if (!(t >= 0 && t < h.vres)) return std::nullopt;
    cell[a] = static_cast<std::uint32_t>(t);
  }
  std::uint64_t node = 0;
  for (std::uint32_t level = 0; level < h.depth; ++level) {
    const auto children = f.Children(node, level);
    if (!children) return std::nullopt;
    const unsigned shift = h.depth - 1 - level;
    const unsigned octant =
        ((cell[0] >> shift) & 1u) | ((cell[1] >> shift) & 1u) << 1 | ((cell[2] >> shift) & 1u) << 2;
    if (!(children->mask & (1u << octant))) return std::nullopt;
    // Children are stored by octant; the rank of this octant among the present ones.
    const auto below = static_cast<std::uint8_t>(children->mask & ((1u << octant) - 1u));
    node = children->first + static_cast<unsigned>(std::popcount(below));
  }
  const auto geometry = f.Geometry(node);
  if (!geometry) return std::nullopt;
  VoxelQuery q;
  q.node = node;
  q.cell = cell;
  const Vec3f n = format::DecodeOctahedral(geometry->normal);
  q.n_geom = {n.x, n.y, n.z};
  const auto r = format::VoxelHalfDiagonal(static_cast<float>(voxel_size));
  q.plane_near = format::DecodePlane(geometry->plane_near, r);
  q.plane_far = format::DecodePlane(geometry->plane_far, r);
  double d = 0;
  for (int a = 0; a < 3; ++a)
    d += q.n_geom[a] * (p[a] - (origin[a] + (cell[a] + 0.5) * voxel_size));
  q.inside_slab = d >= q.plane_near && d <= q.plane_far;
  q.brdf_index = geometry->brdf_index;
  return q;
}

namespace {

struct Interval {
  float t0, t1;
  bool empty() const { return !(t0 <= t1); }
};

// Ray against an axis-aligned box; inv_dir may hold infinities for axis-parallel rays.
Interval BoxInterval(const Ray& ray, const float inv_dir[3], const double lo[3], double size,
                     Interval range) {
  for (int a = 0; a < 3; ++a) {
    const float o = ray.origin[a];
    float ta = static_cast<float>((lo[a] - o) * inv_dir[a]);
    float tb = static_cast<float>((lo[a] + size - o) * inv_dir[a]);
    if (std::isnan(ta) || std::isnan(tb)) {  // origin on the plane of an axis-parallel ray
      if (o < lo[a] || o > lo[a] + size) return {1, 0};
      continue;
    }
    if (ta > tb) std::swap(ta, tb);
    range.t0 = std::max(range.t0, ta);
    range.t1 = std::min(range.t1, tb);
  }
  return range;
}

// The spans of the eight children (index i = octant ^ mirror; bit a of i picks the side of
// axis a's mid-plane, 0 near, 1 far). A near child leaves at the plane (near_leave[a]) and a
// far one enters there (far_enter[a]); the other sides are the parent's, already in t0 and t1
// (-inf and +inf here; both for an axis the ray runs parallel to). So
// c0[i] = max(t0, enter[0][.], enter[1][.], enter[2][.]) and c1[i] likewise with min, in that
// order, as std::max / std::min evaluate them (so NaN and signed zeros come out the same).
// Returns the mask of the non-empty ones (c0 <= c1). Four lanes at a time where SSE2 is there
// (all of x86-64): these are the per-node branches a scalar loop mispredicts.
unsigned ChildSpans(float t0, float t1, const float far_enter[3], const float near_leave[3],
                    float c0[8], float c1[8]) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
#if defined(__SSE2__)
  // std::max(a, b) is (a < b ? b : a), which is _mm_max_ps(b, a); std::min(a, b) is
  // (b < a ? b : a), which is _mm_min_ps(b, a). max(-inf, x) and min(+inf, x) are x.
  const __m128 minus_inf = _mm_set1_ps(-kInf), plus_inf = _mm_set1_ps(kInf);
  const __m128 e0 = _mm_unpacklo_ps(minus_inf, _mm_set1_ps(far_enter[0]));  // -, f, -, f
  const __m128 e1 = _mm_movelh_ps(minus_inf, _mm_set1_ps(far_enter[1]));    // -, -, f, f
  const __m128 l0 = _mm_unpacklo_ps(_mm_set1_ps(near_leave[0]), plus_inf);  // n, +, n, +
  const __m128 l1 = _mm_movelh_ps(_mm_set1_ps(near_leave[1]), plus_inf);    // n, n, +, +
  const __m128 lo_near = _mm_max_ps(e1, _mm_max_ps(e0, _mm_set1_ps(t0)));
  const __m128 hi_far = _mm_min_ps(l1, _mm_min_ps(l0, _mm_set1_ps(t1)));
  const __m128 lo_far = _mm_max_ps(_mm_set1_ps(far_enter[2]), lo_near);
  const __m128 hi_near = _mm_min_ps(_mm_set1_ps(near_leave[2]), hi_far);
  _mm_storeu_ps(c0, lo_near);
  _mm_storeu_ps(c0 + 4, lo_far);
  _mm_storeu_ps(c1, hi_near);
  _mm_storeu_ps(c1 + 4, hi_far);
  return static_cast<unsigned>(_mm_movemask_ps(_mm_cmple_ps(lo_near, hi_near)) |
                               _mm_movemask_ps(_mm_cmple_ps(lo_far, hi_far)) << 4);
#else
  const float enter[3][2] = {{-kInf, far_enter[0]}, {-kInf, far_enter[1]}, {-kInf, far_enter[2]}};
  const float leave[3][2] = {{near_leave[0], kInf}, {near_leave[1], kInf}, {near_leave[2], kInf}};
  unsigned nonempty = 0;
  for (unsigned i = 0; i < 8; ++i) {
    c0[i] =
        std::max(std::max(std::max(t0, enter[0][i & 1]), enter[1][i >> 1 & 1]), enter[2][i >> 2]);
    c1[i] =
        std::min(std::min(std::min(t1, leave[0][i & 1]), leave[1][i >> 1 & 1]), leave[2][i >> 2]);
    nonempty |= unsigned{c0[i] <= c1[i]} << i;
  }
  return nonempty;
#endif
}

}  // namespace

std::optional<RayHit> SvoObject::Intersect(const Ray& ray) const {
  return Traverse(ray, /*any_hit=*/false);
}

std::size_t SvoObject::subtree_count() const {
  return impl_->subtrees.size();
}

Bounds SvoObject::subtree_bounds(std::size_t subtree) const {
  const Impl& m = *impl_;
  const auto& h = m.file.header();
  const Impl::NodeRef& s = m.subtrees[subtree];
  const double root[3] = {h.root_min.x, h.root_min.y, h.root_min.z};
  const double size = m.size[m.subtree_level];
  const Bounds all = bounds();
  Bounds b;
  for (int a = 0; a < 3; ++a) {
    const double lo = root[a] + CellCoordinate(s.cell, a) * size;
    b.min[a] = std::max(static_cast<float>(lo), all.min[a]);
    b.max[a] = std::min(static_cast<float>(lo + size), all.max[a]);
    if (!(b.min[a] <= b.max[a]))  // rounding: the node's box itself
      b.min[a] = static_cast<float>(lo), b.max[a] = static_cast<float>(lo + size);
  }
  return b;
}

std::optional<RayHit> SvoObject::IntersectSubtree(std::size_t subtree, const Ray& ray) const {
  return Traverse(ray, /*any_hit=*/false, subtree);
}

bool SvoObject::OccludedSubtree(std::size_t subtree, const Ray& ray) const {
  return Traverse(ray, /*any_hit=*/true, subtree).has_value();
}

void SvoObject::Intersect(std::span<const Ray> rays, std::span<std::optional<RayHit>> out) const {
  if (rays.size() != out.size())
    throw std::invalid_argument("SvoObject::Intersect: rays and results differ in size");
  for (std::size_t i = 0; i < rays.size(); ++i) out[i] = Traverse(rays[i], /*any_hit=*/false);
}

void SvoObject::Occluded(std::span<const Ray> rays, std::span<bool> out) const {
  if (rays.size() != out.size())
    throw std::invalid_argument("SvoObject::Occluded: rays and results differ in size");
  for (std::size_t i = 0; i < rays.size(); ++i)
    out[i] = Traverse(rays[i], /*any_hit=*/true).has_value();
}

bool SvoObject::Occluded(const Ray& ray) const {
  return Traverse(ray, /*any_hit=*/true).has_value();
}

// One function, not a list of phases like the rest of the library: this is the renderer's inner
// loop, and its phases (the per-ray setup, TestSlab, footprint_stops_at, the descent with
// child_of) share a dozen per-ray values and the stack. As lambdas they inline into the loop over
// registers; as functions each node expansion would pass them again.
std::optional<RayHit> SvoObject::Traverse(const Ray& ray, bool any_hit, std::size_t subtree) const {
  const Impl& m = *impl_;
  if (m.voxel_count == 0) return std::nullopt;
  const auto& h = m.file.header();
  const double root[3] = {h.root_min.x, h.root_min.y, h.root_min.z};
  // Where the descent starts: the root, or a subtree's node (its level's box, its ancestors
  // tested first below).
  const bool whole = subtree == kWholeTree;
  const Impl::NodeRef start = whole ? Impl::NodeRef{0, 0} : m.subtrees[subtree];
  const std::uint32_t start_level = whole ? 0 : m.subtree_level;
  double start_lo[3];
  for (int a = 0; a < 3; ++a)
    start_lo[a] = root[a] + CellCoordinate(start.cell, a) * m.size[start_level];
  float inv_dir[3];
  for (int a = 0; a < 3; ++a) inv_dir[a] = 1.0f / ray.direction[a];
  // A cone needs a finite width and spread, both >= 0 and one positive; any other descends to
  // the voxels.
  const bool lod = h.has_inner_attributes() && (ray.width > 0 || ray.spread > 0) &&
                   ray.width >= 0 && ray.spread >= 0 && std::isfinite(ray.width) &&
                   std::isfinite(ray.spread);
  const Interval start_span =
      BoxInterval(ray, inv_dir, start_lo, m.size[start_level], {ray.tmin, ray.tmax});
  if (start_span.empty()) return std::nullopt;

  // Per ray, once: the octant mirror mask of Revelles et al. 2000 (bit a set where the ray runs
  // towards -a), so that octant ^ mirror numbers a node's children from the one the ray enters
  // first (0) to the one it leaves last (7); and the axes the ray runs parallel to (1 / d
  // infinite), which split children by the side of the mid-plane the origin lies on, not by t.
  double o[3], inv[3], root_from_origin[3];
  unsigned mirror = 0, flat = 0;
  for (int a = 0; a < 3; ++a) {
    o[a] = ray.origin[a];
    inv[a] = inv_dir[a];
    root_from_origin[a] = root[a] - o[a];
    if (std::isinf(inv_dir[a])) {
      flat |= 1u << a;
      // BoxInterval leaves an infinite entry here when tmax is infinite; it is a miss.
      if (o[a] < start_lo[a] || o[a] > start_lo[a] + m.size[start_level]) return std::nullopt;
    } else if (inv_dir[a] < 0) {
      mirror |= 1u << a;
    }
  }
  constexpr unsigned kOctantsWithBit[3] = {0xAAu, 0xCCu, 0xF0u};
  constexpr float kInf = std::numeric_limits<float>::infinity();

  // The box entry and exit of the node, clipped to [tmin, tmax]; cell: its CellCoordinate's.
  constexpr auto coordinate = CellCoordinate;
  struct Entry {
    std::uint64_t node;
    std::uint64_t cell;
    std::uint32_t level;
    float t0, t1;
  };
  Entry stack[8 * (format::kMaxDepth + 1)];
  int top = 0;
  // Children entered at the same t (a ray in a shared face, along an edge, through a corner)
  // are not ordered by their slabs: keep the best hit and stop only when every pending node
  // starts beyond it (tests/test_traversal.cpp has the rays that need this).
  bool found = false;
  RayHit best;
  // The node's slab: its box interval [t0, t1] clipped by d_near <= n . (x - c) <= d_far along
  // the ray. The record is decoded only here, for nodes that can still beat the best hit.
  // Returns whether it became the best hit.
  auto TestSlab = [&](std::uint64_t node, std::uint64_t cell, std::uint32_t level, float t0,
                      float t1) {
    const std::byte* g = m.GeometryRecord(node);
    if (!g) return false;
    namespace field = format::geometry_offset;
    const Vec3f n =
        format::DecodeOctahedral(format::LoadLittle<format::NormalCode>(g + field::kNormal));
    const float r = m.half_diagonal[level];
    const float d_near =
        format::DecodePlane(format::LoadLittle<format::PlaneCode>(g + field::kPlaneNear), r);
    const float d_far =
        format::DecodePlane(format::LoadLittle<format::PlaneCode>(g + field::kPlaneFar), r);
    const float nv[3] = {n.x, n.y, n.z};
    const double size = m.size[level];
    double s0 = 0, sd = 0, from_centre[3];
    for (int a = 0; a < 3; ++a) {
      from_centre[a] = ray.origin[a] - (root[a] + (coordinate(cell, a) + 0.5) * size);
      s0 += nv[a] * from_centre[a];
      sd += nv[a] * ray.direction[a];
    }
    // A ray leaving a surface starts within the thickness of the slabs around it that bound the
    // same surface: those are that surface, not an occluder (the self-shadowing by nearby voxels
    // of the paper's Section 5.1). Around it: the origin lies in the node's box grown by its size
    // on every side.
    if (ray.leaves_surface && s0 >= d_near && s0 <= d_far &&
        std::max({std::abs(from_centre[0]), std::abs(from_centre[1]), std::abs(from_centre[2])}) <=
            1.5 * size)
      return false;
    if (std::abs(sd) < 1e-12) {
      if (s0 < d_near || s0 > d_far) return false;
    } else {
      float ta = static_cast<float>((d_near - s0) / sd);
      float tb = static_cast<float>((d_far - s0) / sd);
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
    }
    if (!(t0 <= t1)) return false;
    if (found && t0 >= best.t) return false;
    // Stochastic transparency (SPEC.md, COVERAGE): a partly covered node stops the ray with
    // probability coverage / 255, a draw that depends on the node and the ray alone, so that an
    // image does not depend on the threads or the order its rays run in.
    if (m.coverage) {
      const auto code = static_cast<std::uint8_t>(m.coverage[node]);
      if (code != format::kFullCoverage) {
        const float ray_key[6] = {ray.origin[0],    ray.origin[1],    ray.origin[2],
                                  ray.direction[0], ray.direction[1], ray.direction[2]};
        if (format::CoverageDraw(static_cast<std::uint32_t>(node ^ node >> 32), ray_key) * 255 >=
            static_cast<float>(code))
          return false;
      }
    }
    best.t = t0;
    best.node = node;
    best.level = level;
    best.node_size = static_cast<float>(size);
    best.exit_offset = static_cast<float>(d_far - (s0 + sd * t0));
    best.n_geom = {n.x, n.y, n.z};
    found = true;
    return true;
  };
  // Footprint LOD: a node no wider than the cone's radius where the ray enters it (half the
  // footprint width + t * spread) is shaded with its filtered attributes instead of
  // descending further. Not the full width: a coarse node's slab covers its whole box, more
  // than the surface inside it, so stopping at nodes as wide as the footprint over-occludes
  // bounce rays; the radius also has the lower LOD error against lambda 0 for the same render
  // time (the README's runtime section).
  // Solved for t once per ray: a node of level l stops the descent where the ray enters it at
  // max(t0, 0) >= stop_t[l], i.e. size_l <= 0.5 * (width + t * spread); the voxels always do.
  // NaN marks a level that never stops (no compare with it holds, not even at t0 = +inf).
  float stop_t[format::kMaxDepth + 1];
  constexpr float kNever = std::numeric_limits<float>::quiet_NaN();
  for (std::uint32_t l = 0; l < m.depth; ++l) {
    const float need = static_cast<float>(2 * m.size[l]) - ray.width;
    stop_t[l] = !lod ? kNever : ray.spread > 0 ? need / ray.spread : need <= 0 ? -kInf : kNever;
  }
  stop_t[m.depth] = -kInf;
  // Never at an inner node the ray starts in (entered at tmin): a wide cone stopping there takes
  // that node's one coarse slab for all that lies around its origin, and from inside a concave
  // shape (a room, a box seen from within) leaves through it: light leaks in
  // (PathTracer.LittleLightLeaksIntoAClosedSvo; the README's runtime section has the figures).
  auto footprint_stops_at = [&](std::uint32_t level, float t0) {
    return std::max(t0, 0.0f) >= stop_t[level] && (t0 > ray.tmin || level == m.depth);
  };
  // What the prefetches of a hit's shading records need, once it is final.
  auto finish = [&]() -> std::optional<RayHit> {
    if (!found) return std::nullopt;
    if (!any_hit) {
      // What ShadingAt reads at the hit (its normal record and BRDF entry, each a cache miss),
      // fetched while the renderer finishes the ray; the geometry record is in cache from the
      // slab test.
      if (const std::byte* n = m.file.NormalRecord(best.node)) __builtin_prefetch(n);
      const std::byte* g = m.GeometryRecord(best.node);
      best.brdf_index = g ? format::LoadU16(g + format::geometry_offset::kBrdfIndex) : 0;
      if (m.brdf && best.brdf_index < m.brdf_count)
        __builtin_prefetch(m.brdf + format::kBrdfEntrySize * best.brdf_index);
    }
    return best;
  };
  // A subtree's ancestors, root first: a ray whose footprint stops at one of them is its slab,
  // as the descent from the root would have found it. Each subtree under that ancestor then
  // reports the same hit.
  for (std::uint32_t l = 0; l < start_level; ++l) {
    const Impl::NodeRef& a = m.ancestors[subtree * start_level + l];
    double lo[3];
    for (int axis = 0; axis < 3; ++axis)
      lo[axis] = root[axis] + CellCoordinate(a.cell, axis) * m.size[l];
    const Interval span = BoxInterval(ray, inv_dir, lo, m.size[l], {ray.tmin, ray.tmax});
    if (span.empty()) return std::nullopt;
    if (footprint_stops_at(l, span.t0)) {
      TestSlab(a.node, a.cell, l, span.t0, span.t1);
      return finish();
    }
  }
  // The node at hand: the start, then the nearest child of each expanded node, which is taken
  // at once (its siblings are pushed), else the top of the stack.
  Entry e{start.node, start.cell, start_level, start_span.t0, start_span.t1};
  bool descend = true;
  for (;;) {
    if (!descend) {
      if (top == 0) break;
      // Field by field: the pushes below store the fields one by one, and one wide load of the
      // whole entry would wait for all of them (a failed store-to-load forward, about a tenth
      // of the traversal's time when it copied the struct).
      --top;
      e.node = stack[top].node;
      e.level = stack[top].level;
      e.t0 = stack[top].t0;
      e.t1 = stack[top].t1;
      e.cell = stack[top].cell;
    }
    descend = false;
    if (found && e.t0 > best.t) continue;
    if (footprint_stops_at(e.level, e.t0)) {  // a voxel, or the node the footprint stops at
      if (TestSlab(e.node, e.cell, e.level, e.t0, e.t1) && any_hit) return best;
      continue;
    }
    const auto children = m.Children(e.node, e.level);
    if (!children) continue;
    // Only the three mid-planes are new (Revelles et al. 2000; Laine & Karras 2010 likewise
    // derive a child's span from its parent's): on each axis a child's other face is its
    // parent's, whose entry is already in e.t0 (or exit in e.t1), since e's span is the max
    // (min) over all its faces. So a child's span is e's clipped at the mid-plane on each axis:
    // from it for a child on the far side, up to it for one on the near side. Each plane's t
    // is ((root - o) + (2 cell + 1) half) * (1 / d) in double, rounded once to float: exact
    // in double for the exact rays of the traversal test, like BoxInterval's (p - o) * (1 / d).
    const double half = m.size[e.level + 1];
    // Per axis, where the ray crosses the mid-plane: a near child leaves there and a far one
    // enters. An axis the ray runs parallel to clips nothing but may rule out a side.
    float far_enter[3], near_leave[3];
    for (int a = 0; a < 3; ++a) {
      const auto t = static_cast<float>(
          (root_from_origin[a] + (2 * coordinate(e.cell, a) + 1) * half) * inv[a]);
      far_enter[a] = t;
      near_leave[a] = t;
    }
    unsigned excluded = 0;  // octants a flat axis rules out
    if (flat)
      for (int a = 0; a < 3; ++a) {
        if (!(flat >> a & 1u)) continue;
        const double mid = root[a] + (2 * coordinate(e.cell, a) + 1) * half;
        // Closed boxes: an origin on the mid-plane is in both halves.
        if (o[a] < mid) excluded |= kOctantsWithBit[a];
        if (o[a] > mid) excluded |= ~kOctantsWithBit[a] & 0xFFu;
        far_enter[a] = -kInf;
        near_leave[a] = kInf;
      }
    // All eight spans without branches (which children a ray crosses is what a branch would
    // have to predict), then the non-empty ones among those present.
    unsigned visit = kMirrored[mirror][children->mask & ~excluded];
    float c0[8], c1[8];
    visit &= ChildSpans(e.t0, e.t1, far_enter, near_leave, c0, c1);
    // The visit order: by entry t, ties by descending octant (the order ties have always had,
    // so that rays along shared faces report the same voxel); shadow rays need none, and take
    // them by i, which along the ray only gains bits, so it is already the order of entry
    // except for children entered at the same t. An insertion sort over at most eight indices,
    // near-sorted already, about one comparison per child.
    unsigned order[8];
    int count = 0;
    while (visit) {
      const auto i = static_cast<unsigned>(std::countr_zero(visit));
      visit &= visit - 1;
      int j = count++;
      if (!any_hit)
        for (; j > 0; --j) {
          const unsigned prev = order[j - 1];
          if (!(c0[i] < c0[prev] || (c0[i] == c0[prev] && (i ^ mirror) > (prev ^ mirror)))) break;
          order[j] = prev;
        }
      order[j] = i;
    }
    const std::uint32_t child_level = e.level + 1;
    auto child_of = [&](unsigned i, std::uint64_t& cell) {
      const unsigned octant = i ^ mirror;
      cell = e.cell << 1 | kOctantCell[octant];
      return children->first + kPopCount[children->mask & ((1u << octant) - 1u)];
    };
    if (child_level == m.depth) {
      // Leaves are tested here, in that order, rather than pushed and popped at once: the same
      // hits, without their trips through the stack.
      std::uint64_t leaf[8];
      std::uint64_t cell[8];
      for (int k = 0; k < count; ++k) {
        leaf[k] = child_of(order[k], cell[k]);
        __builtin_prefetch(m.geometry + format::kGeometryRecordSize * (leaf[k] - m.inner_count));
      }
      for (int k = 0; k < count; ++k) {
        const unsigned i = order[k];
        if (found && c0[i] > best.t) break;  // the rest start later still
        if (TestSlab(leaf[k], cell[k], child_level, c0[i], c1[i]) && any_hit) return best;
      }
      continue;
    }
    // Pushed last first, so the stack pops them in order; the nearest is taken next.
    for (int k = count - 1; k >= 1; --k) {
      const unsigned i = order[k];
      Entry& c = stack[top++];
      c.node = child_of(i, c.cell);
      // What the child's pop reads first, fetched while its elder siblings run: the slab of a
      // node the footprint will stop at (footprint_stops_at), else its child mask.
      if (footprint_stops_at(child_level, c0[i]) && m.inner_geometry && c.node < m.inner_count)
        __builtin_prefetch(m.inner_geometry + format::kGeometryRecordSize * c.node);
      else
        __builtin_prefetch(m.nodes + c.node);
      c.level = child_level;
      c.t0 = c0[i];
      c.t1 = c1[i];
    }
    if (count > 0) {
      const unsigned i = order[0];
      e.node = child_of(i, e.cell);  // reads e.cell once, before it writes it
      e.level = child_level;
      e.t0 = c0[i];
      e.t1 = c1[i];
      descend = true;
    }
  }
  return finish();
}

bool SvoObject::has_inner_attributes() const {
  return impl_->file.header().has_inner_attributes();
}

std::optional<SvoObject::Shading> SvoObject::ShadingAt(const RayHit& hit) const {
  const format::SvoFile& f = impl_->file;
  const auto n = f.Normal(hit.node);
  if (!n) return std::nullopt;
  // An out-of-range index in an unverified file falls back to the first entry.
  auto b = f.Brdf(hit.brdf_index);
  if (!b) b = f.Brdf(0);
  if (!b) return std::nullopt;
  Shading s;
  s.brdf = *b;
  s.distribution = f.header().distribution;
  s.normal_params = *n;
  return s;
}

}  // namespace svolod::runtime
