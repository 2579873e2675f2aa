// SvoObject::Intersect against a brute-force reference: every voxel of the file, its closed box
// clipped by its contour slab (format/SPEC.md, GEOMETRY: d = r (2 code / 255 - 1), r = voxel
// size * sqrt(3) / 2, around the voxel centre along the decoded n_geom), intersected with the ray
// in double precision; the nearest wins. Files: random octrees (random slabs, tests/support) and
// baked meshes (thin slabs that overlap at shared faces). Rays: from outside and inside the root,
// axis-parallel, with tmin/tmax windows, and exactly through voxel corners, edges and faces.
//
// Two criteria. Exact rays use dyadic coordinates and power-of-two directions, so the traversal's
// float box arithmetic is exact: the reference is strict there (closed boxes, touching counts),
// and only the slab planes get a 1e-6 tolerance band. Random rays are compared robustly: a miss
// must not skip any voxel the ray crosses with margin (boxes and slabs shrunk by 1e-6 of the root
// size), a hit must lie on a voxel that the ray meets with boxes and slabs grown by that margin,
// no later than the robust nearest. Strict disagreements of random rays within that margin are
// counted and printed, not failed: they are float rounding at a grazing contact, not traversal.
#include <gtest/gtest.h>

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/figures.h"
#include "support/file_bytes.h"
#include "support/random_octree.h"
#include "support/shapes.h"
#include "svolod/baker/build_svo.h"
#include "svolod/baker/sample.h"
#include "svolod/format/codecs.h"
#include "svolod/format/morton.h"
#include "svolod/format/reader.h"
#include "svolod/format/topology.h"
#include "svolod/format/writer.h"
#include "svolod/runtime/svo_object.h"

