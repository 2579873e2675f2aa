// Six-axis sampling (Section 5) and the slab octree built from it: samples lie on the surface
// with the right normals, the result is the same for any thread count, a baked closed mesh is
// watertight to rays through the runtime's traversal, and first-hit sampling misses what no axis
// sees while all-hits does not (coverage).
#include <gtest/gtest.h>
#include <oneapi/tbb/global_control.h>

#include <cmath>
#include <random>
#include <set>

#include "support/figures.h"
#include "support/file_bytes.h"
#include "support/shapes.h"
#include "svolod/baker/bake.h"
#include "svolod/baker/build_svo.h"
#include "svolod/baker/sample.h"
#include "svolod/baker/texture_cache.h"
#include "svolod/format/morton.h"
#include "svolod/format/writer.h"
#include "svolod/runtime/svo_object.h"

namespace svolod::baker {
namespace {

SampleOptions Options(std::uint32_t vres, float lo, float size) {
  SampleOptions o;
  o.vres = vres;
  o.root_min = {lo, lo, lo};
  o.root_size = size;
  return o;
}

TEST(SampleSixAxes, CubeSamplesLieOnItsFacesWithOutwardNormals) {
  const TriangleMesh cube = test_support::Box({-0.5f, -0.5f, -0.5f}, {0.5f, 0.5f, 0.5f});
  const SampleSet set = SampleSixAxes(cube, Options(16, -0.5005f, 1.001f), nullptr);
  ASSERT_GT(set.samples.size(), 6u * 32 * 32 * 9 / 10);
  int per_face[6] = {};
  for (const SurfaceSample& s : set.samples) {
    int axis = -1;
    for (int a = 0; a < 3; ++a)
      if (std::abs(std::abs(s.p[a]) - 0.5f) < 1e-5f) axis = a;
    ASSERT_GE(axis, 0) << s.p[0] << " " << s.p[1] << " " << s.p[2];
    EXPECT_NEAR(s.n_geom[axis], s.p[axis] > 0 ? 1.0f : -1.0f, 1e-5f);
    ++per_face[2 * axis + (s.p[axis] > 0)];
  }
  // Each face is seen by the rays of its own side only (first hit).
  for (int f = 0; f < 6; ++f) EXPECT_NEAR(per_face[f], 32 * 32, 32 * 4) << f;
  EXPECT_EQ(set.rays, 6u * 32 * 32);  // rays only where the bounds project
}

TEST(SampleSixAxes, SameSamplesOnOneAndTwoThreads) {
  const TriangleMesh sphere = test_support::UvSphere(1, 24, 48);
  auto run = [&](int threads) {
    oneapi::tbb::global_control c(oneapi::tbb::global_control::max_allowed_parallelism,
                                  static_cast<std::size_t>(threads));
    return SampleSixAxes(sphere, Options(32, -1.01f, 2.02f), nullptr);
  };
  const SampleSet a = run(1), b = run(2);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    ASSERT_EQ(a.samples[i].p, b.samples[i].p);
    ASSERT_EQ(a.samples[i].n_shade, b.samples[i].n_shade);
  }
}

std::filesystem::path BakeToFile(const TriangleMesh& mesh, std::uint32_t depth, float lo,
                                 float size, const test_support::TempDir& dir,
                                 SamplingMode mode = SamplingMode::kFirstHit,
                                 bool contours = true) {
  return test_support::BakeTriangleMesh(mesh, depth, lo, size, dir.path() / "baked.svo", mode,
                                        contours);
}

// Rays from random points on a sphere of radius 3 towards random points inside radius 0.5.
double HitFraction(const runtime::SvoObject& svo, int rays, double max_error, double radius) {
  std::mt19937 rng(7);
  std::normal_distribution<float> g;
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  int hits = 0;
  for (int i = 0; i < rays; ++i) {
    float o[3] = {g(rng), g(rng), g(rng)};
    const float len = std::sqrt(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]);
    runtime::Ray ray;
    float d[3], dl = 0;
    for (int a = 0; a < 3; ++a) {
      ray.origin[a] = 3 * o[a] / len;
      d[a] = 0.5f * u(rng) - ray.origin[a];
      dl += d[a] * d[a];
    }
    for (int a = 0; a < 3; ++a) ray.direction[a] = d[a] / std::sqrt(dl);
    const auto hit = svo.Intersect(ray);
    if (!hit) continue;
    ++hits;
    if (radius <= 0) continue;
    // The hit lies near the true surface (within the voxel it belongs to).
    double r2 = 0;
    for (int a = 0; a < 3; ++a) {
      const double x = ray.origin[a] + hit->t * ray.direction[a];
      r2 += x * x;
    }
    EXPECT_NEAR(std::sqrt(r2), radius, max_error);
  }
  return static_cast<double>(hits) / rays;
}

