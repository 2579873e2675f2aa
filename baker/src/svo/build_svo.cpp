#include "svolod/baker/build_svo.h"

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/enumerable_thread_specific.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/parallel_reduce.h>
#include <oneapi/tbb/parallel_sort.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>

#include "coverage.h"
#include "svolod/baker/material_eval.h"
#include "svolod/baker/normal_fit.h"
#include "svolod/format/codecs.h"
#include "svolod/format/morton.h"

namespace svolod::baker {

namespace {

constexpr std::size_t kParams = format::kStoredScalars.size();
constexpr std::uint32_t kSupportFlag = 1u << 31;  // marks a key as a neighbour's support sample
// The children of a node more than this many levels above the voxels are filtered in parallel,
// the subtrees below by one thread each.
constexpr std::uint32_t kSerialSubtreeLevels = 3;
constexpr std::size_t kSlabChunk = std::size_t{1} << 16;  // keys of one task of a node's slab

// A mixture of BRDFs reflects the mean of its members' diffuse albedo, base_color (1 - metallic),
// and of their normal-incidence specular reflectance, F0 = lerp(0.08 specular, base_color,
// metallic) (Burley 2012; runtime/shading/disney_brdf.cpp), since both enter the Disney BRDF
// linearly. So a node sums those two colours, and its mean (base_color, metallic) is solved back
// from their means (DisneyFromAlbedoAndF0). Summing base_color and metallic themselves gave a voxel
// of wall and dark mirror (a recessed window's frame) half the wall's diffuse albedo and 4.7
// times the F0 of the mixture. The other scalars are plain means; the mean metallic only picks
// between two solutions.
constexpr std::size_t kDiffuse = 0;   // 3 sums: base_color (1 - metallic)
constexpr std::size_t kF0 = 3;        // 3 sums: lerp(0.08 specular, base_color, metallic)
constexpr std::size_t kMetallic = 6;  // 1 sum: metallic
constexpr std::size_t kOthers = 7;    // then the stored scalars but base_color and metallic
constexpr std::size_t kOtherScalars = 6;
constexpr std::size_t kSums = kOthers + kOtherScalars;
constexpr float kDielectricF0PerSpecular = 0.08f;

// Per stored scalar (format::kStoredScalars), whether it is base_color's or metallic.
constexpr std::array<bool, kParams> kAlbedoOrMetallic = [] {
  std::array<bool, kParams> t{};
  for (std::size_t k = 0; k < kParams; ++k) {
    const std::string_view name = format::kDisneyScalars[format::kStoredScalars[k]].name;
    t[k] = name.starts_with("base_color") || name == "metallic";
  }
  return t;
}();
static_assert(kParams == kOtherScalars + 4, "base_color (3) and metallic are solved from sums");

// The (base_color, metallic) whose diffuse albedo and F0 are `diffuse` and `f0` for a dielectric
// F0 of a = 0.08 specular. In luminance (d, f), metallic m solves a (1 - m)^2 + d m - f (1 - m)
// = 0 (base = d / (1 - m) in a (1 - m) + base m = f). Both roots can hold: a dark dielectric
// (d < a, f = a) is also half a metal of twice its colour, a dark metal (d = 0, f < a) also a
// dielectric, so the root in [0, 1] nearest the samples' mean metallic is taken, and that mean
// itself where there is none. Each channel's base_color is then the least-squares solution of
// its two equations, (1 - m) d + m (f0 - a (1 - m)) over (1 - m)^2 + m^2: d at m = 0, f0 at 1.
void DisneyFromAlbedoAndF0(const float (&diffuse)[3], const float (&f0)[3], double mean_metallic,
                           DisneyParams& p) {
  const auto luminance = [](const float(&c)[3]) {
    return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
  };
  const double a = kDielectricF0PerSpecular * static_cast<double>(p.specular);
  const double d = luminance(diffuse), f = luminance(f0);
  const double b = d + f - 2 * a, c = a - f;
  double roots[2] = {-1, -1};
  if (a > 1e-9) {
    const double disc = b * b - 4 * a * c;
    if (disc >= 0)
      roots[0] = (-b + std::sqrt(disc)) / (2 * a), roots[1] = (-b - std::sqrt(disc)) / (2 * a);
  } else if (b != 0) {
    roots[0] = -c / b;  // no dielectric specular: m = f / (d + f)
  }
  constexpr double kSlack = 1e-6;
  double m = std::clamp(mean_metallic, 0.0, 1.0);
  double nearest = 2;
  for (const double r : roots)
    if (r >= -kSlack && r <= 1 + kSlack && std::abs(r - mean_metallic) < nearest)
      nearest = std::abs(r - mean_metallic), m = std::clamp(r, 0.0, 1.0);
  p.metallic = static_cast<float>(m);
  for (int k = 0; k < 3; ++k) {
    const double base =
        ((1 - m) * diffuse[k] + m * (f0[k] - a * (1 - m))) / ((1 - m) * (1 - m) + m * m);
    p.base_color[static_cast<std::size_t>(k)] = static_cast<float>(std::clamp(base, 0.0, 1.0));
  }
}

// Sums in float: a node's are built as a tree (a voxel's few samples, then eight children per
// level), so rounding grows with the depth, not the count; half the memory of doubles, and
// these are the filter's largest array after the samples.
void AddParams(const DisneyParams& p, float* sum) {
  const float dielectric = kDielectricF0PerSpecular * p.specular;
  for (int k = 0; k < 3; ++k) {
    const float base = p.base_color[static_cast<std::size_t>(k)];
    sum[kDiffuse + k] += base * (1 - p.metallic);
    sum[kF0 + k] += dielectric + (base - dielectric) * p.metallic;
  }
  sum[kMetallic] += p.metallic;
  std::size_t other = kOthers;
  for (std::size_t k = 0; k < kParams; ++k)
    if (!kAlbedoOrMetallic[k])
      sum[other++] += format::Scalar(p, format::kDisneyScalars[format::kStoredScalars[k]]);
}

format::DisneyParams MeanParams(const float* sum, double count) {
  format::DisneyParams p;
  std::size_t other = kOthers;
  for (std::size_t k = 0; k < kParams; ++k)
    if (!kAlbedoOrMetallic[k])
      format::Scalar(p, format::kDisneyScalars[format::kStoredScalars[k]]) =
          static_cast<float>(sum[other++] / count);
  float diffuse[3], f0[3];
  for (int k = 0; k < 3; ++k) {
    diffuse[k] = static_cast<float>(sum[kDiffuse + k] / count);
    f0[k] = static_cast<float>(sum[kF0 + k] / count);
  }
  DisneyFromAlbedoAndF0(diffuse, f0, sum[kMetallic] / count, p);
  return p;
}

// Additive statistics of a node's samples (Sections 5.1-5.3): a parent's are its children's sum.
// The sample count is n_shade.count. n_geom stays double: a thin sheet's opposite faces cancel
// in it, and MeanDirection must tell that from a small sum.
struct NodeStats {
  double n_geom[3] = {0, 0, 0};
  NormalMoments n_shade;
  float params[kSums] = {};
  double count() const { return n_shade.count; }
  void Add(const NodeStats& o) {
    for (int a = 0; a < 3; ++a) n_geom[a] += o.n_geom[a];
    n_shade.Add(o.n_shade);
    for (std::size_t k = 0; k < kSums; ++k) params[k] += o.params[k];
  }
};

// Does the plane through sample x with normal n_geom pass through the cell (integer coordinates
// at the finest level)? A first-order test of "the surface continues into that cell".
bool TangentPlaneCrossesCell(const SurfaceSample& x, const std::uint32_t cell[3],
                             const Vec3f& root_min, double voxel) {
  double d = 0, extent = 0;
  for (int a = 0; a < 3; ++a) {
    const double centre = root_min[a] + (cell[a] + 0.5) * voxel;
    d += x.n_geom[a] * (centre - x.p[a]);
    extent += std::abs(x.n_geom[a]) * 0.5 * voxel;
  }
  return std::abs(d) <= extent;
}

// Membership in a sorted array of Morton codes through a table of where each run of equal top
// bits starts: the search is then within one small run, a cache line or two, rather than a
// binary search whose last dozen probes each miss the cache. The support pass asks about 2.4
// neighbours a sample, the cheap tangent-plane test first.
class SortedCodes {
 public:
  // About one start a code, up to 2^20 (4 MiB): a table much larger than the codes cost more to
  // clear than the look-ups it saves, on the small groups of a scene.
  SortedCodes(const std::vector<std::uint64_t>& codes, std::uint32_t code_bits) : codes_(codes) {
    const auto table_bits = std::min<std::uint32_t>(
        {code_bits, 20, static_cast<std::uint32_t>(std::bit_width(codes.size()))});
    shift_ = code_bits - table_bits;
    start_.assign((std::size_t{1} << table_bits) + 1, 0);
    for (const std::uint64_t code : codes) ++start_[(code >> shift_) + 1];
    for (std::size_t b = 1; b < start_.size(); ++b) start_[b] += start_[b - 1];
  }
  bool Contains(std::uint64_t code) const {
    const std::size_t bucket = code >> shift_;
    return std::binary_search(codes_.begin() + start_[bucket], codes_.begin() + start_[bucket + 1],
                              code);
  }