namespace svolod::runtime {
namespace {

struct RefVoxel {
  std::uint64_t node = 0;
  double lo[3] = {0, 0, 0};
  double size = 0;
  double n[3] = {0, 0, 1};
  double centre[3] = {0, 0, 0};
  double d_near = 0, d_far = 0;
};

// Every voxel of the file, by walking the child links from the root (SPEC.md, NODES).
std::vector<RefVoxel> EnumerateVoxels(const format::SvoFile& f) {
  const auto& h = f.header();
  std::vector<RefVoxel> voxels;
  if (h.voxel_count == 0) return voxels;
  const double voxel_size = static_cast<double>(h.root_size) / h.vres;
  const double root[3] = {h.root_min.x, h.root_min.y, h.root_min.z};
  struct Item {
    std::uint64_t node;
    std::uint32_t level;
    std::uint64_t cell[3];
  };
  std::vector<Item> stack{{0, 0, {0, 0, 0}}};
  while (!stack.empty()) {
    const Item it = stack.back();
    stack.pop_back();
    if (it.level == h.depth) {
      const auto g = f.Geometry(it.node);
      if (!g) throw std::runtime_error("voxel without geometry");
      RefVoxel v;
      v.node = it.node;
      v.size = voxel_size;
      const Vec3f n = format::DecodeOctahedral(g->normal);
      v.n[0] = n.x;
      v.n[1] = n.y;
      v.n[2] = n.z;
      for (int a = 0; a < 3; ++a) {
        v.lo[a] = root[a] + static_cast<double>(it.cell[a]) * voxel_size;
        v.centre[a] = v.lo[a] + 0.5 * voxel_size;
      }
      const double r = voxel_size * std::sqrt(3.0) / 2;
      v.d_near = r * (2.0 * g->plane_near / 255.0 - 1.0);
      v.d_far = r * (2.0 * g->plane_far / 255.0 - 1.0);
      voxels.push_back(v);
      continue;
    }
    const auto children = f.Children(it.node, it.level);
    if (!children) throw std::runtime_error("corrupt link");
    std::uint64_t child = children->first;
    for (unsigned octant = 0; octant < 8; ++octant) {
      if (!(children->mask & (1u << octant))) continue;
      Item c{child++, it.level + 1, {}};
      for (int a = 0; a < 3; ++a) c.cell[a] = 2 * it.cell[a] + ((octant >> a) & 1u);
      stack.push_back(c);
    }
  }
  return voxels;
}

struct Interval {
  double t0, t1;
  bool empty() const { return !(t0 <= t1); }
};

// The ray against one voxel's closed box grown by box_delta, clipped by its slab grown by
// slab_delta (negative values shrink), within [tmin, tmax].
Interval VoxelInterval(const RefVoxel& v, const Ray& ray, double box_delta, double slab_delta) {
  Interval s{ray.tmin, ray.tmax};
  for (int a = 0; a < 3; ++a) {
    const double o = ray.origin[a], d = ray.direction[a];
    const double lo = v.lo[a] - box_delta, hi = v.lo[a] + v.size + box_delta;
    if (d == 0) {
      if (o < lo || o > hi) return {1, 0};
      continue;
    }
    double ta = (lo - o) / d, tb = (hi - o) / d;
    if (ta > tb) std::swap(ta, tb);
    s.t0 = std::max(s.t0, ta);
    s.t1 = std::min(s.t1, tb);
  }
  double s0 = 0, sd = 0;
  for (int a = 0; a < 3; ++a) {
    s0 += v.n[a] * (ray.origin[a] - v.centre[a]);
    sd += v.n[a] * ray.direction[a];
  }
  const double near = v.d_near - slab_delta, far = v.d_far + slab_delta;
  if (sd == 0) {
    if (s0 < near || s0 > far) return {1, 0};
  } else {
    double ta = (near - s0) / sd, tb = (far - s0) / sd;
    if (ta > tb) std::swap(ta, tb);
    s.t0 = std::max(s.t0, ta);
    s.t1 = std::min(s.t1, tb);
  }
  return s;
}

struct RefHit {
  bool hit = false;
  double t = std::numeric_limits<double>::infinity();
  std::uint64_t node = 0;
};

RefHit Nearest(const std::vector<RefVoxel>& voxels, const Ray& ray, double box_delta,
               double slab_delta) {
  RefHit best;
  for (const RefVoxel& v : voxels) {
    const Interval s = VoxelInterval(v, ray, box_delta, slab_delta);
    if (s.empty() || s.t0 >= best.t) continue;
    best = {true, s.t0, v.node};
  }
  return best;
}

std::string Describe(const Ray& ray) {
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "origin (%.9g, %.9g, %.9g) [%a %a %a] direction (%.9g, %.9g, %.9g) [%a %a %a] "
                "tmin %.9g tmax %.9g",
                ray.origin[0], ray.origin[1], ray.origin[2], ray.origin[0], ray.origin[1],
                ray.origin[2], ray.direction[0], ray.direction[1], ray.direction[2],
                ray.direction[0], ray.direction[1], ray.direction[2], ray.tmin, ray.tmax);
  return buf;
}

struct Checker {
  const SvoObject& svo;
  std::vector<RefVoxel> voxels;
  std::vector<std::size_t> index_of;  // node - first voxel -> position in voxels
  std::uint64_t first_voxel = 0;
  double root_size = 1;
  int rays = 0, hits = 0, strict_mismatches = 0, failures = 0, occlusion_mismatches = 0;
  std::vector<Ray> all;  // every ray checked, for the packet entry points

  Checker(const SvoObject& s, const format::SvoFile& f) : svo(s), voxels(EnumerateVoxels(f)) {
    first_voxel = f.header().inner_node_count;
    root_size = f.header().root_size;
    index_of.assign(voxels.size(), 0);
    for (std::size_t i = 0; i < voxels.size(); ++i)
      index_of[static_cast<std::size_t>(voxels[i].node - first_voxel)] = i;
  }

  double Tolerance(const Ray& ray, double t) const {
    const double len = std::hypot(ray.direction[0], ray.direction[1], ray.direction[2]);
    return 1e-4 * std::max(std::abs(t), root_size / len);
  }

