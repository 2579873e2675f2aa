// The path tracer's lights and lens (runtime/environment_map.h, runtime/path_tracer.h,
// runtime/render_scene.h):
//  - the lat-long environment map: its mapping, loading through OpenImageIO and its errors, the
//    sampler's chi-square goodness of fit against its own Pdf, the Pdf integrating to 1, and
//    importance sampling against cosine sampling on a map with a small bright region;
//  - renders with known answers: a diffuse plane under a constant-colour map (the same as under
//    the constant environment, and L times the BRDF's directional albedo), under a bright-spot
//    map (the brute-force quadrature, with and without light sampling), and under a large
//    emissive quad (the rectangle's form factor), an emitter seen directly;
//  - the thin lens: aperture 0 is the pinhole bit for bit; the plane of focus stays sharp while a
//    nearer point blurs into the circle of confusion.
// Every random number comes from a seeded generator, so each result is deterministic. Tolerances
// of Monte Carlo estimates are 5 standard errors (a false failure about once in 1.7 million
// runs per comparison), plus the reference's own quadrature error where there is one.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <oneapi/tbb/global_control.h>

#include "support/figures.h"
#include "support/file_bytes.h"
#include "support/statistics.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <functional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "../runtime/src/render/alias_table.h"  // internal: the emitter sampler
#include "svolod/runtime/disney_brdf.h"
#include "svolod/runtime/environment_map.h"
#include "svolod/runtime/path_tracer.h"
#include "svolod/runtime/render_scene.h"

namespace svolod::runtime {
namespace {

constexpr double kPiD = 3.14159265358979323846;

// Line-buffered stdout, so that the measured values show up as the tests run.
const int kLineBuffered = std::setvbuf(stdout, nullptr, _IOLBF, 0);

// Uniform floats in [0, 1) on the 2^-24 grid.
struct Rng {
  std::mt19937_64 engine;
  explicit Rng(std::uint64_t seed) : engine(seed) {}
  float Uniform() { return static_cast<float>(engine() >> 40) * 0x1p-24f; }
  Vec2f Uniform2() { return {Uniform(), Uniform()}; }
};

void WriteExr(const std::filesystem::path& path, int width, int height,
              const std::vector<float>& rgb) {
  auto out = OIIO::ImageOutput::create(path.string());
  ASSERT_TRUE(out);
  const OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::FLOAT);
  ASSERT_TRUE(out->open(path.string(), spec));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, rgb.data()));
  ASSERT_TRUE(out->close());
}

std::vector<float> Texels(int width, int height, const std::function<Vec3f(int, int)>& value) {
  std::vector<float> rgb;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const Vec3f c = value(x, y);
      rgb.insert(rgb.end(), {c.x, c.y, c.z});
    }
  return rgb;
}

// A map with a gradient, a bright spot and a black rectangle, in which the texels of the spot
// and of the black region's interior test the distribution's support.
Vec3f NonUniformTexel(int x, int y) {
  if (x >= 4 && x < 12 && y >= 18 && y < 26) return {0, 0, 0};
  Vec3f c{0.1f + static_cast<float>(x) / 64, 0.2f + 0.5f * static_cast<float>(y) / 32, 0.3f};
  if (x >= 40 && x < 42 && y >= 10 && y < 12) c = c * 200;
  return c;
}

double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}
double Variance(const std::vector<double>& v) {
  const double m = Mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return s / static_cast<double>(v.size() - 1);
}

// ---- the environment map -------------------------------------------------------------------

TEST(EnvironmentMap, MappingFollowsTheDocumentedConvention) {
  const Vec2f front = EnvironmentMap::DirectionToUv({0, 0, -1});
  EXPECT_NEAR(front.x, 0.5f, 1e-6f);
  EXPECT_NEAR(front.y, 0.5f, 1e-6f);
  EXPECT_NEAR(EnvironmentMap::DirectionToUv({1, 0, 0}).x, 0.75f, 1e-6f);
  EXPECT_NEAR(EnvironmentMap::DirectionToUv({-1, 0, 0}).x, 0.25f, 1e-6f);
  EXPECT_NEAR(EnvironmentMap::DirectionToUv({0, 1, 0}).y, 0.0f, 1e-6f);
  EXPECT_NEAR(EnvironmentMap::DirectionToUv({0, -1, 0}).y, 1.0f, 1e-6f);
  Rng rng(1);
  for (int i = 0; i < 1000; ++i) {
    const Vec2f uv = rng.Uniform2();
    const Vec3f d = EnvironmentMap::UvToDirection(uv);
    const Vec2f back = EnvironmentMap::DirectionToUv(d);
    EXPECT_NEAR(Length(d), 1.0f, 1e-5f);
    EXPECT_NEAR(back.y, uv.y, 1e-4f);
    if (uv.y > 0.01f && uv.y < 0.99f) {
      EXPECT_NEAR(back.x, uv.x, 1e-4f);
    }
  }
  // Bilinear: exact at texel centres, the average halfway between two of them (periodic in u).
  const auto map =
      EnvironmentMap::FromPixels(4, 2, Texels(4, 2, [](int x, int y) {
                                   return Vec3f{static_cast<float>(x), static_cast<float>(y), 1};
                                 }));
  const Vec3f centre = map->Lookup(EnvironmentMap::UvToDirection({2.5f / 4, 0.5f / 2}));
  EXPECT_NEAR(centre.x, 2.0f, 1e-5f);
  EXPECT_NEAR(centre.y, 0.0f, 1e-5f);
  const Vec3f seam = map->Lookup(EnvironmentMap::UvToDirection({0.0f, 0.5f / 2}));
  EXPECT_NEAR(seam.x, 1.5f, 1e-4f);  // between x = 3 and x = 0
}