 private:
  const std::vector<std::uint64_t>& codes_;
  std::uint32_t shift_ = 0;
  std::vector<std::uint32_t> start_;
};

Vec3f MeanDirection(const NodeStats& s) {
  const double* v = s.n_geom;
  double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  if (!(len > 1e-9 * s.count())) {  // opposite faces cancelled (a thin sheet): use n_shade
    v = s.n_shade.sum;
    len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  }
  if (!(len > 0)) return {0, 0, 1};
  return {static_cast<float>(v[0] / len), static_cast<float>(v[1] / len),
          static_cast<float>(v[2] / len)};
}

// Sort keys: (Morton code of the sample's voxel, sample index | kSupportFlag), ordered by code,
// then index, and a support key's shared level: the finest level at which its voxel and its
// sample's own voxel are one node. From that level up the sample is among the node's own, so
// the key is a duplicate there and the contour planes skip it without reading the sample; on a
// surface most support keys are duplicates from their voxel's parent up.
//
// Up to depth 10 (vres 1024) and 2^28 samples a key fits one 64-bit word (30 bits of code, the
// flag, 28 of index, 4 of level), half the memory of a pair: with the support samples, the keys
// are the filter's largest array. Larger bakes use the pair.
struct PackedKey {
  using Type = std::uint64_t;
  static constexpr std::uint32_t kMaxDepth = 10;
  static constexpr std::size_t kMaxSamples = std::size_t{1} << 28;
  static Type Make(std::uint64_t code, std::uint32_t index, std::uint32_t shared_level = 0) {
    return code << 33 | std::uint64_t{index >> 31} << 32 |
           std::uint64_t{index & ~kSupportFlag} << 4 | shared_level;
  }
  static std::uint64_t Code(Type k) { return k >> 33; }
  static std::uint32_t Index(Type k) {
    return static_cast<std::uint32_t>(k >> 32 & 1) << 31 |
           static_cast<std::uint32_t>(k >> 4 & (kMaxSamples - 1));
  }
  static std::uint32_t SharedLevel(Type k) { return static_cast<std::uint32_t>(k & 15); }
};
struct PairKey {
  struct Type {
    std::uint64_t code;
    std::uint32_t index;
    std::uint32_t shared_level;
    bool operator<(const Type& o) const { return code != o.code ? code < o.code : index < o.index; }
  };
  static Type Make(std::uint64_t code, std::uint32_t index, std::uint32_t shared_level = 0) {
    return {code, index, shared_level};
  }
  static std::uint64_t Code(const Type& k) { return k.code; }
  static std::uint32_t Index(const Type& k) { return k.index; }
  static std::uint32_t SharedLevel(const Type& k) { return k.shared_level; }
};

// Whether key k adds a sample to its node's contour planes at `level`.
template <class Key>
bool CountsAtLevel(const typename Key::Type& k, std::uint32_t level) {
  return !(Key::Index(k) & kSupportFlag) || level > Key::SharedLevel(k);
}

}  // namespace

format::SvoContents BuiltSvo::contents(std::string_view metadata_json) const {
  format::SvoContents c;
  c.bbox_min = {options.bbox_min[0], options.bbox_min[1], options.bbox_min[2]};
  c.bbox_max = {options.bbox_max[0], options.bbox_max[1], options.bbox_max[2]};
  c.root_min = {options.root_min[0], options.root_min[1], options.root_min[2]};
  c.root_size = options.root_size;
  c.depth = options.depth;
  c.distribution = options.distribution;
  c.contours = options.contours;
  c.SetOctree(topology, geometry, normals, brdf, inner_geometry, inner_normals);
  c.coverage = coverage;
  c.metadata_json = metadata_json;
  return c;
}

namespace {

// The finest level's grid over the root cube.
struct VoxelGrid {
  Vec3f root_min;
  std::uint32_t vres;
  double voxel;
  // The voxel a sample falls in (clamped to the grid), and where in it, in voxels.
  void Locate(const SurfaceSample& x, std::uint32_t cell[3], double frac[3]) const {
    for (int a = 0; a < 3; ++a) {
      const double t = (x.p[a] - root_min[a]) / voxel;
      cell[a] = CellAt(t, vres);
      frac[a] = t - cell[a];
    }
  }
};

// Whether the voxel whose run starts at key `first` holds only support samples (sorted after a
// voxel's own, so its first key tells).
template <class Key>
bool SupportOnly(const std::vector<typename Key::Type>& keys, std::size_t first) {
  return Key::Index(keys[first]) & kSupportFlag;
}

// Whether sorted key i starts a voxel's run.
template <class Key>
bool StartsVoxel(const std::vector<typename Key::Type>& keys, std::size_t i) {
  return i == 0 || Key::Code(keys[i]) != Key::Code(keys[i - 1]);
}

// 1. Bin: the Morton code of each sample's voxel with the sample's index, sorted. Sorting
//    (code, index) pairs is deterministic whatever the thread count, since the keys are unique.
template <class Key>
std::vector<typename Key::Type> BinSamples(const std::vector<SurfaceSample>& samples,
                                           const VoxelGrid& grid) {
  if (samples.size() >= kSupportFlag)
    throw std::invalid_argument("BuildSvo: more than 2^31 samples; bake in tiles");
  std::vector<typename Key::Type> keys(samples.size());
  oneapi::tbb::parallel_for(std::size_t{0}, samples.size(), [&](std::size_t i) {
    std::uint32_t cell[3];
    double frac[3];
    grid.Locate(samples[i], cell, frac);
    keys[i] =
        Key::Make(format::MortonEncode(cell[0], cell[1], cell[2]), static_cast<std::uint32_t>(i));
  });
  oneapi::tbb::parallel_sort(keys.begin(), keys.end());
  return keys;
}

// Support samples: a sample within `band` voxels of a face, edge or corner of its voxel also
// bounds the slab of the neighbour across it. Without them each slab ends where its own samples
// end, short of the voxel's boundary, and rays slip between neighbouring slabs; and a voxel the
// surface only clips at a corner, which no ray hit, would be missing: a hole. Such a neighbour is
// created when the sample's tangent plane passes through it. Support samples shape contour
// planes only, and a voxel's statistics unless it has no samples of its own. (The light leaking
// of Section 5.1; tests/test_sample.cpp measures it.) Appends their keys, flagged, to the sorted
// own keys and keeps the whole sorted.
template <class Key>
void AddSupportKeys(const std::vector<SurfaceSample>& samples, const VoxelGrid& grid, double band,
                    std::uint32_t depth, std::vector<typename Key::Type>& keys) {
  const std::uint32_t vres = grid.vres;
  std::vector<std::uint64_t> codes;  // the voxels of the samples' own keys
  for (std::size_t i = 0; i < keys.size(); ++i)
    if (StartsVoxel<Key>(keys, i)) codes.push_back(Key::Code(keys[i]));
  // Two passes, so that the keys grow once to their exact size: per sample, the mask of the
  // neighbours (bit (dz+1)*9 + (dy+1)*3 + dx+1) it supports; then each block of samples writes
  // its keys at its offset. Per-thread vectors grown by doubling and then merged held up to
  // three copies of the support keys at the filter's peak.
  const SortedCodes occupied(codes, 3 * depth);
  std::vector<std::uint32_t> masks(samples.size());
  oneapi::tbb::parallel_for(std::size_t{0}, samples.size(), [&](std::size_t i) {
    std::uint32_t cell[3];
    double frac[3];
    grid.Locate(samples[i], cell, frac);
    int lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = (frac[a] < band && cell[a] > 0) ? -1 : 0;
      hi[a] = (frac[a] > 1 - band && cell[a] + 1 < vres) ? 1 : 0;
    }
    std::uint32_t mask = 0;
    for (int dz = lo[2]; dz <= hi[2]; ++dz)
      for (int dy = lo[1]; dy <= hi[1]; ++dy)
        for (int dx = lo[0]; dx <= hi[0]; ++dx) {
          if (dx == 0 && dy == 0 && dz == 0) continue;
          const std::uint32_t nb[3] = {cell[0] + dx, cell[1] + dy, cell[2] + dz};
          if (TangentPlaneCrossesCell(samples[i], nb, grid.root_min, grid.voxel) ||
              occupied.Contains(format::MortonEncode(nb[0], nb[1], nb[2])))
            mask |= 1u << ((dz + 1) * 9 + (dy + 1) * 3 + (dx + 1));
        }
    masks[i] = mask;
  });
  constexpr std::size_t kBlock = 4096;
  const std::size_t blocks = (samples.size() + kBlock - 1) / kBlock;
  std::vector<std::size_t> block_first(blocks + 1, 0);
  for (std::size_t b = 0; b < blocks; ++b) {
    std::size_t count = 0;
    for (std::size_t i = b * kBlock; i < std::min(samples.size(), (b + 1) * kBlock); ++i)
      count += static_cast<std::size_t>(std::popcount(masks[i]));
    block_first[b + 1] = block_first[b] + count;
  }
  // The own keys stay sorted, the support keys are sorted on their own and merged in: sorting
  // all of them again was the filter's largest phase after the statistics. The grown array
  // holds the own keys twice for a moment, before the statistics' arrays exist.
  const std::size_t n = keys.size();
  {
    std::vector<typename Key::Type> grown(n + block_first[blocks]);
    std::copy(keys.begin(), keys.end(), grown.begin());
    keys.swap(grown);
  }
  oneapi::tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t b) {
    std::size_t next = n + block_first[b];
    for (std::size_t i = b * kBlock; i < std::min(samples.size(), (b + 1) * kBlock); ++i) {
      if (!masks[i]) continue;
      std::uint32_t cell[3];
      double frac[3];
      grid.Locate(samples[i], cell, frac);
      for (std::uint32_t m = masks[i]; m; m &= m - 1) {
        const int bit = std::countr_zero(m);
        const std::uint32_t nb[3] = {cell[0] + (bit % 3) - 1, cell[1] + (bit / 3 % 3) - 1,
                                     cell[2] + (bit / 9) - 1};
        // The two voxels are one node down to the level where their coordinates' differing
        // bits are shifted out.
        const auto apart = static_cast<std::uint32_t>(
            std::bit_width((cell[0] ^ nb[0]) | (cell[1] ^ nb[1]) | (cell[2] ^ nb[2])));
        keys[next++] = Key::Make(format::MortonEncode(nb[0], nb[1], nb[2]),
                                 static_cast<std::uint32_t>(i) | kSupportFlag, depth - apart);
      }
    }
  });
  std::vector<std::uint32_t>().swap(masks);
  oneapi::tbb::parallel_sort(keys.begin() + static_cast<std::ptrdiff_t>(n), keys.end());
  std::inplace_merge(keys.begin(), keys.begin() + static_cast<std::ptrdiff_t>(n), keys.end());
}