// BVH parts (a dense mesh sampled by few rays): each ray keeps its nearest hit over the parts,
// so the samples are the one BVH's, apart from rays that meet an edge two parts share exactly.
TEST(SampleSixAxes, BvhInPartsGivesTheSamplesOfOneBvh) {
  const TriangleMesh sphere = test_support::UvSphere(1, 64, 128);  // 16k triangles
  SampleOptions o = Options(16, -1.01f, 2.02f);
  o.bvh_parts = 1;
  const SampleSet one = SampleSixAxes(sphere, o, nullptr);
  o.bvh_parts = 5;
  const SampleSet parts = SampleSixAxes(sphere, o, nullptr);
  EXPECT_EQ(one.bvh_parts, 1u);
  EXPECT_EQ(parts.bvh_parts, 5u);
  EXPECT_EQ(parts.rays, one.rays);
  ASSERT_EQ(parts.samples.size(), one.samples.size());
  std::size_t same_triangle = 0;
  for (std::size_t i = 0; i < one.samples.size(); ++i) {
    for (int a = 0; a < 3; ++a) ASSERT_NEAR(parts.samples[i].p[a], one.samples[i].p[a], 1e-6f);
    same_triangle += parts.samples[i].n_geom == one.samples[i].n_geom;
  }
  EXPECT_GE(same_triangle, one.samples.size() * 999 / 1000);
  // The automatic choice: this mesh is denser than 4 triangles a ray at vres 2 (96 rays)...
  o.bvh_parts = 0;
  o.vres = 2;
  EXPECT_EQ(SampleSixAxes(sphere, o, nullptr).bvh_parts, 1u);  // ...but under 2^18 triangles
  // ...and all-hits always traces one BVH.
  o.bvh_parts = 4;
  o.mode = SamplingMode::kAllHits;
  EXPECT_EQ(SampleSixAxes(sphere, o, nullptr).bvh_parts, 1u);
}

// The voxels the samples fall in, at the bake's vres in its root cube.
std::size_t OccupiedVoxels(const SampleSet& set, const SampleOptions& o) {
  std::set<std::array<std::int64_t, 3>> voxels;
  const double cell = static_cast<double>(o.root_size) / o.vres;
  for (const SurfaceSample& s : set.samples) {
    std::array<std::int64_t, 3> v;
    for (int a = 0; a < 3; ++a)
      v[a] = static_cast<std::int64_t>(std::floor((s.p[a] - o.root_min[a]) / cell));
    voxels.insert(v);
  }
  return voxels.size();
}