TEST(EnvironmentMap, EnvironmentScalesAndRotatesTheMap) {
  const auto map = EnvironmentMap::FromPixels(64, 32, Texels(64, 32, NonUniformTexel));
  Environment env;
  env.map = map;
  env.intensity = 2;
  env.rotation_degrees = 90;
  // Documented: at 90 degrees what the map shows towards -Z is seen towards -X.
  const Vec3f a = env.Le({-1, 0, 0}), b = map->Lookup({0, 0, -1});
  EXPECT_NEAR(a.x, 2 * b.x, 1e-5f);
  EXPECT_NEAR(a.y, 2 * b.y, 1e-5f);
  Rng rng(2);
  int black = 0;
  const int n = 10000;
  for (int i = 0; i < n; ++i) {
    const EnvironmentSample s = env.Sample(rng.Uniform2());
    ASSERT_GT(s.pdf, 0);
    EXPECT_NEAR(env.Pdf(s.direction), s.pdf, 2e-3f * s.pdf);
    black += MaxComponent(env.Le(s.direction)) > 0 ? 0 : 1;
  }
  // Only the inner halves of the black rectangle's border texels, where the sampling function
  // (the texel's average of the bilinear lookup) is positive but the lookup is 0, waste samples.
  EXPECT_LT(black, n / 100);
  const Environment constant = Environment::Constant({0.5f, 0.25f, 1});
  EXPECT_FALSE(constant.IsBlack());
  EXPECT_EQ(constant.Le({0, 1, 0}).y, 0.25f);
  EXPECT_FLOAT_EQ(constant.Pdf({0, 1, 0}), static_cast<float>(1 / (4 * kPiD)));
  EXPECT_TRUE(Environment::Constant({0, 0, 0}).IsBlack());
}

TEST(EnvironmentMap, LoadReadsFilesAndNamesTheFileInErrors) {
  const test_support::TempDir dir;
  const auto exr = dir.path() / "sky.exr";
  WriteExr(exr, 64, 32, Texels(64, 32, NonUniformTexel));
  const Environment env = Environment::FromFile(exr, 1.5f, 0);
  ASSERT_TRUE(env.map);
  EXPECT_EQ(env.map->width(), 64);
  EXPECT_EQ(env.map->height(), 32);
  const Vec3f d = EnvironmentMap::UvToDirection({20.5f / 64, 5.5f / 32});
  EXPECT_NEAR(env.Le(d).x, 1.5f * NonUniformTexel(20, 5).x, 1e-4f);

  // An 8-bit PNG holds sRGB values: 188 / 255 is linear 0.5029 (IEC 61966-2-1).
  const auto png = dir.path() / "grey.png";
  {
    auto out = OIIO::ImageOutput::create(png.string());
    ASSERT_TRUE(out);
    const std::vector<unsigned char> grey(4 * 2, 188);
    ASSERT_TRUE(out->open(png.string(), OIIO::ImageSpec(4, 2, 1, OIIO::TypeDesc::UINT8)));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, grey.data()));
    ASSERT_TRUE(out->close());
  }
  const auto grey = EnvironmentMap::Load(png);
  const Vec3f g = grey->Lookup({0, 0, -1});
  EXPECT_NEAR(g.x, 0.5029f, 2e-3f);
  EXPECT_EQ(g.x, g.z);

  auto expect_error = [](const std::function<void()>& f, const std::string& name,
                         const std::string& problem) {
    try {
      f();
      ADD_FAILURE() << "no error for " << name;
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(name), std::string::npos) << what;
      EXPECT_NE(what.find(problem), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  };
  const auto missing = dir.path() / "missing.exr";
  expect_error([&] { (void)Environment::FromFile(missing); }, missing.string(), "no such file");
  const auto junk = dir.path() / "junk.exr";
  std::ofstream(junk) << "not an image\n";
  expect_error([&] { (void)EnvironmentMap::Load(junk); }, junk.string(), "cannot read");
  const auto nan = dir.path() / "nan.exr";
  WriteExr(nan, 4, 2, Texels(4, 2, [](int x, int y) {
             return x == 3 && y == 1 ? Vec3f{0, NAN, 0} : Vec3f{1, 1, 1};
           }));
  expect_error([&] { (void)EnvironmentMap::Load(nan); }, nan.string(), "(3, 1) is not finite");
  expect_error([] { (void)EnvironmentMap::FromPixels(0, 0, {}); }, "environment map", "no pixels");
}

// Chi-square test of a direction sampler on the map's own (u, v) grid refined 2 x 2 per texel:
// within a texel the sampler's (u, v) density is constant, so each cell's expected mass is
// Pdf(centre) 2 pi^2 sin(theta(centre)) du dv exactly, the Jacobian of the lat-long mapping
// times the cell's area. The refinement tests the uniformity within texels as well. Cells are
// pooled to an expected count of at least 5 (Cochran's rule), as in test_normal_sampling.cpp.
struct ChiSquareResult {
  double chi2 = 0, p_value = 0, total_mass = 0;
  int dof = 0;
  std::uint64_t outside_support = 0;
};

ChiSquareResult ChiSquareOnTheMapGrid(int width, int height,
                                      const std::function<Vec3f(Rng&)>& sample,
                                      const std::function<double(Vec3f)>& pdf,
                                      const std::function<Vec3f(Vec3f)>& to_map, int samples) {
  const int cw = 2 * width, ch = 2 * height;
  std::vector<double> observed(static_cast<std::size_t>(cw * ch), 0.0), mass(observed.size());
  Rng rng(7);
  for (int i = 0; i < samples; ++i) {
    const Vec2f uv = EnvironmentMap::DirectionToUv(to_map(sample(rng)));
    const int x = std::min(cw - 1, static_cast<int>(uv.x * static_cast<float>(cw)));
    const int y = std::min(ch - 1, static_cast<int>(uv.y * static_cast<float>(ch)));
    ++observed[static_cast<std::size_t>(y * cw + x)];
  }
  ChiSquareResult r;
  for (int y = 0; y < ch; ++y)
    for (int x = 0; x < cw; ++x) {
      const Vec3f d =
          EnvironmentMap::UvToDirection({(static_cast<float>(x) + 0.5f) / static_cast<float>(cw),
                                         (static_cast<float>(y) + 0.5f) / static_cast<float>(ch)});
      const double sin_theta = std::sqrt(double{d.x} * d.x + double{d.z} * d.z);
      // pdf is in world space; the map-space direction's world twin has the same density.
      mass[static_cast<std::size_t>(y * cw + x)] =
          pdf(d) * 2 * kPiD * kPiD * sin_theta / (static_cast<double>(cw) * ch);
      r.total_mass += mass[static_cast<std::size_t>(y * cw + x)];
    }
  struct Cell {
    double expected, observed;
  };
  std::vector<Cell> cells;
  for (std::size_t i = 0; i < mass.size(); ++i) {
    const double e = mass[i] / r.total_mass * samples;
    if (e == 0 && observed[i] > 0) r.outside_support += static_cast<std::uint64_t>(observed[i]);
    if (e > 0) cells.push_back({e, observed[i]});
  }
  std::sort(cells.begin(), cells.end(),
            [](const Cell& a, const Cell& b) { return a.expected < b.expected; });
  std::vector<Cell> pooled;
  Cell pool{0, 0};
  for (const Cell& c : cells) {
    pool.expected += c.expected;
    pool.observed += c.observed;
    if (pool.expected >= 5) pooled.push_back(pool), pool = {0, 0};
  }
  if (pool.expected > 0 && !pooled.empty())
    pooled.back().expected += pool.expected, pooled.back().observed += pool.observed;
  for (const Cell& c : pooled)
    r.chi2 += (c.observed - c.expected) * (c.observed - c.expected) / c.expected;
  r.dof = static_cast<int>(pooled.size()) - 1;
  r.p_value = test_support::ChiSquarePValue(r.chi2, r.dof);
  return r;
}