// The voxels, each with the start of its run of keys (and one past the last run). Sized exactly
// (a count first): grown by doubling, these two arrays of millions of entries would carry up to
// their own size in slack to the peak.
template <class Key>
void VoxelRuns(const std::vector<typename Key::Type>& keys, std::vector<std::uint64_t>* codes,
               std::vector<std::size_t>* leaf_begin) {
  std::size_t n_voxels = 0;
  for (std::size_t i = 0; i < keys.size(); ++i) n_voxels += StartsVoxel<Key>(keys, i);
  codes->reserve(n_voxels);
  leaf_begin->reserve(n_voxels + 1);
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (StartsVoxel<Key>(keys, i)) {
      codes->push_back(Key::Code(keys[i]));
      leaf_begin->push_back(i);
    }
  }
  leaf_begin->push_back(keys.size());
}

// 2-3. Statistics and attributes (Sections 5.1-5.3). Each node's samples are one contiguous run
//    of the sorted keys (children are contiguous and in Morton order), so a node's run spans its
//    first child's to its last child's. The tree is filtered depth first: each node's
//    statistics are its children's sum, added from the last child to the first, and live on the
//    stack only while its parent is made, so no level keeps an array of them (some 150 bytes a
//    node). Writes each node's geometry record (all but its BRDF index), its normal
//    distribution's parameters and its encoded BRDF set.
template <class Key>
class NodeFilter {
 public:
  struct Outputs {
    std::vector<format::GeometryRecord>& records;
    std::vector<float>& fits;  // fit_size a node
    std::size_t fit_size;
    std::vector<EncodedBrdf>& node_sets;
  };
  NodeFilter(const std::vector<SurfaceSample>& samples, const std::vector<Material>& materials,
             TextureCache* textures, const SvoBuildOptions& options,
             const std::vector<typename Key::Type>& keys,
             const std::vector<std::size_t>& leaf_begin, const format::Topology& topo,
             const Outputs& outputs)
      : samples_(samples),
        materials_(materials),
        textures_(textures),
        options_(options),
        keys_(keys),
        leaf_begin_(leaf_begin),
        topo_(topo),
        records_(outputs.records),
        fits_(outputs.fits),
        fit_size_(outputs.fit_size),
        node_sets_(outputs.node_sets),
        depth_(options.depth),
        n_inner_(topo.inner_node_count()),
        n_voxels_(leaf_begin.size() - 1),
        first_child_(format::FirstChildIndices(topo.child_masks)) {}