// The bound is a known count on an axis-aligned box (every column of a face's interior, the
// columns a face's diagonal crosses excepted), never above the voxels a bake's samples occupy on
// curved, rotated and open meshes, and stops at stop_at. (It is weak where triangles are smaller
// than a voxel, where an SVO saves memory anyway.)
TEST(LeafVoxelLowerBound, CountsCoveredColumnsAndNeverExceedsTheSampledVoxels) {
  SampleOptions o = Options(32, 0, 1);
  const TriangleMesh box = test_support::Box({0.25f, 0.25f, 0.25f}, {0.75f, 0.75f, 0.75f});
  // A face spans 16 x 16 columns; its diagonal takes 16 of them.
  EXPECT_EQ(LeafVoxelLowerBound(box, o, 1u << 30), 16u * 16 - 16);
  EXPECT_EQ(LeafVoxelLowerBound(box, o, 100), 100u);
  EXPECT_EQ(LeafVoxelLowerBound(TriangleMesh(), o, 100), 0u);
  // Rays pass through a cut-out or a partly covered material: such triangles guarantee nothing.
  TriangleMesh cutout = box;
  cutout.materials.at(0).alpha_mode = AlphaMode::kMask;
  EXPECT_EQ(LeafVoxelLowerBound(cutout, o, 1u << 30), 0u);
  // Far from the origin, float ray origins cannot keep columns apart: no bound.
  SampleOptions far = o;
  far.root_min = {1e7f, 0, 0};
  TriangleMesh moved = box;
  for (Vec3f& p : moved.positions) p[0] += 1e7f;
  EXPECT_EQ(LeafVoxelLowerBound(moved, far, 1u << 30), 0u);

  std::mt19937 rng(7);
  std::uniform_real_distribution<float> angle(0, 6.28f);
  TriangleMesh rotated = test_support::Box({-0.5f, -0.3f, -0.2f}, {0.5f, 0.3f, 0.2f});
  const float a = angle(rng), b = angle(rng);
  for (Vec3f& p : rotated.positions) {
    const float x = std::cos(a) * p[0] - std::sin(a) * p[1],
                y = std::sin(a) * p[0] + std::cos(a) * p[1];
    p = {x, std::cos(b) * y - std::sin(b) * p[2], std::sin(b) * y + std::cos(b) * p[2]};
  }
  for (const TriangleMesh& mesh :
       {test_support::UvSphere(1, 24, 48), rotated, test_support::Square(), box}) {
    for (std::uint32_t vres : {8u, 24u, 33u, 64u}) {
      SampleOptions fit;
      FitRootCube(ComputeBounds(mesh.positions), vres, fit);
      const std::uint64_t bound = LeafVoxelLowerBound(mesh, fit, 1u << 30);
      const std::size_t occupied = OccupiedVoxels(SampleSixAxes(mesh, fit, nullptr), fit);
      EXPECT_LE(bound, occupied) << vres;
    }
  }
}

// Any vres gives voxels of extent / vres: the octree is the next power of two over a root cube
// padded by as much, beyond the bounds' far corner, so the voxels a surface occupies scale with
// vres^2 and not with the power of two (Eq. 1-2's vres, not up to 2.2x its voxels).
TEST(FitRootCube, AnyVresGivesVoxelsOfExactlyThatSize) {
  const Box3f bounds{{0, 0, 0}, {2, 1, 1}};
  for (const std::uint32_t vres : {1u, 3u, 48u, 64u, 100u}) {
    SampleOptions fit;
    FitRootCube(bounds, vres, fit);
    EXPECT_EQ(fit.vres, PowerOfTwoAtLeast(vres));
    EXPECT_NEAR(fit.root_size / static_cast<float>(fit.vres), 2 * 1.001 / vres, 1e-6) << vres;
    EXPECT_NEAR(fit.root_min[0], -0.001f, 1e-6);  // the padded extent, centred
    EXPECT_NEAR(fit.root_min[1], -0.501f, 1e-6);
  }
  const TriangleMesh sphere = test_support::UvSphere(1, 48, 96);
  const auto voxels = [&](std::uint32_t vres) {
    SampleOptions fit;
    FitRootCube(ComputeBounds(sphere.positions), vres, fit);
    return static_cast<double>(OccupiedVoxels(SampleSixAxes(sphere, fit, nullptr), fit));
  };
  // A surface's voxels go as vres^2: 33 has (33/64)^2 of 64's, not all of them.
  const double ratio = voxels(33) / voxels(64);
  EXPECT_NEAR(ratio, (33.0 * 33) / (64.0 * 64), 0.03) << ratio;
}

TEST(BakedSlabs, ClosedSphereIsWatertightFromEveryDirection) {
  const test_support::TempDir dir;
  const TriangleMesh sphere = test_support::UvSphere(1, 64, 128);
  for (std::uint32_t depth : {5u, 7u}) {
    const auto svo = runtime::SvoObject::Open(BakeToFile(sphere, depth, -1.01f, 2.02f, dir));
    const double voxel = 2.02 / (1 << depth);
    EXPECT_EQ(HitFraction(*svo, 40000, voxel * 1.8, 1.0), 1.0) << "depth " << depth;
  }
}