// Two chi-square tests in this file; the Sidak-corrected level keeps the chance of any false
// rejection at 1%.
const double kAlpha = 1 - std::pow(1 - 0.01, 1.0 / 2);

TEST(EnvironmentMap, SamplerMatchesItsPdf) {
  const test_support::TempDir dir;
  const auto path = dir.path() / "non_uniform.exr";
  WriteExr(path, 64, 32, Texels(64, 32, NonUniformTexel));
  const auto map = EnvironmentMap::Load(path);
  const auto r = ChiSquareOnTheMapGrid(
      64, 32, [&](Rng& rng) { return map->Sample(rng.Uniform2()).direction; },
      [&](Vec3f d) { return map->Pdf(d); }, [](Vec3f d) { return d; }, 2000000);
  test_support::RecordFigure("map_chi2_p", r.p_value);
  EXPECT_EQ(r.outside_support, 0u);
  EXPECT_GT(r.dof, 1000);
  EXPECT_GE(r.p_value, kAlpha);
  EXPECT_NEAR(r.total_mass, 1.0, 1e-4);

  // The same through Environment with a rotation: samples and Pdf in world space, binned after
  // turning them back into the map's frame.
  Environment env;
  env.map = map;
  env.rotation_degrees = 33;
  const float a = 33 * kPi / 180;
  const auto rotated = ChiSquareOnTheMapGrid(
      64, 32, [&](Rng& rng) { return env.Sample(rng.Uniform2()).direction; },
      [&](Vec3f map_d) {
        // The world direction that the map direction map_d is seen in.
        return env.Pdf({std::cos(a) * map_d.x + std::sin(a) * map_d.z, map_d.y,
                        -std::sin(a) * map_d.x + std::cos(a) * map_d.z});
      },
      [&](Vec3f d) {
        return Vec3f{std::cos(a) * d.x - std::sin(a) * d.z, d.y,
                     std::sin(a) * d.x + std::cos(a) * d.z};
      },
      1000000);
  test_support::RecordFigure("rotated_map_chi2_p", rotated.p_value);
  EXPECT_EQ(rotated.outside_support, 0u);
  EXPECT_GE(rotated.p_value, kAlpha);
}

// Midpoint quadrature over the sphere on a grid unrelated to the map's texels; its error is of
// the order of the cells the texel edges cut, well below 0.5% at this resolution.
double IntegrateOverSphere(const std::function<double(Vec3f)>& f, int n_theta = 1500,
                           int n_phi = 3000) {
  double sum = 0;
  const double dt = kPiD / n_theta, dp = 2 * kPiD / n_phi;
  for (int i = 0; i < n_theta; ++i) {
    const double theta = (i + 0.5) * dt, st = std::sin(theta), ct = std::cos(theta);
    for (int j = 0; j < n_phi; ++j) {
      const double phi = (j + 0.5) * dp;
      sum += f({static_cast<float>(st * std::cos(phi)), static_cast<float>(ct),
                static_cast<float>(st * std::sin(phi))}) *
             st;
    }
  }
  return sum * dt * dp;
}

TEST(EnvironmentMap, PdfIntegratesToOne) {
  const auto non_uniform = EnvironmentMap::FromPixels(64, 32, Texels(64, 32, NonUniformTexel));
  const auto constant = EnvironmentMap::FromPixels(16, 8, Texels(16, 8, [](int, int) {
                                                     return Vec3f{1, 1, 1};
                                                   }));
  const double a = IntegrateOverSphere([&](Vec3f d) { return non_uniform->Pdf(d); });
  const double b = IntegrateOverSphere([&](Vec3f d) { return constant->Pdf(d); });
  test_support::RecordFigure("pdf_integral_map", a);
  test_support::RecordFigure("pdf_integral_constant", b);
  EXPECT_NEAR(a, 1.0, 5e-3);
  EXPECT_NEAR(b, 1.0, 5e-3);
  // A map of one colour samples close to uniformly: sin theta at the row centres stands for the
  // exact sin theta of the solid angle.
  // At a row's centre the two agree up to the midpoint rule's error in the row sum of sin theta
  // (0.6% for 8 rows).
  EXPECT_NEAR(constant->Pdf(EnvironmentMap::UvToDirection({0.3f, 3.5f / 8})), 1 / (4 * kPiD),
              0.01 / (4 * kPiD));
}