  void Run() {
    if (n_inner_ == 0) {  // depth 0: the root is the only voxel
      for (std::size_t v = 0; v < n_voxels_; ++v)
        Attributes(v, depth_, LeafStats(v), leaf_begin_[v], leaf_begin_[v + 1]);
    } else if (depth_ == 1) {
      (void)VoxelsParent(0);
    } else {
      (void)InnerNode(0, 0);
    }
  }

 private:
  // A node's statistics with its key range.
  struct Summed {
    NodeStats stats;
    std::size_t begin = 0, end = 0;
  };

  // Section 5.1's contour slab of the samples of keys [begin, end) that count at `level`: the
  // extent of their distances along mu from the node's centre, each widened by the sample's own
  // patch (half a ray spacing, tilted by its angle to mu), with the distances' sum and count.
  struct Slab {
    double lo = 1e300, hi = -1e300, sum = 0, count = 0;
    void Add(const Slab& o) {
      lo = std::min(lo, o.lo), hi = std::max(hi, o.hi), sum += o.sum, count += o.count;
    }
  };
  Slab SampleSlab(const Vec3f& mu, const double centre[3], std::uint32_t level, std::size_t begin,
                  std::size_t end) const {
    auto over = [&](std::size_t from, std::size_t to) {
      Slab slab;
      for (std::size_t k = from; k < to; ++k) {
        if (!CountsAtLevel<Key>(keys_[k], level)) continue;
        const SurfaceSample& x = samples_[Key::Index(keys_[k]) & ~kSupportFlag];
        double d = 0, cos_theta = 0;
        for (int a = 0; a < 3; ++a) {
          d += mu[a] * (x.p[a] - centre[a]);
          cos_theta += mu[a] * x.n_geom[a];
        }
        const double sin_theta = std::sqrt(std::max(0.0, 1.0 - cos_theta * cos_theta));
        const double margin = 0.5 * options_.sample_spacing * sin_theta;
        slab.lo = std::min(slab.lo, d - margin);
        slab.hi = std::max(slab.hi, d + margin);
        slab.sum += d;
        slab.count += 1;
      }
      return slab;
    };
    // The nodes near the root hold millions of samples and are made when little else runs:
    // their keys in fixed chunks, so that the sum does not depend on the thread count.
    if (end - begin < 2 * kSlabChunk) return over(begin, end);
    return oneapi::tbb::parallel_deterministic_reduce(
        oneapi::tbb::blocked_range<std::size_t>(begin, end, kSlabChunk), Slab{},
        [&](const oneapi::tbb::blocked_range<std::size_t>& r, Slab slab) {
          slab.Add(over(r.begin(), r.end()));
          return slab;
        },
        [](Slab a, const Slab& b) {
          a.Add(b);
          return a;
        });
  }