  // exact: the ray's box arithmetic is exact in float, so boxes get no margin.
  void Check(const Ray& ray, bool exact, const char* kind) {
    ++rays;
    const double margin = 1e-6 * root_size;
    const double box_margin = exact ? 0 : margin;
    all.push_back(ray);
    const auto got = svo.Intersect(ray);
    // The shadow-ray query stops at its first hit but must agree on whether there is one.
    if (svo.Occluded(ray) != got.has_value()) ++occlusion_mismatches;
    const RefHit strict = Nearest(voxels, ray, 0, 0);
    const RefHit inner = Nearest(voxels, ray, -box_margin, -margin);
    const RefHit outer = Nearest(voxels, ray, box_margin, margin);
    if (got) ++hits;
    std::string problem;
    if (!got) {
      if (inner.hit) {
        char b[200];
        std::snprintf(b, sizeof b, "missed; expected t = %.9g on node %" PRIu64, inner.t,
                      inner.node);
        problem = b;
      }
    } else {
      const double tol = Tolerance(ray, got->t);
      bool on_node = false;
      if (got->node >= first_voxel && got->node - first_voxel < voxels.size()) {
        const RefVoxel& v = voxels[index_of[static_cast<std::size_t>(got->node - first_voxel)]];
        const Interval s = VoxelInterval(v, ray, box_margin, margin);
        on_node = !s.empty() && got->t >= s.t0 - tol && got->t <= s.t1 + tol;
      }
      char b[300];
      if (!outer.hit) {
        std::snprintf(b, sizeof b, "hit t = %.9g on node %" PRIu64 " where nothing is", got->t,
                      got->node);
        problem = b;
      } else if (got->t < outer.t - tol || (inner.hit && got->t > inner.t + tol)) {
        std::snprintf(b, sizeof b,
                      "hit t = %.9g on node %" PRIu64 "; expected t = %.9g on node %" PRIu64,
                      got->t, got->node, strict.hit ? strict.t : inner.t,
                      strict.hit ? strict.node : inner.node);
        problem = b;
      } else if (!on_node) {
        std::snprintf(b, sizeof b, "hit t = %.9g reports node %" PRIu64 ", which the ray misses",
                      got->t, got->node);
        problem = b;
      }
    }
    // The strict comparison (no margins), counted for the report.
    const bool strict_ok =
        got ? (strict.hit && std::abs(got->t - strict.t) <= Tolerance(ray, strict.t)) : !strict.hit;
    if (!strict_ok) ++strict_mismatches;
    if (!problem.empty()) {
      // The first few in full (enough to reproduce), then only the count in the summary.
      if (++failures <= 4) ADD_FAILURE() << kind << " ray: " << Describe(ray) << ": " << problem;
    }
  }
};

Ray MakeRay(const double o[3], const double d[3], float tmin = 0, float tmax = 1e30f) {
  Ray r;
  for (int a = 0; a < 3; ++a) {
    r.origin[a] = static_cast<float>(o[a]);
    r.direction[a] = static_cast<float>(d[a]);
  }
  r.tmin = tmin;
  r.tmax = tmax;
  return r;
}

// The nearest of the subtrees' hits against the whole tree's, for each ray as it is and as a cone
// (a width and spread that stop the footprint at every level, above the subtrees' too): the
// same hit, up to the last bits of t where a subtree's box and the descent's spans round apart,
// and the same answer to Occluded. Returns the rays that differ.
int SubtreeMismatches(const SvoObject& svo, const std::vector<Ray>& rays, double size,
                      std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(0, 1);
  int mismatches = 0;
  EXPECT_GE(svo.subtree_count(), 1u);
  for (Ray ray : rays) {
    for (const bool cone : {false, true}) {
      if (cone) {
        ray.width = static_cast<float>(size) * 0.05f * u(rng);
        ray.spread = 0.3f * u(rng) * u(rng);
      }
      const auto whole = svo.Intersect(ray);
      std::optional<RayHit> nearest;
      bool occluded = false;
      for (std::size_t s = 0; s < svo.subtree_count(); ++s) {
        Ray clipped = ray;
        if (nearest) clipped.tmax = nearest->t;  // as Embree narrows tfar
        if (const auto hit = svo.IntersectSubtree(s, clipped);
            hit && (!nearest || hit->t < nearest->t))
          nearest = hit;
        occluded = occluded || svo.OccludedSubtree(s, ray);
      }
      const bool same =
          whole.has_value() == nearest.has_value() &&
          (!whole || std::abs(whole->t - nearest->t) <= 1e-5f * static_cast<float>(size)) &&
          occluded == svo.Occluded(ray);
      if (!same && mismatches++ < 3)
        ADD_FAILURE() << "subtrees differ" << (cone ? " (cone)" : "") << ": " << Describe(ray)
                      << " whole " << (whole ? whole->t : -1) << " subtrees "
                      << (nearest ? nearest->t : -1);
    }
  }
  return mismatches;
}

// Random and exact rays against one file; `root` and `size` are its root cube.
int CheckFile(const std::filesystem::path& path, const std::string& name, int random_rays,
              int exact_rays, std::uint64_t seed) {
  const auto svo = SvoObject::Open(path);
  const format::SvoFile file = format::SvoFile::Open(path);
  Checker c(*svo, file);
  EXPECT_EQ(c.voxels.size(), file.header().voxel_count);
  const auto& h = file.header();
  const double root[3] = {h.root_min.x, h.root_min.y, h.root_min.z};
  const double size = h.root_size;
  const double centre[3] = {root[0] + size / 2, root[1] + size / 2, root[2] + size / 2};
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> g;
  auto unit = [&](double d[3]) {
    double l = 0;
    do {
      for (int a = 0; a < 3; ++a) d[a] = g(rng);
      l = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    } while (l < 1e-3);
    for (int a = 0; a < 3; ++a) d[a] /= l;
  };
  for (int i = 0; i < random_rays; ++i) {
    double o[3], d[3];
    const int kind = i % 4;
    if (kind == 0) {  // from outside, towards a point in the root
      unit(o);
      double target[3];
      for (int a = 0; a < 3; ++a) {
        o[a] = centre[a] + 1.5 * size * o[a];
        target[a] = root[a] + size * u(rng);
        d[a] = target[a] - o[a];
      }
      const double l = std::hypot(d[0], d[1], d[2]);
      for (double& x : d) x /= l;
      c.Check(MakeRay(o, d), false, "outside");
    } else if (kind == 1) {  // from inside the root, any direction
      for (int a = 0; a < 3; ++a) o[a] = root[a] + size * u(rng);
      unit(d);
      c.Check(MakeRay(o, d), false, "inside");
    } else if (kind == 2) {  // axis-parallel, from inside or outside
      for (int a = 0; a < 3; ++a) o[a] = root[a] + size * (1.4 * u(rng) - 0.2);
      const int axis = static_cast<int>(rng() % 3);
      for (int a = 0; a < 3; ++a) d[a] = 0;
      d[axis] = (rng() & 1) ? 1 : -1;
      c.Check(MakeRay(o, d), false, "axis-parallel");
    } else {  // a window [tmin, tmax] along a ray through the root
      unit(o);
      for (int a = 0; a < 3; ++a) {
        o[a] = centre[a] + 1.2 * size * o[a];
        d[a] = root[a] + size * u(rng) - o[a];
      }
      const double l = std::hypot(d[0], d[1], d[2]);
      for (double& x : d) x /= l;
      const auto tmin = static_cast<float>(3 * size * u(rng));
      const auto tmax = static_cast<float>(tmin + size * u(rng));
      c.Check(MakeRay(o, d, tmin, tmax), false, "window");
    }
  }
  // Exact rays through a voxel's corner, an edge point or a face point (coordinates on the voxel
  // grid and at quarter voxels), with directions of components in {0, +-1/4, +-1/2, +-1}: every
  // box crossing the traversal computes is exact in float. Origins on the feature (t = 0), or
  // up to 3 root sizes back along the ray; some rays with windows.
  const double step = size / h.vres;
  const double comps[] = {-1, -0.5, -0.25, 0.25, 0.5, 1};
  for (int i = 0; i < exact_rays && !c.voxels.empty(); ++i) {
    const RefVoxel& v = c.voxels[rng() % c.voxels.size()];
    const int feature = static_cast<int>(rng() % 3);  // 0 corner, 1 edge, 2 face
    double p[3];
    for (int a = 0; a < 3; ++a) {
      const bool on_grid = feature == 0 || (feature == 1 ? a != 2 : a == 0);
      p[a] = v.lo[a] +
             step * (on_grid ? static_cast<double>(rng() % 2) : static_cast<double>(rng() % 5) / 4);
    }
    // Shuffle which axes are on the grid lines.
    const int rot = static_cast<int>(rng() % 3);
    if (rot) {
      double q[3];
      for (int a = 0; a < 3; ++a) q[a] = p[a];
      for (int a = 0; a < 3; ++a) {
        const int from = (a + rot) % 3;
        p[a] = v.lo[a] + (q[from] - v.lo[from]);
      }
    }
    double d[3];
    do {
      for (double& x : d) x = (rng() % 10 < 3) ? 0.0 : comps[rng() % 6];
    } while (d[0] == 0 && d[1] == 0 && d[2] == 0);
    const double back = static_cast<double>(rng() % 13) / 4 * size;  // 0 .. 3 root sizes
    double o[3];
    for (int a = 0; a < 3; ++a) o[a] = p[a] - back * d[a];
    float tmin = 0, tmax = 1e30f;
    if (rng() % 4 == 0) {
      tmin = static_cast<float>(back * static_cast<double>(rng() % 4) / 4);
      tmax = tmin + static_cast<float>(size * static_cast<double>(1 + rng() % 4) / 4);
    }
    c.Check(MakeRay(o, d, tmin, tmax), true, "exact");
  }
  test_support::RecordFigure(test_support::FigureKey(name, "rays"), c.rays);
  test_support::RecordFigure(test_support::FigureKey(name, "hits"), c.hits);
  test_support::RecordFigure(test_support::FigureKey(name, "strict_mismatches"),
                             c.strict_mismatches);
  EXPECT_EQ(c.occlusion_mismatches, 0) << name;
  // The packet calls answer every ray as the single-ray calls do.
  std::vector<std::optional<RayHit>> packet(c.all.size());
  c.svo.Intersect(c.all, packet);
  std::unique_ptr<bool[]> flags(new bool[c.all.size()]);
  c.svo.Occluded(c.all, std::span<bool>(flags.get(), c.all.size()));
  int packet_mismatches = 0;
  for (std::size_t i = 0; i < c.all.size(); ++i) {
    const auto single = c.svo.Intersect(c.all[i]);
    const bool same = single.has_value() == packet[i].has_value() &&
                      (!single || (single->t == packet[i]->t && single->node == packet[i]->node));
    packet_mismatches += !same || flags[i] != single.has_value();
  }
  EXPECT_EQ(packet_mismatches, 0) << name;
  EXPECT_EQ(SubtreeMismatches(c.svo, c.all, size, seed), 0) << name;
  return c.failures;
}

std::filesystem::path Bake(const baker::TriangleMesh& mesh, std::uint32_t depth, float lo,
                           float size, const std::filesystem::path& path) {
  return test_support::BakeTriangleMesh(mesh, depth, lo, size, path);
}

struct TestFile {
  std::filesystem::path path;
  std::string name;
};

// The files every test below runs on, written once.
class Traversal : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test_support::TempDir();
    struct Case {
      std::uint32_t depth;
      std::size_t voxels;
      bool full_slabs;  // codes (0, 255): boxes only, so neighbours tie at every shared face
    };
    const Case cases[] = {{0, 1, false},    {1, 5, false},   {3, 200, false},
                          {5, 3000, false}, {4, 1500, true}, {7, 3000, false}};
    std::uint64_t seed = 1;
    for (const Case& k : cases) {
      test_support::RandomOctreeOptions o;
      o.seed = seed++;
      o.depth = k.depth;
      o.voxels = k.voxels;
      test_support::RandomOctree t = test_support::MakeRandomOctree(o);
      if (k.full_slabs)
        for (auto& g : t.geometry) {
          g.plane_near = 0;
          g.plane_far = format::kPlaneCodeMax;
        }
      const auto path = dir_->path() / ("r" + std::to_string(seed) + ".svo");
      format::WriteSvo(path, t.contents());
      files_->push_back(
          {path, "random depth " + std::to_string(k.depth) + (k.full_slabs ? " (boxes)" : "")});
    }
    // A root of 2.5 = 5 * 2^-1: voxel edges are dyadic, so the exact rays stay exact.
    files_->push_back(
        {Bake(test_support::UvSphere(1, 48, 96), 5, -1.25f, 2.5f, dir_->path() / "sphere.svo"),
         "baked sphere depth 5"});
    // An axis-aligned box: its faces lie inside voxels, flat slabs.
    files_->push_back({Bake(test_support::Box({-0.6f, -0.35f, -0.8f}, {0.7f, 0.45f, 0.3f}), 4,
                            -1.25f, 2.5f, dir_->path() / "box.svo"),
                       "baked box depth 4"});
  }
  static void TearDownTestSuite() {
    files_->clear();
    delete dir_;
    dir_ = nullptr;
  }
  static test_support::TempDir* dir_;
  static std::vector<TestFile>* files_;
};
test_support::TempDir* Traversal::dir_ = nullptr;
std::vector<TestFile>* Traversal::files_ = new std::vector<TestFile>();