TEST(BakedSlabs, RotatedBoxWithSharpEdgesIsWatertight) {
  // Edges and corners at arbitrary angles to the grid: where one slab per voxel fits worst.
  TriangleMesh box = test_support::Box({-0.55f, -0.45f, -0.5f}, {0.55f, 0.45f, 0.5f});
  const double c1 = std::cos(0.5), s1 = std::sin(0.5), c2 = std::cos(0.7), s2 = std::sin(0.7);
  for (Vec3f& p : box.positions) {
    const double x = c1 * p[0] - s1 * p[1], y = s1 * p[0] + c1 * p[1];
    p = {static_cast<float>(c2 * x - s2 * p[2]), static_cast<float>(y),
         static_cast<float>(s2 * x + c2 * p[2])};
  }
  const test_support::TempDir dir;
  for (std::uint32_t depth : {4u, 6u}) {
    const auto svo = runtime::SvoObject::Open(BakeToFile(box, depth, -1.01f, 2.02f, dir));
    EXPECT_EQ(HitFraction(*svo, 20000, 0, -1), 1.0) << "depth " << depth;
  }
}

TEST(BakedSlabs, WithoutContoursTheHitsAreBlockierButStillWatertight) {
  const test_support::TempDir dir;
  const TriangleMesh sphere = test_support::UvSphere(1, 64, 128);
  const auto svo = runtime::SvoObject::Open(
      BakeToFile(sphere, 5, -1.01f, 2.02f, dir, SamplingMode::kFirstHit, false));
  EXPECT_EQ(HitFraction(*svo, 5000, 2.02 / 32 * 1.8, 1.0), 1.0);
}

// Rays from both sides at random points of the plane x = x0 (|y|, |z| < 0.8): the fraction that
// hits, with hits required within max_error of the plane.
double PlaneHitFraction(const runtime::SvoObject& svo, float x0, double max_error) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-0.8f, 0.8f);
  int hits = 0, rays = 0;
  for (int side : {-1, 1})
    for (int i = 0; i < 5000; ++i, ++rays) {
      runtime::Ray ray;
      ray.origin = {x0 + 2.0f * static_cast<float>(side), u(rng), u(rng)};
      const float target[3] = {x0, u(rng), u(rng)};
      float d[3], len = 0;
      for (int a = 0; a < 3; ++a) {
        d[a] = target[a] - ray.origin[a];
        len += d[a] * d[a];
      }
      for (int a = 0; a < 3; ++a) ray.direction[a] = d[a] / std::sqrt(len);
      const auto hit = svo.Intersect(ray);
      if (!hit) continue;
      ++hits;
      EXPECT_NEAR(ray.origin[0] + hit->t * ray.direction[0], x0, max_error);
    }
  return static_cast<double>(hits) / rays;
}

TEST(Stability, ThinSheetsAreHitFromBothSides) {
  // A known failure mode: a one-sided sheet seen from both sides, and a wall thinner than a
  // voxel whose two faces' normals cancel in the voxel mean (the filter then falls back).
  const test_support::TempDir dir;
  const double voxel = 2.02 / 32;
  TriangleMesh sheet;
  sheet.positions = {{0.1f, -1, -1}, {0.1f, 1, -1}, {0.1f, 1, 1}, {0.1f, -1, 1}};
  sheet.triangles = {{0, 1, 2}, {0, 2, 3}};
  sheet.materials.resize(1);
  const auto a = runtime::SvoObject::Open(BakeToFile(sheet, 5, -1.01f, 2.02f, dir));
  EXPECT_EQ(PlaneHitFraction(*a, 0.1f, voxel), 1.0);
  const TriangleMesh wall = test_support::Box({0.095f, -1, -1}, {0.105f, 1, 1});
  const auto b = runtime::SvoObject::Open(BakeToFile(wall, 5, -1.01f, 2.02f, dir));
  EXPECT_EQ(PlaneHitFraction(*b, 0.1f, 1.8 * voxel), 1.0);
}

// Voxels (Morton codes) that a bake of `mesh` occupies.
std::set<std::uint64_t> Occupied(const TriangleMesh& mesh, SamplingMode mode, std::uint32_t vres) {
  SampleOptions so = Options(vres, -1.01f, 2.02f);
  so.mode = mode;
  std::set<std::uint64_t> cells;
  for (const SurfaceSample& s : SampleSixAxes(mesh, so, nullptr).samples) {
    std::uint32_t c[3];
    for (int a = 0; a < 3; ++a)
      c[a] = std::min(vres - 1, static_cast<std::uint32_t>((s.p[a] + 1.01) / 2.02 * vres));
    cells.insert(format::MortonEncode(c[0], c[1], c[2]));
  }
  return cells;
}