  // The attributes of node i at its level's cell size from its statistics and its samples'
  // keys [begin, end).
  void Attributes(std::uint64_t i, std::uint32_t level, const NodeStats& s, std::size_t begin,
                  std::size_t end) {
    const double size = static_cast<double>(options_.root_size) / (1u << level);
    const auto r = format::VoxelHalfDiagonal(static_cast<float>(size));
    // The mean geometric normal as the file will decode it: planes and frames use that one.
    const format::NormalCode code = format::EncodeOctahedral(MeanDirection(s));
    const Vec3f n = format::DecodeOctahedral(code);
    const Vec3f mu = {n.x, n.y, n.z};
    format::GeometryRecord& g = records_[i];
    g.normal = code;
    if (options_.contours) {
      // Section 5.1: the tightest slab along n_geom bounding every sample.
      std::uint32_t cell[3];
      format::MortonDecode(topo_.cells[i], &cell[0], &cell[1], &cell[2]);
      double centre[3];
      for (int a = 0; a < 3; ++a) centre[a] = options_.root_min[a] + (cell[a] + 0.5) * size;
      Slab slab = SampleSlab(mu, centre, level, begin, end);
      if (options_.single_plane && slab.count > 0) slab.lo = slab.hi = slab.sum / slab.count;
      const double lo = slab.lo, hi = slab.hi;
      g.plane_near = format::EncodePlaneLower(static_cast<float>(lo), r);
      g.plane_far = format::EncodePlaneUpper(static_cast<float>(hi), r);
    }
    format::NormalParams p{};
    switch (options_.distribution) {
      case format::Distribution::kVmf:
        p[0] = VmfKappaAround(s.n_shade, mu);
        break;
      case format::Distribution::kEllipse: {
        const EllipseFit e = FitEllipse(s.n_shade, mu);
        p[0] = e.alpha, p[1] = e.sigma_major, p[2] = e.sigma_minor;
        break;
      }
      case format::Distribution::kGauss: {
        const auto cov = GaussCovarianceAround(s.n_shade, mu);
        std::copy(cov.begin(), cov.end(), p.begin());
        break;
      }
    }
    std::copy(p.begin(), p.begin() + fit_size_, fits_.begin() + i * fit_size_);
    node_sets_[i] = EncodeBrdfSet(MeanParams(s.params, s.count()));
  }