TEST_F(Traversal, RandomRaysMatchBruteForce) {
  std::uint64_t seed = 100;
  for (const TestFile& f : *files_) EXPECT_EQ(CheckFile(f.path, f.name, 4000, 0, seed++), 0);
}

// A bake deep enough for subtrees two levels down (each with ancestors a cone may stop at):
// against the whole tree, rays from outside and inside, as they are and as cones.
TEST(TraversalSubtrees, DeepSubtreesGiveTheWholeTreesHits) {
  test_support::TempDir dir;
  const auto svo = SvoObject::Open(
      Bake(test_support::UvSphere(1, 96, 192), 7, -1.25f, 2.5f, dir.path() / "sphere7.svo"));
  EXPECT_GE(svo->subtree_count(), 32u);  // level 2: two ancestors each
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(-1.25, 1.25);
  std::vector<Ray> rays;
  for (int i = 0; i < 3000; ++i) {
    double o[3], d[3], l = 0;
    for (int a = 0; a < 3; ++a) d[a] = g(rng), l += d[a] * d[a];
    for (double& x : d) x /= std::sqrt(l);
    for (int a = 0; a < 3; ++a) o[a] = i % 2 ? u(rng) : u(rng) - 4 * d[a];  // inside, outside
    rays.push_back(MakeRay(o, d));
  }
  EXPECT_EQ(SubtreeMismatches(*svo, rays, 2.5, 8), 0);
}