// Coverage (Material::alpha_mode, glTF MASK and BLEND, MTL map_d and d): where the surface is
// not there, the six-axis rays pass through it, so a bake sees through cut-out leaves.
struct HalfCounts {
  std::size_t left = 0, right = 0;  // samples with x < -0.05 and x > 0.05
};
HalfCounts CountHalves(const SampleSet& set) {
  HalfCounts c;
  for (const SurfaceSample& s : set.samples) {
    if (s.p[0] < -0.05f) ++c.left;
    if (s.p[0] > 0.05f) ++c.right;
  }
  return c;
}

TEST(Stability, MaskedTexelsAreHolesForTheSamplingRays) {
  const test_support::TempDir dir;
  const auto mask = dir.path() / "mask.pgm";
  // The right half of the texture (u >= 0.5, x >= 0) is there, the left half is not.
  test_support::WriteGreyImage(mask, 64, 64, [](int x, int) { return x >= 32 ? 1.0f : 0.0f; });
  const TriangleMesh opaque = test_support::Square();
  TriangleMesh masked = opaque;
  masked.materials[0].alpha_mode = AlphaMode::kMask;
  masked.materials[0].textures.alpha = mask.string();
  masked.materials[0].textures.alpha_from_first_channel = true;
  TextureCache textures;
  const SampleOptions o = Options(32, -1.01f, 2.02f);
  const HalfCounts all = CountHalves(SampleSixAxes(opaque, o, &textures));
  const HalfCounts cut = CountHalves(SampleSixAxes(masked, o, &textures));
  EXPECT_GT(all.left, 1000u);
  EXPECT_EQ(cut.left, 0u);
  EXPECT_EQ(cut.right, all.right);
  // In parts (one BVH after another) the filter holds too.
  SampleOptions parts = o;
  parts.bvh_parts = 2;
  EXPECT_EQ(CountHalves(SampleSixAxes(masked, parts, &textures)).left, 0u);
}

TEST(Stability, BlendCoverageLetsTheSamplingRaysThroughInProportion) {
  TriangleMesh square = test_support::Square();
  const SampleOptions o = Options(32, -1.01f, 2.02f);
  const std::size_t opaque = SampleSixAxes(square, o, nullptr).samples.size();
  square.materials[0].alpha_mode = AlphaMode::kBlend;
  square.materials[0].alpha = 0.25f;
  const auto run = [&](int threads) {
    oneapi::tbb::global_control c(oneapi::tbb::global_control::max_allowed_parallelism,
                                  static_cast<std::size_t>(threads));
    return SampleSixAxes(square, o, nullptr);
  };
  const SampleSet a = run(1), b = run(2);
  const double n = static_cast<double>(opaque), hits = static_cast<double>(a.samples.size());
  EXPECT_NEAR(hits, 0.25 * n, 5 * std::sqrt(n * 0.25 * 0.75)) << hits << " of " << n;
  ASSERT_EQ(a.samples.size(), b.samples.size());  // the draw depends on the ray alone
  for (std::size_t i = 0; i < a.samples.size(); ++i) ASSERT_EQ(a.samples[i].p, b.samples[i].p);
}

TEST(Coverage, FirstHitMissesACavityNoAxisSeesAllHitsFindsIt) {
  // A closed box with a smaller box inside it: the inner walls are the cavity.
  TriangleMesh mesh = test_support::Box({-1, -1, -1}, {1, 1, 1});
  test_support::Append(mesh, test_support::Box({-0.5f, -0.5f, -0.5f}, {0.5f, 0.5f, 0.5f}));
  const auto first = Occupied(mesh, SamplingMode::kFirstHit, 32);
  const auto all = Occupied(mesh, SamplingMode::kAllHits, 32);
  for (std::uint64_t c : first) EXPECT_TRUE(all.count(c));
  // The inner box has a quarter of the outer's area: coverage = 0.8 in surface voxels.
  const double coverage = static_cast<double>(first.size()) / static_cast<double>(all.size());
  EXPECT_NEAR(coverage, 0.8, 0.03);
  test_support::RecordFigure("first_hit_coverage", coverage);
}

}  // namespace
}  // namespace svolod::baker