  // A voxel's statistics from its samples in key order; support samples (sorted after its own)
  // count only when it has none.
  NodeStats LeafStats(std::size_t v) const {
    NodeStats s;
    const bool support_only = SupportOnly<Key>(keys_, leaf_begin_[v]);
    for (std::size_t k = leaf_begin_[v]; k < leaf_begin_[v + 1]; ++k) {
      if ((Key::Index(keys_[k]) & kSupportFlag) && !support_only) break;
      const SurfaceSample& x = samples_[Key::Index(keys_[k]) & ~kSupportFlag];
      for (int a = 0; a < 3; ++a) s.n_geom[a] += x.n_geom[a];
      s.n_shade.Add(x.n_shade);
      const Material& m = materials_[std::min<std::size_t>(x.material, materials_.size() - 1)];
      AddParams(EvaluateMaterial(m, x.uv, x.uv_footprint, textures_), s.params);
    }
    return s;
  }

  // Inner node i above the voxels' parents: its subtree first, then its own attributes from its
  // children's sums. Depth first, so that a node's samples are still in the cache from its
  // children's pass when it reads them for its contour planes, up to the levels where a
  // subtree's samples outgrow the cache; level by level, each level would read every sample
  // from memory again. The subtrees of the levels near the root run in parallel.
  Summed InnerNode(std::uint64_t i, std::uint32_t level) {
    const std::uint64_t first = first_child_[i];
    const auto count = static_cast<std::uint64_t>(std::popcount(topo_.child_masks[i]));
    std::array<Summed, 8> children;
    auto child = [&](std::uint64_t c) {
      children[c] = level + 2 == depth_ ? VoxelsParent(first + c) : InnerNode(first + c, level + 1);
    };
    if (level + kSerialSubtreeLevels < depth_)
      oneapi::tbb::parallel_for(std::uint64_t{0}, count, child);
    else
      for (std::uint64_t c = 0; c < count; ++c) child(c);
    Summed summed{{}, children[0].begin, children[count - 1].end};
    for (std::uint64_t c = count; c-- > 0;) summed.stats.Add(children[c].stats);
    Attributes(i, level, summed.stats, summed.begin, summed.end);
    return summed;
  }