// Rays exactly through voxel corners and edges and along shared faces. The traversal visits
// siblings in order of box entry and returns the first slab it hits; when two boxes are entered
// at the same t (a ray in their common face, or one only touched at an edge or corner), the one
// visited first wins even if the other's slab is hit earlier.
TEST_F(Traversal, ExactRaysOnCornersEdgesAndFacesMatchBruteForce) {
  std::uint64_t seed = 200;
  for (const TestFile& f : *files_) EXPECT_EQ(CheckFile(f.path, f.name, 0, 3000, seed++), 0);
}

// A file of voxels of size 1 (the root of edge 2^depth at root_min) with the given Morton codes
// and geometry records, one BRDF set, default normal distributions; written to dir/name.
std::unique_ptr<SvoObject> HandMadeSvo(const std::filesystem::path& dir, const char* name,
                                       std::span<const std::uint64_t> codes, std::uint32_t depth,
                                       Vec3f root_min, Vec3f bbox_max,
                                       const std::vector<format::GeometryRecord>& geometry) {
  const format::Topology topo = format::BuildTopology(codes, depth);
  const std::vector<format::NormalParams> normals(codes.size(), format::NormalParams{});
  const std::vector<format::DisneyParams> brdf(1);
  format::SvoContents c;
  c.bbox_min = root_min;
  c.bbox_max = bbox_max;
  c.root_min = root_min;
  c.root_size = static_cast<float>(1u << depth);
  c.depth = depth;
  c.level_counts = topo.level_counts;
  c.child_masks = topo.child_masks;
  c.geometry = geometry;
  c.normals = normals;
  c.brdf = brdf;
  const auto path = dir / name;
  format::WriteSvo(path, c);
  return SvoObject::Open(path);
}