// Irradiance at an upward normal from a map with a small bright region: the map's importance
// sampling against cosine-weighted hemisphere sampling, both against a quadrature of the map.
TEST(EnvironmentMap, ImportanceSamplingBeatsCosineSamplingOnABrightSpot) {
  const int w = 128, h = 64;
  const auto map = EnvironmentMap::FromPixels(
      w, h, Texels(w, h, [](int x, int y) {
        const float v = x >= 20 && x < 22 && y >= 12 && y < 14 ? 2000.0f : 0.05f;
        return Vec3f{v, v, v};
      }));
  // Reference: midpoint rule in (u, v), 8 x 8 points per texel on the upper half, of
  // L cos(theta) 2 pi^2 sin(theta); the bilinear L is smooth within each sub-cell.
  double reference = 0;
  const int sub = 8;
  for (int y = 0; y < h / 2 * sub; ++y)
    for (int x = 0; x < w * sub; ++x) {
      const Vec3f d = EnvironmentMap::UvToDirection(
          {(static_cast<float>(x) + 0.5f) / static_cast<float>(w * sub),
           (static_cast<float>(y) + 0.5f) / static_cast<float>(h * sub)});
      const double sin_theta = std::sqrt(double{d.x} * d.x + double{d.z} * d.z);
      reference += map->Lookup(d).x * std::max(0.0f, d.y) * 2 * kPiD * kPiD * sin_theta;
    }
  reference /= static_cast<double>(w * sub) * (h * sub);

  const int n = 200000;
  std::vector<double> is(n), cosine(n);
  Rng rng(11);
  for (int i = 0; i < n; ++i) {
    const EnvironmentSample s = map->Sample(rng.Uniform2());
    is[static_cast<std::size_t>(i)] =
        s.pdf > 0 ? map->Lookup(s.direction).x * std::max(0.0f, s.direction.y) / s.pdf : 0;
    // Cosine-weighted about +Y (Malley's method): L cos / (cos / pi) = pi L.
    const Vec2f u = rng.Uniform2();
    const float r = std::sqrt(u.x), phi = 2 * kPi * u.y;
    const Vec3f d{r * std::cos(phi), std::sqrt(std::max(0.0f, 1 - u.x)), r * std::sin(phi)};
    cosine[static_cast<std::size_t>(i)] = kPiD * map->Lookup(d).x;
  }
  const double var_is = Variance(is), var_cos = Variance(cosine);
  const double se_is = std::sqrt(var_is / n), se_cos = std::sqrt(var_cos / n);
  test_support::RecordFigure("irradiance_reference", reference);
  test_support::RecordFigure("irradiance_importance_sampled", Mean(is));
  test_support::RecordFigure("irradiance_cosine_sampled", Mean(cosine));
  test_support::RecordFigure("variance_ratio", var_cos / var_is);
  EXPECT_NEAR(Mean(is), reference, 5 * se_is + 1e-3 * reference);
  EXPECT_NEAR(Mean(cosine), reference, 5 * se_cos + 1e-3 * reference);
  EXPECT_LT(var_is, var_cos / 100);
}

// ---- renders -------------------------------------------------------------------------------

void AddQuad(RenderScene& scene, Vec3f corner, Vec3f edge_u, Vec3f edge_v,
             const DisneyMaterial& m) {
  const std::vector<Vec3f> p = {corner, corner + edge_u, corner + edge_u + edge_v, corner + edge_v};
  const std::vector<std::array<std::uint32_t, 3>> t = {{0, 1, 2}, {0, 2, 3}};
  scene.AddTriangles(p, {}, t, {}, {&m, 1}, Transform::Identity());
}

// A diffuse-looking Disney material: no specular reflectance at normal incidence, no sheen, no
// clearcoat. Its directional albedo is not exactly base_color (Burley's retro-reflective diffuse,
// Schlick's Fresnel towards grazing), so references integrate DisneyEval itself.
DisneyMaterial Diffuse(float albedo) {
  DisneyMaterial m;
  m.base_color = {albedo, albedo, albedo};
  m.specular = 0;
  m.roughness = 0.5f;
  return m;
}

// The plane y = 0 (40 x 40) seen from straight above through a 6 degree field of view: every
// pixel sees the plane within 4.3 degrees of its normal.
struct PlaneSetup {
  RenderScene scene;
  Camera camera;
  PlaneSetup(const DisneyMaterial& plane, float eye_height) {
    AddQuad(scene, {-20, 0, -20}, {0, 0, 40}, {40, 0, 0}, plane);
    camera.eye = {0, eye_height, 0};
    camera.target = {0, 0, 0};
    camera.up = {0, 0, -1};
    camera.vertical_fov_degrees = 6;
  }
};

RenderSettings Small(int spp, std::uint64_t seed) {
  RenderSettings s;
  s.width = 32;
  s.height = 32;
  s.spp = spp;
  s.seed = seed;
  s.max_bounces = 1;  // the plane's first bounce, with both strategies for every path length
  return s;
}

// Mean of one channel over the image and its standard error: pixels are independent (each is
// seeded by its own PCG32 stream) and see nearly the same integral.
struct PixelStats {
  double mean = 0, se = 0, sd = 0;
};
PixelStats Stats(const Image& image, int channel) {
  std::vector<double> v;
  for (std::size_t i = static_cast<std::size_t>(channel); i < image.rgb.size(); i += 3)
    v.push_back(image.rgb[i]);
  PixelStats s;
  s.mean = Mean(v);
  s.sd = std::sqrt(Variance(v));
  s.se = s.sd / std::sqrt(static_cast<double>(v.size()));
  return s;
}

// Outgoing radiance towards the normal of a surface at the origin with normal +Y, for incident
// radiance `radiance(direction)` over the upper hemisphere: midpoint rule in (cos theta, phi).
double ReflectedRadiance(const DisneyMaterial& m, const std::function<double(Vec3f)>& radiance,
                         int n_mu = 2000, int n_phi = 64) {
  const Frame frame = Frame::FromNormal({0, 1, 0});
  const Vec3f wo{0, 0, 1};
  double sum = 0;
  for (int i = 0; i < n_mu; ++i) {
    const double mu = (i + 0.5) / n_mu, s = std::sqrt(1 - mu * mu);
    for (int j = 0; j < n_phi; ++j) {
      const double phi = 2 * kPiD * (j + 0.5) / n_phi;
      const Vec3f wi{static_cast<float>(s * std::cos(phi)), static_cast<float>(s * std::sin(phi)),
                     static_cast<float>(mu)};
      sum += DisneyEval(m, wo, wi).x * mu * radiance(frame.ToWorld(wi));
    }
  }
  return sum * (1.0 / n_mu) * (2 * kPiD / n_phi);
}

TEST(PathTracerLights, ConstantMapRendersLikeTheConstantEnvironment) {
  const test_support::TempDir dir;
  const Vec3f l{0.5f, 0.75f, 1.0f};
  const auto path = dir.path() / "constant.exr";
  WriteExr(path, 32, 16, Texels(32, 16, [&](int, int) { return l; }));
  const float rho = 0.6f;
  PlaneSetup setup(Diffuse(rho), 0.5f);
  setup.scene.Commit();
  const Image by_map =
      RenderImage(setup.scene, setup.camera, Environment::FromFile(path), Sun{}, Small(16, 1));
  const Image constant =
      RenderImage(setup.scene, setup.camera, Environment::Constant(l), Sun{}, Small(16, 2));
  // Known answer: L times the directional albedo at normal view (the plane hides the lower
  // hemisphere). Quadrature error < 1e-4; the view directions' 4.3 degree spread changes the
  // Disney BRDF by far less than 0.5%, the slack added to 5 standard errors.
  const double albedo = ReflectedRadiance(Diffuse(rho), [](Vec3f) { return 1.0; });
  test_support::RecordFigure("albedo_over_base_colour", albedo / rho);
  EXPECT_NEAR(albedo / rho, 1.0, 0.1);  // diffuse-like: within 10% of rho
  for (int c = 0; c < 3; ++c) {
    const PixelStats a = Stats(by_map, c), b = Stats(constant, c);
    const double expected = albedo * l[c];
    test_support::RecordFigure(test_support::FigureKey("channel", c, "map"), a.mean);
    test_support::RecordFigure(test_support::FigureKey("channel", c, "constant"), b.mean);
    test_support::RecordFigure(test_support::FigureKey("channel", c, "expected"), expected);
    EXPECT_NEAR(a.mean, expected, 5 * a.se + 5e-3 * expected);
    EXPECT_NEAR(b.mean, expected, 5 * b.se + 5e-3 * expected);
    EXPECT_NEAR(a.mean, b.mean, 5 * std::hypot(a.se, b.se) + 1e-3 * expected);
  }
}