  // The voxels of level-(depth - 1) node i, its attributes, and its statistics and key range.
  Summed VoxelsParent(std::uint64_t i) {
    const std::uint64_t first = first_child_[i] - n_inner_;  // as voxel indices
    const auto count = static_cast<std::uint64_t>(std::popcount(topo_.child_masks[i]));
    Summed summed{{}, leaf_begin_[first], leaf_begin_[first + count]};
    for (std::uint64_t c = count; c-- > 0;) {
      const std::size_t v = first + c;
      const NodeStats s = LeafStats(v);
      Attributes(n_inner_ + v, depth_, s, leaf_begin_[v], leaf_begin_[v + 1]);
      summed.stats.Add(s);
    }
    Attributes(i, depth_ - 1, summed.stats, summed.begin, summed.end);
    return summed;
  }

  const std::vector<SurfaceSample>& samples_;
  const std::vector<Material>& materials_;
  TextureCache* textures_;
  const SvoBuildOptions& options_;
  const std::vector<typename Key::Type>& keys_;
  const std::vector<std::size_t>& leaf_begin_;
  const format::Topology& topo_;
  std::vector<format::GeometryRecord>& records_;
  std::vector<float>& fits_;
  std::size_t fit_size_;
  std::vector<EncodedBrdf>& node_sets_;
  std::uint32_t depth_;
  std::uint64_t n_inner_;
  std::size_t n_voxels_;
  std::vector<std::uint64_t> first_child_;
};