// The smallest case of the above: two voxels side by side along x, a ray in their common face
// x = 0. Both boxes span t in [2, 3]; the slab of the -x voxel (octant 0) is hit at t = 2.05, that
// of the +x voxel (octant 1) at t = 2.9. The nearest is 2.05.
TEST_F(Traversal, RayInASharedFaceFindsTheNearerOfTwoSlabs) {
  const std::uint64_t codes[] = {0, 1};  // cells (0,0,0) and (1,0,0) at depth 1
  const float r = format::VoxelHalfDiagonal(1.0f);
  const format::NormalCode up = format::EncodeOctahedral({0, 0, 1});
  // Voxel centres are at z = -0.5: the slabs are z in [-0.95, -0.9] and [-0.1, -0.05].
  const std::vector<format::GeometryRecord> geometry = {
      {format::EncodePlaneLower(-0.45f, r), format::EncodePlaneUpper(-0.4f, r), up, 0},
      {format::EncodePlaneLower(0.4f, r), format::EncodePlaneUpper(0.45f, r), up, 0}};
  const auto svo =
      HandMadeSvo(dir_->path(), "face.svo", codes, 1, {-1, -1, -1}, {1, 0, 0}, geometry);
  Ray ray;
  ray.origin = {0, -0.5f, -3};
  ray.direction = {0, 0, 1};
  // The planes are stored to within 2r / 255, rounded outward.
  const float plane_error = 2 * r / format::kPlaneCodeMax;
  const auto hit = svo->Intersect(ray);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(hit->t, 2.05f, plane_error);
  EXPECT_EQ(hit->node, 1u);  // the first voxel (global index N + 0 = 1)
  // Moved off the face into either voxel, each finds its own slab.
  ray.origin = {-0.25f, -0.5f, -3};
  EXPECT_NEAR(svo->Intersect(ray)->t, 2.05f, plane_error);
  ray.origin = {0.25f, -0.5f, -3};
  EXPECT_NEAR(svo->Intersect(ray)->t, 2.9f, plane_error);
}