TEST(PathTracerLights, BrightSpotMapAgreesWithQuadratureWithAndWithoutLightSampling) {
  const int w = 128, h = 64;
  Environment env;
  env.map = EnvironmentMap::FromPixels(
      w, h, Texels(w, h, [](int x, int y) {
        const float v = x >= 20 && x < 22 && y >= 12 && y < 14 ? 2000.0f : 0.05f;
        return Vec3f{v, v, v};
      }));
  const DisneyMaterial plane = Diffuse(0.5f);
  PlaneSetup setup(plane, 0.5f);
  setup.scene.Commit();
  const Image nee = RenderImage(setup.scene, setup.camera, env, Sun{}, Small(16, 3));
  RenderSettings brdf_only = Small(256, 4);
  brdf_only.light_sampling = false;
  const Image bsdf = RenderImage(setup.scene, setup.camera, env, Sun{}, brdf_only);
  const double reference = ReflectedRadiance(
      plane, [&](Vec3f d) { return env.Le(d).x; }, 4000, 1024);
  const PixelStats a = Stats(nee, 0), b = Stats(bsdf, 0);
  // Per-sample standard deviations: a pixel averages spp samples.
  const double sd_nee = a.sd * std::sqrt(16.0), sd_bsdf = b.sd * std::sqrt(256.0);
  test_support::RecordFigure("plane_reference", reference);
  test_support::RecordFigure("plane_mis", a.mean);
  test_support::RecordFigure("plane_brdf_only", b.mean);
  test_support::RecordFigure("sd_ratio", sd_bsdf / sd_nee);
  // The quadrature puts about 16 x 220 points (phi x theta) on the 2 x 2 texel spot: 1% slack.
  EXPECT_NEAR(a.mean, reference, 5 * a.se + 0.01 * reference);
  EXPECT_NEAR(b.mean, reference, 5 * b.se + 0.01 * reference);
  EXPECT_NEAR(a.mean, b.mean, 5 * std::hypot(a.se, b.se));
  EXPECT_LT(sd_nee, sd_bsdf / 5);
}

// The rectangle-to-point form factor for a point below a corner of a parallel a x b rectangle at
// height h (Howell's catalogue of configuration factors: a differential element to a parallel
// rectangle, the normal through a corner): with A = a / h, B = b / h,
//   F = 1 / (2 pi) [A / sqrt(1 + A^2) atan(B / sqrt(1 + A^2)) + B / sqrt(1 + B^2)
//       atan(A / sqrt(1 + B^2))],
// and the irradiance from a Lambertian emitter of radiance L is E = pi L F.
double CornerFormFactor(double a, double b, double h) {
  const double A = a / h, B = b / h;
  return (A / std::sqrt(1 + A * A) * std::atan(B / std::sqrt(1 + A * A)) +
          B / std::sqrt(1 + B * B) * std::atan(A / std::sqrt(1 + B * B))) /
         (2 * kPiD);
}

struct QuadLightResult {
  double sd_mis = 0, sd_brdf = 0;  // per sample
};

// A plane of albedo 0.5 under a square emitter of half-size `half` at height 1 (two triangles),
// rendered with and without light sampling, against the quadrature of the reflected radiance.
QuadLightResult PlaneUnderQuad(float half, int brdf_spp) {
  const float height = 1, le = 1.5f;
  DisneyMaterial emitter;
  emitter.base_color = {0, 0, 0};
  emitter.specular = 0;
  emitter.emission = {le, le, le};
  const DisneyMaterial plane = Diffuse(0.5f);
  PlaneSetup setup(plane, 0.5f);
  AddQuad(setup.scene, {-half, height, -half}, {2 * half, 0, 0}, {0, 0, 2 * half}, emitter);
  setup.scene.Commit();
  EXPECT_EQ(setup.scene.emitter_count(), 2u);
  const Environment black = Environment::Constant({0, 0, 0});

  // The reference: the reflected radiance integrated over the square in area measure,
  // f L cos(theta_x) cos(theta_y) / r^2 dA (midpoint rule, 600^2 points). The same quadrature
  // with f = 1 / pi must give E / pi = L F (the form factor), which checks it.
  const int n = 600;
  const Frame frame = Frame::FromNormal({0, 1, 0});
  double reflected = 0, lambert = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const Vec3f y{-half + 2 * half * (static_cast<float>(i) + 0.5f) / n, height,
                    -half + 2 * half * (static_cast<float>(j) + 0.5f) / n};
      const double r2 = Dot(y, y);
      const Vec3f wi = Normalize(y);
      const double g = double{wi.y} * wi.y / r2;  // cos at both ends over r^2
      reflected += DisneyEval(plane, {0, 0, 1}, frame.ToLocal(wi)).x * le * g;
      lambert += le * g / kPiD;
    }
  const double da = (2.0 * half / n) * (2.0 * half / n);
  reflected *= da;
  lambert *= da;
  const double form_factor = 4 * CornerFormFactor(half, half, height);
  test_support::RecordFigure(test_support::FigureKey("quad", half, "form_factor"), form_factor);
  test_support::RecordFigure(test_support::FigureKey("quad", half, "quadrature_over_analytic"),
                             lambert / (le * form_factor));
  test_support::RecordFigure(test_support::FigureKey("quad", half, "disney_reflected"), reflected);
  EXPECT_NEAR(lambert, le * form_factor, 1e-3 * le * form_factor);

  const int mis_spp = 16;
  const Image mis = RenderImage(setup.scene, setup.camera, black, Sun{}, Small(mis_spp, 5));
  RenderSettings brdf_only = Small(brdf_spp, 6);
  brdf_only.light_sampling = false;
  const Image bsdf = RenderImage(setup.scene, setup.camera, black, Sun{}, brdf_only);
  const PixelStats a = Stats(mis, 1), b = Stats(bsdf, 1);
  QuadLightResult r;
  r.sd_mis = a.sd * std::sqrt(static_cast<double>(mis_spp));
  r.sd_brdf = b.sd * std::sqrt(static_cast<double>(brdf_spp));
  test_support::RecordFigure(test_support::FigureKey("quad", half, "mis"), a.mean);
  test_support::RecordFigure(test_support::FigureKey("quad", half, "brdf_only"), b.mean);
  // The camera sees the plane within 0.04 of the point the reference integrates for; the
  // irradiance varies by far less than 0.5% there (slack added to 5 standard errors).
  EXPECT_NEAR(a.mean, reflected, 5 * a.se + 5e-3 * reflected);
  EXPECT_NEAR(b.mean, reflected, 5 * b.se + 5e-3 * reflected);
  EXPECT_NEAR(a.mean, b.mean, 5 * std::hypot(a.se, b.se));  // MIS is unbiased
  return r;
}