// 4. The clustered BRDF table (Section 6), each record's index into it, and the records and
//    normal parameters as the file holds them: the inner nodes', then the voxels'.
void ClusterAndStore(const std::vector<EncodedBrdf>& node_sets, const std::vector<float>& fits,
                     std::size_t fit_size, std::uint64_t n_inner,
                     std::vector<format::GeometryRecord>& records, BuiltSvo& out) {
  const std::uint64_t n_total = records.size();
  const std::vector<std::uint16_t> entry =
      ClusterBrdfSets(node_sets, format::kMaxBrdfEntries, &out.brdf, &out.clustering);
  for (std::uint64_t i = 0; i < n_total; ++i) records[i].brdf_index = entry[i];
  out.inner_geometry.assign(records.begin(), records.begin() + n_inner);
  out.geometry.assign(records.begin() + n_inner, records.end());
  auto expand = [&](std::uint64_t begin, std::uint64_t end) {
    std::vector<format::NormalParams> params(end - begin, format::NormalParams{});
    for (std::uint64_t i = begin; i < end; ++i)
      std::copy_n(fits.begin() + i * fit_size, fit_size, params[i - begin].begin());
    return params;
  };
  out.inner_normals = expand(0, n_inner);
  out.normals = expand(n_inner, n_total);
}

template <class Key>
BuiltSvo BuildSvoWith(const std::vector<SurfaceSample>& samples,
                      const std::vector<Material>& materials, TextureCache* textures,
                      const SvoBuildOptions& options, const FirstHits* first_hits) {
  BuiltSvo out;
  out.options = options;
  out.samples = samples.size();
  const std::uint32_t depth = options.depth;
  const std::uint32_t vres = 1u << depth;
  const double voxel = static_cast<double>(options.root_size) / vres;

  const VoxelGrid grid{options.root_min, vres, voxel};
  std::vector<typename Key::Type> keys = BinSamples<Key>(samples, grid);
  const double band = options.contours ? options.slab_dilation * options.sample_spacing / voxel : 0;
  if (band > 0) AddSupportKeys<Key>(samples, grid, band, depth, keys);
  std::vector<std::uint64_t> codes;
  std::vector<std::size_t> leaf_begin;
  VoxelRuns<Key>(keys, &codes, &leaf_begin);
  const std::size_t n_voxels = codes.size();
  std::vector<bool> own_samples(n_voxels);
  for (std::size_t v = 0; v < n_voxels; ++v)
    own_samples[v] = !SupportOnly<Key>(keys, leaf_begin[v]);
  out.topology = format::BuildTopology(codes, depth);
  std::vector<std::uint64_t>().swap(codes);  // the topology holds every node's cell
  const format::Topology& topo = out.topology;
  const std::uint64_t n_inner = topo.inner_node_count();
  const std::uint64_t n_total = n_inner + n_voxels;

  std::vector<format::GeometryRecord> records(n_total);
  // Only the parameters the distribution has (vMF 1, ellipse 3, Gauss 6), expanded into the
  // output's NormalParams once the samples and statistics are gone, so that the filter's peak
  // holds 4 B a node for vMF instead of 24.
  const std::size_t fit_size = format::DistributionParamCount(options.distribution);
  std::vector<float> fits(n_total * fit_size);
  std::vector<EncodedBrdf> node_sets(n_total);
  NodeFilter<Key>(samples, materials, textures, options, keys, leaf_begin, topo,
                  {records, fits, fit_size, node_sets})
      .Run();
  std::vector<typename Key::Type>().swap(keys);  // spent
  if (first_hits) {
    NodeCoverageCodes coverage =
        NodeCoverage(*first_hits, topo, own_samples, std::span(records).subspan(n_inner));
    out.coverage = std::move(coverage.codes);
    out.partly_covered = coverage.partly_covered;
  }

  ClusterAndStore(node_sets, fits, fit_size, n_inner, records, out);
  return out;
}

}  // namespace

BuiltSvo BuildSvo(const std::vector<SurfaceSample>& samples, const std::vector<Material>& materials,
                  TextureCache* textures, const SvoBuildOptions& options,
                  const FirstHits* first_hits) {
  return !options.wide_keys && options.depth <= PackedKey::kMaxDepth &&
                 samples.size() < PackedKey::kMaxSamples
             ? BuildSvoWith<PackedKey>(samples, materials, textures, options, first_hits)
             : BuildSvoWith<PairKey>(samples, materials, textures, options, first_hits);
}

}  // namespace svolod::baker