// Ray::leaves_surface. Three voxels of size 1 in a row along x at depth 2 (cells x = 0, 1 and 3),
// slabs facing +z: A's layer is z in [0.4, 0.5], B's and C's z in [0.4, 0.7]. A ray starting
// just above A (z = 0.55), heading +x, enters B at t = 0.5 inside B's layer: a hit. Leaving A's
// surface, the origin lies in the layer of B, its neighbour: B's slab bounds the same surface and
// is passed; C, as thick but two voxels away, is still hit (at t = 2.5), and so is B from an
// origin outside B's layer.
TEST_F(Traversal, RayLeavingASurfacePassesTheNeighbouringSlabsItStartsIn) {
  const std::uint64_t codes[] = {format::MortonEncode(0, 0, 0), format::MortonEncode(1, 0, 0),
                                 format::MortonEncode(3, 0, 0)};
  const float r = format::VoxelHalfDiagonal(1.0f);
  const format::NormalCode up = format::EncodeOctahedral({0, 0, 1});
  // Voxel centres are at z = 0.5.
  const std::vector<format::GeometryRecord> geometry = {
      {format::EncodePlaneLower(-0.1f, r), format::EncodePlaneUpper(0.0f, r), up, 0},
      {format::EncodePlaneLower(-0.1f, r), format::EncodePlaneUpper(0.2f, r), up, 0},
      {format::EncodePlaneLower(-0.1f, r), format::EncodePlaneUpper(0.2f, r), up, 0}};
  const auto svo =
      HandMadeSvo(dir_->path(), "layers.svo", codes, 2, {0, 0, 0}, {4, 1, 1}, geometry);
  Ray ray;
  ray.origin = {0.5f, 0.5f, 0.55f};
  ray.direction = {1, 0, 0};
  const auto plain = svo->Intersect(ray);
  ASSERT_TRUE(plain.has_value());
  EXPECT_NEAR(plain->t, 0.5f, 1e-4f);
  ray.leaves_surface = true;
  const auto leaving = svo->Intersect(ray);
  ASSERT_TRUE(leaving.has_value());
  EXPECT_NEAR(leaving->t, 2.5f, 1e-4f);
  EXPECT_TRUE(svo->Occluded(ray));
  // Stopped short of C: nothing left to hit.
  ray.tmax = 2;
  EXPECT_FALSE(svo->Intersect(ray).has_value());
  EXPECT_FALSE(svo->Occluded(ray));
  // From above B's layer (z = 0.75), dipping into it: B is an occluder, entered at x = 1.
  ray.origin = {0.5f, 0.5f, 0.75f};
  ray.direction = {1 / std::sqrt(1.04f), 0, -0.2f / std::sqrt(1.04f)};
  ray.tmax = 1e30f;
  const auto above = svo->Intersect(ray);
  ASSERT_TRUE(above.has_value());
  EXPECT_NEAR(above->t, 0.5f * std::sqrt(1.04f), 1e-4f);
  EXPECT_EQ(above->node, plain->node);
}

}  // namespace
}  // namespace svolod::runtime