TEST(PathTracerLights, PlaneUnderAnEmissiveQuadGetsTheFormFactorIrradiance) {
  // A quad that fills most of the hemisphere (form factor 0.83): BRDF sampling alone is nearly
  // ideal there and MIS may cost a little; checked for the answer only.
  PlaneUnderQuad(2, 64);
  // A small quad (form factor 0.06): BRDF sampling rarely hits it, emitter sampling does.
  const QuadLightResult small = PlaneUnderQuad(0.25f, 1024);
  test_support::RecordFigure("small_quad_sd_ratio", small.sd_brdf / small.sd_mis);
  EXPECT_LT(small.sd_mis, small.sd_brdf / 3);
}

TEST(PathTracerLights, EmitterSeenDirectlyReadsItsEmission) {
  RenderScene scene;
  DisneyMaterial emitter;
  emitter.base_color = {0, 0, 0};
  emitter.emission = {2, 3, 4};
  AddQuad(scene, {-10, -10, 0}, {20, 0, 0}, {0, 20, 0}, emitter);
  scene.Commit();
  Camera camera;  // at (0, 0, 5) looking at the quad, which fills the view
  RenderSettings s = Small(4, 7);
  s.max_bounces = 8;
  const Image image = RenderImage(scene, camera, Environment::Constant({0, 0, 0}), Sun{}, s);
  for (std::size_t i = 0; i < image.rgb.size(); ++i)
    ASSERT_NEAR(image.rgb[i], emitter.emission[static_cast<int>(i % 3)], 1e-5f) << i;
}

TEST(PathTracerLights, SameImageOnOneAndTwoThreads) {
  RenderScene scene;
  DisneyMaterial lamp;
  lamp.emission = {3, 2, 1};
  AddQuad(scene, {-20, 0, -20}, {0, 0, 40}, {40, 0, 0}, Diffuse(0.5f));
  AddQuad(scene, {-1, 2, -1}, {2, 0, 0}, {0, 0, 2}, lamp);
  scene.Commit();
  Environment env;
  env.map = EnvironmentMap::FromPixels(64, 32, Texels(64, 32, NonUniformTexel));
  env.rotation_degrees = 20;
  Camera camera;
  camera.eye = {3, 3, 5};
  camera.aperture_radius = 0.1f;
  RenderSettings s = Small(4, 8);
  s.max_bounces = 4;
  auto render = [&](int threads) {
    oneapi::tbb::global_control c(oneapi::tbb::global_control::max_allowed_parallelism,
                                  static_cast<std::size_t>(threads));
    return RenderImage(scene, camera, env, Sun{{0.3f, 1, 0.5f}, {2, 2, 2}}, s);
  };
  const Image a = render(1), b = render(2);
  EXPECT_EQ(a.rgb, b.rgb);
}

// ---- textured emitters and coverage ---------------------------------------------------------

// A quad with corner UVs (0, 0) at `corner` to (1, 1) at the opposite corner, with textures.
void AddTexturedQuad(RenderScene& scene, Vec3f corner, Vec3f edge_u, Vec3f edge_v,
                     const DisneyMaterial& m, const DisneyTextures& textures) {
  const std::vector<Vec3f> p = {corner, corner + edge_u, corner + edge_u + edge_v, corner + edge_v};
  const std::vector<std::array<std::uint32_t, 3>> t = {{0, 1, 2}, {0, 2, 3}};
  const std::vector<Vec2f> uv = {{0, 0}, {1, 0}, {1, 1}, {0, 0}, {1, 1}, {0, 1}};
  scene.AddTriangles(p, {}, t, {}, {&m, 1}, Transform::Identity(), uv, {&textures, 1});
}

// An RGBA float EXR, 64 x 64: the left half (u < 0.5) black and transparent, the right half
// white and opaque.
std::filesystem::path HalfTexture(const std::filesystem::path& dir) {
  const auto path = dir / "half.exr";
  std::vector<float> rgba;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const float v = x >= 32 ? 1.0f : 0.0f;
      rgba.insert(rgba.end(), {v, v, v, v});
    }
  auto out = OIIO::ImageOutput::create(path.string());
  EXPECT_TRUE(out);
  const OIIO::ImageSpec spec(64, 64, 4, OIIO::TypeDesc::FLOAT);
  EXPECT_TRUE(out->open(path.string(), spec));
  EXPECT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, rgba.data()));
  EXPECT_TRUE(out->close());
  return path;
}

