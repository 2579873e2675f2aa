// The runtime's scene and path tracer: shadow rays through the SVO user geometry, images that do
// not depend on the thread count, and a baked bunny against the triangle bunny with an error
// bounded by the renderer's own noise floor.
#include <gtest/gtest.h>
#include <oneapi/tbb/global_control.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <utility>

#include "support/figures.h"
#include "support/file_bytes.h"
#include "support/shapes.h"
#include "svolod/baker/bake.h"
#include "svolod/baker/build_svo.h"
#include "svolod/baker/import.h"
#include "svolod/baker/sample.h"
#include "svolod/baker/tessellate.h"
#include "svolod/format/writer.h"
#include "svolod/runtime/image_error.h"
#include "svolod/runtime/path_tracer.h"
#include "svolod/runtime/render_scene.h"

namespace svolod::runtime {
namespace {

const std::filesystem::path kData = SVOLOD_SHARED_DATA;

// The mean of an image's values (all channels).
double MeanValue(const Image& image) {
  double sum = 0;
  for (float v : image.rgb) sum += v;
  return sum / static_cast<double>(image.rgb.size());
}

// A unit sphere baked at vres 64 into dir/sphere.svo.
std::filesystem::path BakedSphere(const test_support::TempDir& dir) {
  return test_support::BakeTriangleMesh(test_support::UvSphere(1, 48, 96), 6, -1.01f, 2.02f,
                                        dir.path() / "sphere.svo");
}

TEST(RenderScene, ShadowRaysThroughTheSvoUserGeometry) {
  const test_support::TempDir dir;
  RenderScene scene;
  Transform shift;
  shift.m[0][3] = 3;  // the sphere centred at (3, 0, 0)
  scene.AddSvo(SvoObject::Open(BakedSphere(dir)), shift);
  scene.Commit();
  SceneRay through{{0, 0, 0}, {1, 0, 0}};
  EXPECT_TRUE(scene.Occluded(through));
  SceneRay past{{0, 0, 0}, {0, 1, 0}};
  EXPECT_FALSE(scene.Occluded(past));
  SceneRay short_ray{{0, 0, 0}, {1, 0, 0}, 0, 1.5f};  // stops before the sphere
  EXPECT_FALSE(scene.Occluded(short_ray));
  const auto hit = scene.Intersect(through);
  ASSERT_TRUE(hit.has_value());
  EXPECT_TRUE(hit->svo);
  EXPECT_NEAR(hit->t, 2.0f, 0.05f);
  EXPECT_NEAR(hit->n_geom.x, -1.0f, 0.05f);
  // With a wide cone the traversal stops early, at a coarser level, and still hits.
  SceneRay wide = through;
  wide.spread = 0.2f;
  const auto coarse = scene.Intersect(wide);
  ASSERT_TRUE(coarse.has_value());
  EXPECT_GT(coarse->node_size, hit->node_size);
  EXPECT_NEAR(coarse->t, 2.0f, 0.3f);
  // A cone of constant width w stops at the first node no wider than its radius w / 2.
  for (const float w : {0.1f, 0.2f, 0.5f}) {  // node sizes 2.02 / 2^k; leaves 0.0316
    SceneRay cone = through;
    cone.width = w;
    const auto h = scene.Intersect(cone);
    ASSERT_TRUE(h.has_value()) << w;
    EXPECT_LE(h->node_size, 0.5f * w * 1.0001f) << w;
    EXPECT_GT(2 * h->node_size, 0.5f * w) << w;
  }
  // What is not a cone (a negative or non-finite width or spread) descends to the voxels.
  constexpr float kInf = std::numeric_limits<float>::infinity();
  const std::pair<float, float> not_cones[] = {
      {0.5f, -0.1f}, {0.5f, std::nanf("")}, {-0.5f, 0.2f}, {kInf, 0.0f}, {0.5f, kInf}};
  for (const auto& [w, spread] : not_cones) {
    SceneRay cone = through;
    cone.width = w;
    cone.spread = spread;
    const auto h = scene.Intersect(cone);
    ASSERT_TRUE(h.has_value()) << w << " " << spread;
    EXPECT_EQ(h->node_size, hit->node_size) << w << " " << spread;
  }
}

// No self-intersection acne: diffuse rays leaving a baked convex sphere, spawned as the path
// tracer spawns them (SpawnRay: SpawnOffset and leaves_surface; cones), all escape it. The slabs
// are thicker than the sphere they bound, so without leaves_surface some of the grazing ones hit
// the neighbouring voxel's slab at once (6 of 4000 on this smooth sphere; a few percent of the
// bounce rays on a displaced model), and none does with it.
TEST(RenderScene, RaysLeavingAConvexSvoEscapeIt) {
  const test_support::TempDir dir;
  RenderScene scene;
  scene.AddSvo(SvoObject::Open(BakedSphere(dir)), Transform::Identity());
  scene.Commit();
  std::mt19937 rng(3);
  std::normal_distribution<float> g;
  auto unit = [&] {
    Vec3f d;
    do d = {g(rng), g(rng), g(rng)};
    while (Length(d) < 1e-3f);
    return Normalize(d);
  };
  int rays = 0, hits_with = 0, hits_without = 0;
  for (int i = 0; i < 4000; ++i) {
    SceneRay camera;
    camera.direction = unit();
    camera.origin = camera.direction * -4.0f + unit() * 0.5f;  // towards the sphere, off-centre
    camera.spread = 0.002f;
    const auto hit = scene.Intersect(camera);
    if (!hit) continue;
    ASSERT_TRUE(hit->svo);
    Vec3f n = hit->n_geom;
    const bool flipped = Dot(n, camera.direction) > 0;
    if (flipped) n = -n;
    SceneRay bounce = SpawnRay(*hit, n, flipped, 1e-5f);
    ASSERT_TRUE(bounce.leaves_surface);  // an SVO hit
    bounce.direction = Normalize(n + unit());
    bounce.width = hit->t * camera.spread;
    bounce.spread = camera.spread + kDiffuseBounceSpread;
    ++rays;
    hits_with += scene.Intersect(bounce).has_value();
    bounce.leaves_surface = false;
    hits_without += scene.Intersect(bounce).has_value();
  }
  ASSERT_GT(rays, 1000);
  test_support::RecordFigure("bounce_rays", rays);
  test_support::RecordFigure("hits_again_without_leaves_surface", hits_without);
  EXPECT_EQ(hits_with, 0);
  // The acne the rule is for: without this, a rule that did nothing would pass.
  EXPECT_GT(hits_without, 0);
}

// Light leaking: a camera inside a closed baked box, the sun and the sky outside; the triangles'
// image is black. The six-axis bake samples the box from outside: its edge and corner voxels hold
// two or three faces under one slab, which does not enclose the inside, and some paths get out.
// Mean radiance measured here (8 spp), with footprint LOD / without:
// - before leaves_surface and the no-stop-at-the-origin's-node rule: 0.90 / 0.19;
// - with leaves_surface only: 0.28 / 0.086 (a wide cone stopped at the coarse node it started in);
// - with both (now): 0.144 / 0.086.
// The bounds hold what is left, so that either rule's loss shows; the rest is the bake's (a
// cavity no axis sees), for the stability suite.
TEST(PathTracer, LittleLightLeaksIntoAClosedSvo) {
  const test_support::TempDir dir;
  RenderScene scene;
  scene.AddSvo(SvoObject::Open(test_support::BakeTriangleMesh(
                   test_support::Box({-0.9f, -0.5f, -0.7f}, {0.9f, 0.5f, 0.7f}), 6, -1.01f, 2.02f,
                   dir.path() / "box.svo")),
               Transform::Identity());
  scene.Commit();
  Camera inside;
  inside.eye = {0.1f, 0, 0};
  inside.target = {0.8f, -0.5f, 0.6f};
  inside.up = {0, 1, 0};
  inside.vertical_fov_degrees = 90;
  RenderSettings s;
  s.width = 48;
  s.height = 36;
  s.spp = 8;
  const Environment sky{{1, 1, 1}};
  const Sun sun{{0.3f, 1, 0.5f}, {20, 20, 20}};
  auto mean = [&](bool lod) {
    s.footprint_lod = lod;
    return MeanValue(RenderImage(scene, inside, sky, sun, s, nullptr));
  };
  const double with_lod = mean(true), without = mean(false);
  EXPECT_LT(without, 0.12);
  EXPECT_LT(with_lod, 0.2);
  // The control: the same box with its top (+y, towards the sun) open is lit inside, so the
  // bounds above are not met by a renderer that returns black.
  baker::TriangleMesh open = test_support::Box({-0.9f, -0.5f, -0.7f}, {0.9f, 0.5f, 0.7f});
  open.triangles.erase(open.triangles.begin() + 6, open.triangles.begin() + 8);  // the +y face
  RenderScene open_scene;
  open_scene.AddSvo(SvoObject::Open(test_support::BakeTriangleMesh(open, 6, -1.01f, 2.02f,
                                                                   dir.path() / "open.svo")),
                    Transform::Identity());
  open_scene.Commit();
  s.footprint_lod = false;
  const double lit = MeanValue(RenderImage(open_scene, inside, sky, sun, s, nullptr));
  test_support::RecordFigure("closed_mean_radiance", without);
  test_support::RecordFigure("closed_mean_radiance_lod", with_lod);
  test_support::RecordFigure("open_mean_radiance", lit);
  EXPECT_GT(lit, 4 * without) << "open " << lit << ", closed " << without;
  EXPECT_GT(lit, 0.3);
}

// A shared mesh instanced twice (one of them mirrored) hits as the same mesh copied twice to
// world space does, and holds its arrays once.
TEST(RenderScene, InstancedMeshMatchesCopiesAndCostsLess) {
  const baker::TriangleMesh sphere = test_support::UvSphere(1, 24, 48);
  std::vector<Vec3f> positions, normals;
  for (const auto& p : sphere.positions) positions.push_back({p[0], p[1], p[2]});
  for (const auto& n : sphere.normals) normals.push_back({n[0], n[1], n[2]});
  const DisneyMaterial material;
  const float c = std::cos(0.5f), s = std::sin(0.5f);
  Transform a, b;  // a: rotated about z, scaled 1.5; b: mirrored in x, squashed in y
  a.m[0][0] = 1.5f * c, a.m[0][1] = -1.5f * s, a.m[1][0] = 1.5f * s, a.m[1][1] = 1.5f * c;
  a.m[2][2] = 1.5f, a.m[0][3] = -2;
  b.m[0][0] = -c, b.m[0][1] = -s, b.m[1][0] = -s, b.m[1][1] = 0.7f * c, b.m[0][3] = 2;
  b.m[2][3] = -0.5f;
  RenderScene copies, instanced;
  copies.AddTriangles(positions, normals, sphere.triangles, {}, {&material, 1}, a);
  copies.AddTriangles(positions, normals, sphere.triangles, {}, {&material, 1}, b);
  const int mesh =
      instanced.AddTriangleMesh(positions, normals, sphere.triangles, {}, {&material, 1});
  instanced.AddTriangleInstance(mesh, a);
  instanced.AddTriangleInstance(mesh, b);
  copies.Commit();
  instanced.Commit();
  EXPECT_EQ(instanced.triangle_count(), copies.triangle_count());
  EXPECT_LT(instanced.memory().triangle_bytes, copies.memory().triangle_bytes);
  EXPECT_NEAR(instanced.bounds_min().x, copies.bounds_min().x, 1e-5f);
  EXPECT_NEAR(instanced.bounds_max().y, copies.bounds_max().y, 1e-5f);
  int hits = 0;
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 80; ++x) {
      // Irrational offsets keep the rays off the triangle edges.
      const SceneRay ray{{-4.0f + 0.1f * (static_cast<float>(x) + 0.3183f),
                          -2.0f + 0.1f * (static_cast<float>(y) + 0.7071f), 10},
                         Normalize(Vec3f{0.05f, -0.03f, -1})};
      const auto h0 = copies.Intersect(ray), h1 = instanced.Intersect(ray);
      ASSERT_EQ(h0.has_value(), h1.has_value()) << x << " " << y;
      if (!h0) continue;
      ++hits;
      EXPECT_NEAR(h1->t, h0->t, 1e-4f * h0->t);
      EXPECT_NEAR(h1->n_geom.x, h0->n_geom.x, 1e-4f);
      EXPECT_NEAR(h1->n_geom.y, h0->n_geom.y, 1e-4f);
      EXPECT_NEAR(h1->n_geom.z, h0->n_geom.z, 1e-4f);
      EXPECT_NEAR(h1->n_shade.x, h0->n_shade.x, 1e-4f);
      EXPECT_NEAR(h1->n_shade.y, h0->n_shade.y, 1e-4f);
      EXPECT_NEAR(h1->n_shade.z, h0->n_shade.z, 1e-4f);
      EXPECT_FALSE(h1->svo);
      EXPECT_EQ(h1->emitter, -1);
    }
  EXPECT_GT(hits, 400);
}

RenderSettings SmallImage(std::uint64_t seed) {
  RenderSettings s;
  s.width = 64;
  s.height = 48;
  s.spp = 16;
  s.seed = seed;
  return s;
}

const Environment kSky{{0.6f, 0.6f, 0.6f}};
const Sun kSun{{0.3f, 1, 0.5f}, {2, 2, 2}};

TEST(PathTracer, SameImageOnOneAndTwoThreads) {
  const test_support::TempDir dir;
  RenderScene scene;
  scene.AddSvo(SvoObject::Open(BakedSphere(dir)), Transform::Identity());
  scene.Commit();
  const Camera camera = FrameBounds(scene.bounds_min(), scene.bounds_max());
  auto render = [&](int threads) {
    oneapi::tbb::global_control c(oneapi::tbb::global_control::max_allowed_parallelism,
                                  static_cast<std::size_t>(threads));
    return RenderImage(scene, camera, kSky, kSun, SmallImage(3));
  };
  const Image a = render(1), b = render(2);
  EXPECT_EQ(a.rgb, b.rgb);
  float lo = 1e9f, hi = -1e9f;  // and not trivially black or constant
  for (float v : a.rgb) lo = std::min(lo, v), hi = std::max(hi, v);
  EXPECT_GT(hi - lo, 0.1f);
}

// Known answers: sRGB of 1 is 1, of 0.5 is 1.055 * 0.5^(1 / 2.4) - 0.055, of 0.0031308 (the
// curve's knee) is 12.92 * 0.0031308; values above 1 clamp, so 5 against 1 costs nothing in sRGB
// but 4 in linear.
TEST(ImageError, MatchesTheSrgbTransferFunctionAndClamps) {
  // The second pixel: 5 against 1 (both clamp to 1), 0.001 (the linear segment, 12.92 x) against
  // -1 (clamps to 0), 0 against 0.
  Image test{2, 1, {1.0f, 0.5f, 0.0031308f, 5.0f, 0.001f, 0.0f}};
  const Image reference{2, 1, {0.0f, 0.0f, 0.0f, 1.0f, -1.0f, 0.0f}};
  const double half = 1.055 * std::pow(0.5, 1 / 2.4) - 0.055, knee = 12.92 * 0.0031308,
               low = 12.92 * 0.001;
  const ImageError e = CompareImages(test, reference);
  EXPECT_NEAR(e.rmse_srgb, std::sqrt((1 + half * half + knee * knee + low * low) / 6), 1e-6);
  EXPECT_NEAR(e.rmse_linear, std::sqrt((1 + 0.25 + 0.0031308 * 0.0031308 + 16 + 1.001 * 1.001) / 6),
              1e-6);
  EXPECT_NEAR(e.max_abs_srgb, 1.0, 1e-6);
  EXPECT_NEAR(e.psnr_db, 20 * std::log10(1 / e.rmse_srgb), 1e-9);
  const ImageError same = CompareImages(reference, reference);
  EXPECT_EQ(same.rmse_srgb, 0.0);
  EXPECT_TRUE(std::isinf(same.psnr_db));
  // A NaN pixel (a renderer bug) must not read as a perfect match.
  Image broken = reference;
  broken.rgb[1] = std::nanf("");
  const ImageError nan = CompareImages(broken, reference);
  EXPECT_TRUE(std::isnan(nan.rmse_srgb));
  EXPECT_TRUE(std::isnan(nan.psnr_db));
  test.width = 1;
  test.height = 2;  // the same pixel count, another shape
  EXPECT_THROW(CompareImages(test, reference), std::invalid_argument);
}

// rel_mse is the mean of (a - b)^2 / (b^2 + 0.01) in linear values; a mask keeps only its
// pixels, for every measure.
TEST(ImageError, RelativeMseAndTheMaskedPixels) {
  const Image test{2, 1, {0.2f, 0.2f, 0.2f, 1.0f, 1.0f, 1.0f}};
  const Image reference{2, 1, {0.1f, 0.1f, 0.1f, 0.0f, 0.0f, 0.0f}};
  const ImageError all = CompareImages(test, reference);
  EXPECT_NEAR(all.rel_mse, (3 * 0.01 / 0.02 + 3 * 1 / 0.01) / 6, 1e-4);
  EXPECT_EQ(all.pixels, 2u);
  const std::uint8_t first[] = {1, 0};
  const ImageError masked = CompareImages(test, reference, first);
  EXPECT_EQ(masked.pixels, 1u);
  EXPECT_NEAR(masked.rel_mse, 0.01 / 0.02, 1e-4);
  EXPECT_NEAR(masked.rmse_linear, 0.1, 1e-6);
  const std::uint8_t wrong_size[] = {1};
  EXPECT_THROW(CompareImages(test, reference, wrong_size), std::invalid_argument);
}

double Rmse(const Image& a, const Image& b) {
  double sum = 0;
  for (std::size_t i = 0; i < a.rgb.size(); ++i) {
    const double d = std::min(a.rgb[i], 1.0f) - std::min(b.rgb[i], 1.0f);
    sum += d * d;
  }
  return std::sqrt(sum / static_cast<double>(a.rgb.size()));
}

TEST(PathTracer, BakedBunnyMatchesTheTriangleBunnyWithinTheNoiseFloor) {
  const auto ply = kData / "scanned/bunny/bun_zipper.ply";
  if (!std::filesystem::exists(ply)) GTEST_SKIP() << "missing " << ply;
  const test_support::TempDir dir;
  baker::BakeOptions bake;
  bake.input = ply;
  bake.output = dir.path() / "bunny.svo";
  bake.mesh.vres = 256;
  baker::Bake(bake);

  RenderScene triangles, voxels;
  const baker::TriangleMesh mesh =
      baker::Tessellate(baker::ImportMesh(ply), {0, 0, 6, false}, nullptr, nullptr);
  std::vector<Vec3f> positions;
  for (const auto& p : mesh.positions) positions.push_back({p[0], p[1], p[2]});
  const DisneyMaterial material;  // the baker's default material has the same parameters
  triangles.AddTriangles(positions, {}, mesh.triangles, {}, {&material, 1}, Transform::Identity());
  triangles.Commit();
  voxels.AddSvo(SvoObject::Open(bake.output), Transform::Identity());
  voxels.Commit();
  const Camera camera = FrameBounds(triangles.bounds_min(), triangles.bounds_max());
  const Image truth = RenderImage(triangles, camera, kSky, kSun, SmallImage(1));
  const Image truth2 = RenderImage(triangles, camera, kSky, kSun, SmallImage(2));
  const Image lod = RenderImage(voxels, camera, kSky, kSun, SmallImage(1));
  // Two independent triangle renders differ by sqrt(2) times the per-image noise; a baked
  // bunny at vres 256 (voxels of about a pixel here) adds little on top of that noise. The bound:
  // the SVO's error may exceed the triangle-vs-triangle noise by 50% plus 0.02 of image range
  // (the silhouette's voxel steps).
  const double noise = Rmse(truth, truth2), error = Rmse(truth, lod);
  EXPECT_LT(error, 1.5 * noise + 0.02) << "noise " << noise;
  test_support::RecordFigure("rmse_svo", error);
  test_support::RecordFigure("rmse_noise", noise);
  // No bias: the SVO reflects as much light as the triangles. Drawing n_shade from the whole
  // normal distribution and dropping the paths whose normal faces away from the viewer made this
  // bunny 0.91% darker (and wide distributions far more); the visible distribution leaves 0.29%
  // (means over the image, deterministic seeds, so the bound sits between the two).
  test_support::RecordFigure("mean_svo_over_triangles", MeanValue(lod) / MeanValue(truth));
  EXPECT_NEAR(MeanValue(lod) / MeanValue(truth), 1.0, 0.0075);
}

}  // namespace
}  // namespace svolod::runtime