TEST(PathTracerLights, TexturedEmitterIsSeenAndSampledByItsTexture) {
  const test_support::TempDir dir;
  DisneyTextures textures;
  textures.emission = HalfTexture(dir.path()).string();
  DisneyMaterial lamp;
  lamp.base_color = {0, 0, 0};
  lamp.specular = 0;
  lamp.emission = {3, 3, 3};

  // Seen directly: the texture's dark half emits nothing, its bright half the full emission.
  {
    RenderScene scene;
    AddTexturedQuad(scene, {-10, -10, 0}, {20, 0, 0}, {0, 20, 0}, lamp, textures);
    scene.Commit();
    Camera camera;  // at (0, 0, 5) looking at the quad, which fills the view
    const Image image =
        RenderImage(scene, camera, Environment::Constant({0, 0, 0}), Sun{}, Small(1, 3));
    EXPECT_NEAR(image.rgb[3 * (16 * 32 + 2)], 0.0f, 1e-5f);   // left
    EXPECT_NEAR(image.rgb[3 * (16 * 32 + 29)], 3.0f, 1e-4f);  // right
  }
  // A plane lit by the textured lamp alone: emitter sampling (chosen by the texture's power,
  // drawn with the texture's radiance) must agree with BRDF sampling, which knows nothing of
  // the light list, within 5 standard errors; a lamp sampled by its factor alone would be biased.
  PlaneSetup setup(Diffuse(0.5f), 0.5f);
  AddTexturedQuad(setup.scene, {-0.5f, 1, -0.5f}, {1, 0, 0}, {0, 0, 1}, lamp, textures);
  setup.scene.Commit();
  ASSERT_EQ(setup.scene.emitter_count(), 2u);
  const Environment black = Environment::Constant({0, 0, 0});
  const Image mis = RenderImage(setup.scene, setup.camera, black, Sun{}, Small(64, 11));
  RenderSettings brdf_only = Small(1024, 12);
  brdf_only.light_sampling = false;
  const Image bsdf = RenderImage(setup.scene, setup.camera, black, Sun{}, brdf_only);
  const PixelStats a = Stats(mis, 0), b = Stats(bsdf, 0);
  // The known answer: the view sees the plane about the origin, where by mirror symmetry the
  // half-lit lamp of emission 3 gives what a uniform lamp of 1.5 does (0.5% slack for the view's
  // extent).
  PlaneSetup uniform(Diffuse(0.5f), 0.5f);
  DisneyMaterial half = lamp;
  half.emission = {1.5f, 1.5f, 1.5f};
  AddQuad(uniform.scene, {-0.5f, 1, -0.5f}, {1, 0, 0}, {0, 0, 1}, half);
  uniform.scene.Commit();
  const PixelStats c =
      Stats(RenderImage(uniform.scene, uniform.camera, black, Sun{}, Small(64, 13)), 0);
  test_support::RecordFigure("textured_lamp_mis", a.mean);
  test_support::RecordFigure("textured_lamp_brdf_only", b.mean);
  test_support::RecordFigure("uniform_lamp", c.mean);
  EXPECT_GT(a.mean, 0.01);
  EXPECT_NEAR(a.mean, b.mean, 5 * std::hypot(a.se, b.se));
  EXPECT_NEAR(a.mean, c.mean, 5 * std::hypot(a.se, c.se) + 5e-3 * c.mean);
}

// glTF MASK / MTL map_d: a masked texel is a hole for every ray, camera and shadow alike, on
// plain and on instanced triangles.
TEST(Coverage, MaskedTexelsAreHolesForEveryRay) {
  const test_support::TempDir dir;
  DisneyTextures textures;
  textures.alpha = HalfTexture(dir.path()).string();
  DisneyMaterial leaf;
  leaf.alpha_mode = AlphaMode::kMask;
  leaf.alpha_cutoff = 0.5f;
  RenderScene scene;
  AddTexturedQuad(scene, {-1, -1, 0}, {2, 0, 0}, {0, 2, 0}, leaf, textures);
  const std::vector<Vec3f> p = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
  const std::vector<std::array<std::uint32_t, 3>> t = {{0, 1, 2}, {0, 2, 3}};
  const std::vector<Vec2f> uv = {{0, 0}, {1, 0}, {1, 1}, {0, 0}, {1, 1}, {0, 1}};
  const int mesh = scene.AddTriangleMesh(p, {}, t, {}, {&leaf, 1}, uv, {&textures, 1});
  Transform shift;
  shift.m[1][3] = 10;  // an instance at y = 10
  scene.AddTriangleInstance(mesh, shift);
  scene.Commit();
  for (const float y : {0.0f, 10.0f}) {
    for (const float x : {-0.6f, -0.2f, 0.2f, 0.6f}) {
      const SceneRay ray{{x, y, 5}, {0, 0, -1}};
      EXPECT_EQ(scene.Intersect(ray).has_value(), x > 0) << x << " " << y;
      EXPECT_EQ(scene.Occluded(ray), x > 0) << x << " " << y;
    }
  }
}

// glTF BLEND / MTL d < 1: stochastic transparency, a ray hits with probability alpha; the same
// ray always draws the same.
TEST(Coverage, BlendLetsRaysThroughWithProbabilityOneMinusAlpha) {
  DisneyMaterial glass;
  glass.alpha_mode = AlphaMode::kBlend;
  glass.alpha = 0.3f;
  RenderScene scene;
  AddQuad(scene, {-1, -1, 0}, {2, 0, 0}, {0, 2, 0}, glass);
  scene.Commit();
  Rng rng(5);
  const int n = 20000;
  int hits = 0, occluded = 0;
  for (int i = 0; i < n; ++i) {
    const SceneRay ray{{rng.Uniform() - 0.5f, rng.Uniform() - 0.5f, 5}, {0, 0, -1}};
    const bool hit = scene.Intersect(ray).has_value();
    hits += hit;
    occluded += scene.Occluded(ray);
    ASSERT_EQ(scene.Intersect(ray).has_value(), hit);
  }
  const double sigma = std::sqrt(n * 0.3 * 0.7);
  EXPECT_NEAR(hits, 0.3 * n, 5 * sigma);
  EXPECT_NEAR(occluded, 0.3 * n, 5 * sigma);
}

// ---- the thin lens -------------------------------------------------------------------------

TEST(ThinLens, ApertureZeroIsThePinholeBitForBit) {
  RenderScene scene;
  AddQuad(scene, {-3, 0, -3}, {0, 0, 6}, {6, 0, 0}, Diffuse(0.7f));
  DisneyMaterial red;
  red.base_color = {0.8f, 0.1f, 0.1f};
  red.roughness = 0.2f;
  AddQuad(scene, {-1, 0, 0}, {2, 0, 0}, {0, 1.5f, 0}, red);
  scene.Commit();
  const Camera pinhole = FrameBounds(scene.bounds_min(), scene.bounds_max());
  Camera explicit_zero = pinhole;
  explicit_zero.aperture_radius = 0;
  explicit_zero.focus_distance = 2.5f;  // no effect without an aperture
  RenderSettings s = Small(8, 9);
  s.width = 48;
  s.max_bounces = 8;
  const Environment sky = Environment::Constant({0.6f, 0.6f, 0.6f});
  const Sun sun{{0.3f, 1, 0.5f}, {2, 2, 2}};
  const Image a = RenderImage(scene, pinhole, sky, sun, s);
  const Image b = RenderImage(scene, explicit_zero, sky, sun, s);
  EXPECT_EQ(a.rgb, b.rgb);
  Camera open = pinhole;
  open.aperture_radius = 0.2f;
  EXPECT_NE(RenderImage(scene, open, sky, sun, s).rgb, a.rgb);
}

// Centroid and per-axis variance (pixels^2) of the red channel in the columns [x0, x1).
struct Blob {
  double x = 0, y = 0, var = 0, total = 0;
};
Blob Measure(const Image& image, int x0, int x1) {
  Blob b;
  double sx = 0, sy = 0, sxx = 0, syy = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = x0; x < x1; ++x) {
      const double v = image.rgb[3 * (static_cast<std::size_t>(y) * image.width + x)];
      const double px = x + 0.5, py = y + 0.5;
      b.total += v, sx += v * px, sy += v * py, sxx += v * px * px, syy += v * py * py;
    }
  b.x = sx / b.total;
  b.y = sy / b.total;
  b.var = 0.5 * ((sxx / b.total - b.x * b.x) + (syy / b.total - b.y * b.y));
  return b;
}

TEST(ThinLens, PlaneOfFocusStaysSharpAndANearerPointBlurs) {
  // Two small emissive squares facing the camera at the origin (looking down -Z): A on the plane
  // of focus (z = -4, 0.1 wide: 3 pixels), B halfway (z = -2, 0.05 wide: also 3 pixels).
  RenderScene scene;
  DisneyMaterial lamp;
  lamp.base_color = {0, 0, 0};
  lamp.emission = {1, 1, 1};
  AddQuad(scene, {-0.55f, -0.05f, -4}, {0.1f, 0, 0}, {0, 0.1f, 0}, lamp);
  AddQuad(scene, {0.225f, -0.025f, -2}, {0.05f, 0, 0}, {0, 0.05f, 0}, lamp);
  scene.Commit();
  Camera camera;
  camera.eye = {0, 0, 0};
  camera.target = {0, 0, -4};
  camera.vertical_fov_degrees = 30;
  RenderSettings s;
  s.width = s.height = 64;
  s.spp = 1024;
  s.max_bounces = 0;
  s.seed = 10;
  const Environment black = Environment::Constant({0, 0, 0});
  const Image pinhole = RenderImage(scene, camera, black, Sun{}, s);
  const float aperture = 0.1f;
  camera.aperture_radius = aperture;  // focus_distance 0: |target - eye| = 4
  const Image lens = RenderImage(scene, camera, black, Sun{}, s);

  const Blob a0 = Measure(pinhole, 0, 32), a1 = Measure(lens, 0, 32);
  const Blob b0 = Measure(pinhole, 32, 64), b1 = Measure(lens, 32, 64);
  // B's circle of confusion on the plane of focus: radius aperture |z - focus| / z = 0.1 world
  // units, in pixels of 2 focus tan(15 deg) / 64 world units there. Blurring B's square image
  // (side s) with that uniform disk (radius R) gives, per axis, the variance s^2 / 12 + R^2 / 4,
  // plus 1 / 12 for binning a smooth image into pixels (Sheppard's correction). The pinhole
  // image, a square with hard edges, does not follow Sheppard's rule: it is not the baseline.
  const double pixel = 2 * 4 * std::tan(15 * kPiD / 180) / 64;
  const double coc = aperture * (4.0 - 2.0) / 2.0 / pixel, side = 0.05 * (4.0 / 2.0) / pixel;
  const double expected_var = side * side / 12 + coc * coc / 4 + 1.0 / 12;
  test_support::RecordFigure("focused_centroid_shift_px", std::hypot(a1.x - a0.x, a1.y - a0.y));
  test_support::RecordFigure("defocused_expected_variance", expected_var);
  test_support::RecordFigure("blur_variance", b1.var);
  // Sharp: the same footprint. (The lens sample follows the pixel jitter in each pixel's
  // random sequence, so A's two images agree up to rounding; the bounds allow for noise.)
  EXPECT_NEAR(a1.x, a0.x, 0.05);
  EXPECT_NEAR(a1.y, a0.y, 0.05);
  EXPECT_NEAR(a1.var, a0.var, 0.05 * a0.var);
  EXPECT_NEAR(a1.total, a0.total, 0.03 * a0.total);
  // Blurred by the circle of confusion, with the same centroid and flux. Over seeds 1-7 the
  // variance scattered by 0.6% and the flux by 1.6%: bounds of 3% and 8% are about 5 of those.
  EXPECT_GT(b1.var, 2 * b0.var);
  EXPECT_NEAR(b1.var, expected_var, 0.03 * expected_var);
  EXPECT_NEAR(b1.x, b0.x, 0.1);
  EXPECT_NEAR(b1.y, b0.y, 0.1);
  EXPECT_NEAR(b1.total, b0.total, 0.08 * b0.total);
}

// The alias table that picks emitters by power: chi-square of its samples against the weights,
// and a zero weight is never drawn.
TEST(EmitterSampling, AliasTableMatchesItsWeights) {
  const std::vector<double> weights = {1, 0, 3, 6, 0.5, 2, 0, 0.25};
  const AliasTable table(weights);
  ASSERT_EQ(table.size(), weights.size());
  double total = 0;
  for (double w : weights) total += w;
  std::vector<double> counts(weights.size(), 0);
  const int n = 400000;
  for (int i = 0; i < n; ++i)  // a stratified sweep of u covers every bin and its split point
    counts[table.Sample((static_cast<float>(i) + 0.5f) / n)] += 1;
  double chi2 = 0;
  int dof = -1;
  for (std::size_t i = 0; i < weights.size(); ++i) {
    if (weights[i] == 0) {
      EXPECT_EQ(counts[i], 0) << "bin " << i;
      continue;
    }
    const double expected = n * weights[i] / total;
    chi2 += (counts[i] - expected) * (counts[i] - expected) / expected;
    ++dof;
  }
  EXPECT_GT(test_support::ChiSquarePValue(chi2, dof), 0.001) << chi2;
  EXPECT_EQ(AliasTable(std::vector<double>{0, 0}).size(), 0u);
}

}  // namespace
}  // namespace svolod::runtime
