// Filtering into the octree (Sections 5.1-5.3, 6): the distribution fits recover known
// parameters, contour planes bound every sample, inner levels aggregate their children, the BRDF
// table clusters to fit its 16-bit index, and the result does not depend on the thread count.
#include <gtest/gtest.h>
#include <oneapi/tbb/global_control.h>

#include <cmath>
#include <random>

#include "svolod/baker/build_svo.h"
#include "svolod/baker/normal_fit.h"
#include "svolod/format/codecs.h"
#include "svolod/format/frame.h"
#include "svolod/format/morton.h"
#include "svolod/format/reader.h"

namespace svolod::baker {
namespace {

Vec3f Normalized(double x, double y, double z) {
  const double l = std::sqrt(x * x + y * y + z * z);
  return {static_cast<float>(x / l), static_cast<float>(y / l), static_cast<float>(z / l)};
}

TEST(EllipseFit, RecoversExtentsAndAngle) {
  std::mt19937 rng(31);
  const Vec3f mu = Normalized(0.3, -0.2, 0.9);
  Vec3f t, b;
  format::TangentFrame({mu[0], mu[1], mu[2]}, &t, &b);
  for (const double alpha : {0.0, 0.4, -1.1}) {
    const double s_major = 0.06, s_minor = 0.02;
    std::normal_distribution<double> g;
    NormalMoments m;
    for (int i = 0; i < 200000; ++i) {
      const double u = s_major * g(rng), v = s_minor * g(rng);
      const double du = u * std::cos(alpha) - v * std::sin(alpha);
      const double dv = u * std::sin(alpha) + v * std::cos(alpha);
      m.Add(Normalized(mu[0] + du * t.x + dv * b.x, mu[1] + du * t.y + dv * b.y,
                       mu[2] + du * t.z + dv * b.z));
    }
    const EllipseFit fit = FitEllipse(m, mu);
    EXPECT_NEAR(fit.sigma_major, s_major, 0.03 * s_major) << alpha;
    EXPECT_NEAR(fit.sigma_minor, s_minor, 0.03 * s_minor) << alpha;
    EXPECT_NEAR(fit.alpha, alpha, 2.0 * M_PI / 180) << alpha;
  }
}

TEST(EllipseFit, VmfCannotSeeAnisotropyButEllipseAndGaussDo) {
  // The paper's Figure 4: normals spread along one tangent only.
  const Vec3f mu = {0, 0, 1};
  NormalMoments m;
  for (int i = -50; i <= 50; ++i) m.Add(Normalized(0.004 * i, 0, 1));
  const EllipseFit e = FitEllipse(m, mu);
  EXPECT_GT(e.sigma_major, 20 * e.sigma_minor);
  const auto cov = GaussCovarianceAround(m, mu);
  EXPECT_GT(cov[0], 100 * cov[3]);  // xx >> yy
  EXPECT_GT(VmfKappaAround(m, mu), 0.0f);
}

// Samples on the plane z = 0.3 + 0.1 x over [0,1]^2 with jittered normals.
std::vector<SurfaceSample> PlaneSamples(int per_axis, std::uint64_t seed) {
  std::mt19937 rng(static_cast<std::uint32_t>(seed));
  std::uniform_real_distribution<float> u(0, 1);
  std::vector<SurfaceSample> out;
  const Vec3f n = Normalized(-0.1, 0, 1);
  for (int i = 0; i < per_axis; ++i)
    for (int j = 0; j < per_axis; ++j) {
      SurfaceSample s{};
      const float scale = 1.0f / static_cast<float>(per_axis);
      const float x = (static_cast<float>(i) + u(rng)) * scale;
      const float y = (static_cast<float>(j) + u(rng)) * scale;
      s.p = {x, y, 0.3f + 0.1f * x};
      s.n_geom = n;
      s.n_shade = Normalized(n[0] + 0.05 * (u(rng) - 0.5), n[1] + 0.05 * (u(rng) - 0.5), n[2]);
      s.material = (i + j) % 2;
      out.push_back(s);
    }
  return out;
}

std::vector<Material> TwoMaterials() {
  std::vector<Material> m(2);
  m[0].params.base_color[0] = 1;
  m[1].params.base_color[0] = 0;
  m[1].params.roughness = 0.1f;
  return m;
}

SvoBuildOptions PlaneOptions(format::Distribution d) {
  SvoBuildOptions o;
  o.depth = 4;
  o.root_min = {0, 0, 0};
  o.root_size = 1;
  o.bbox_max = {1, 1, 0.4f};
  o.distribution = d;
  o.sample_spacing = 1.0f / 64;
  return o;
}

TEST(BuildSvo, ContourPlanesBoundEverySample) {
  const auto samples = PlaneSamples(64, 1);
  for (format::Distribution d :
       {format::Distribution::kVmf, format::Distribution::kEllipse, format::Distribution::kGauss}) {
    const BuiltSvo svo = BuildSvo(samples, TwoMaterials(), nullptr, PlaneOptions(d));
    const auto bytes = format::SerializeSvo(svo.contents("{}"));
    const format::SvoFile file = format::SvoFile::FromBytes(bytes, "plane.svo");
    ASSERT_NO_THROW(file.Verify());
    const std::uint64_t n = svo.inner_geometry.size();
    EXPECT_EQ(file.header().voxel_count, svo.geometry.size());
    // Every sample, found through the file's own links, lies inside its voxel's slab, and in the
    // slab of every ancestor.
    const double voxel = 1.0 / 16;
    for (const SurfaceSample& s : samples) {
      std::uint32_t c[3];
      for (int a = 0; a < 3; ++a) c[a] = static_cast<std::uint32_t>(std::floor(s.p[a] / voxel));
      std::uint64_t node = 0;
      for (std::uint32_t level = 0; level <= 4; ++level) {
        const double size = 1.0 / (1u << level);
        const unsigned shift = 4 - level;
        const format::GeometryRecord g = *file.Geometry(node);
        const Vec3f nn = format::DecodeOctahedral(g.normal);
        const float r = format::VoxelHalfDiagonal(static_cast<float>(size));
        const double centre[3] = {((c[0] >> shift) + 0.5) * size, ((c[1] >> shift) + 0.5) * size,
                                  ((c[2] >> shift) + 0.5) * size};
        const double dist =
            nn.x * (s.p[0] - centre[0]) + nn.y * (s.p[1] - centre[1]) + nn.z * (s.p[2] - centre[2]);
        ASSERT_GE(dist, format::DecodePlane(g.plane_near, r) - 1e-6) << level;
        ASSERT_LE(dist, format::DecodePlane(g.plane_far, r) + 1e-6) << level;
        if (level == 4) break;
        const auto children = file.Children(node, level);
        ASSERT_TRUE(children.has_value());
        const unsigned octant = ((c[0] >> (shift - 1)) & 1) | ((c[1] >> (shift - 1)) & 1) << 1 |
                                ((c[2] >> (shift - 1)) & 1) << 2;
        ASSERT_TRUE(children->mask & (1u << octant));
        node = children->first + static_cast<unsigned>(std::popcount(static_cast<std::uint8_t>(
                                     children->mask & ((1u << octant) - 1))));
      }
      EXPECT_GE(node, n);
    }
    // A plane's slabs are thin: far thinner than the voxel diagonal.
    for (const auto& g : svo.geometry)
      EXPECT_LT(g.plane_far - g.plane_near, format::kPlaneCodeMax / 4);
  }
}

TEST(BuildSvo, MaterialsAverageAndInnerLevelsAggregate) {
  const BuiltSvo svo = BuildSvo(PlaneSamples(64, 2), TwoMaterials(), nullptr,
                                PlaneOptions(format::Distribution::kVmf));
  // The root holds both materials in equal measure: red 0.5, roughness (0.5 + 0.1) / 2.
  const format::DisneyParams& root = svo.brdf[svo.inner_geometry[0].brdf_index];
  EXPECT_NEAR(root.base_color[0], 0.5f, 0.01f);
  EXPECT_NEAR(root.roughness, 0.3f, 0.01f);
  EXPECT_EQ(svo.clustering.bits, 0);  // no clustering needed
  // Voxel normals follow the plane: n = (-0.1, 0, 1) normalized.
  // Within the stored normal's precision.
  const auto tolerance =
      static_cast<float>(std::sin(format::kOctahedralMaxErrorDegrees * M_PI / 180.0));
  for (const auto& g : svo.geometry) {
    const Vec3f n = format::DecodeOctahedral(g.normal);
    EXPECT_NEAR(n.x, -0.0995f, tolerance);
    EXPECT_NEAR(n.z, 0.995f, tolerance);
  }
  // Shading normals jitter by ~0.05: a finite, positive concentration.
  for (const auto& p : svo.normals) {
    EXPECT_GT(p[0], 100.0f);
    EXPECT_LT(p[0], 65504.0f);
  }
}

// A node of a diffuse wall and a dark mirror (a recessed window's frame) reflects what their
// mixture does: the mean of their diffuse albedos base_color (1 - metallic) and of their F0s
// lerp(0.08 specular, base_color, metallic). Averaging base_color and metallic themselves gives
// a diffuse albedo of 0.19 and an F0 of 0.21 here.
TEST(BuildSvo, MetalAndDielectricAverageTheirAlbedoAndF0) {
  std::vector<Material> m(2);
  m[0].params.base_color = {0.72f, 0.64f, 0.50f};
  m[0].params.roughness = 0.75f;
  m[1].params.base_color = {0.04f, 0.05f, 0.06f};
  m[1].params.metallic = 1;
  m[1].params.roughness = 0.06f;
  const BuiltSvo svo =
      BuildSvo(PlaneSamples(64, 2), m, nullptr, PlaneOptions(format::Distribution::kVmf));
  // A node whose samples are the fraction w of wall: roughness (plain mean) tells w, and the
  // diffuse albedo and F0 must be those of that mixture. One metallic cannot match three channels
  // of F0 as it matches three of diffuse albedo: the F0's luminance is matched, each channel
  // within 0.012 (the two F0s differ by up to 0.02 in a channel).
  const auto expect_mixture = [&](const format::DisneyParams& p) {
    const float w = (p.roughness - 0.06f) / (0.75f - 0.06f);
    EXPECT_GT(w, -0.01f);
    EXPECT_LT(w, 1.01f);
    const float weights[3] = {0.2126f, 0.7152f, 0.0722f};
    float f0_luminance = 0, mean_luminance = 0;
    for (std::size_t c = 0; c < 3; ++c) {
      const float diffuse = p.base_color[c] * (1 - p.metallic);
      const float f0 = 0.08f * p.specular * (1 - p.metallic) + p.base_color[c] * p.metallic;
      const float mean_f0 = w * 0.04f + (1 - w) * m[1].params.base_color[c];
      EXPECT_NEAR(diffuse, w * m[0].params.base_color[c], 0.01f) << c;
      EXPECT_NEAR(f0, mean_f0, 0.012f) << c;
      f0_luminance += weights[c] * f0;
      mean_luminance += weights[c] * mean_f0;
    }
    EXPECT_NEAR(f0_luminance, mean_luminance, 0.002f);
  };
  const format::DisneyParams& root = svo.brdf[svo.inner_geometry[0].brdf_index];
  EXPECT_NEAR(root.roughness, 0.5f * (0.75f + 0.06f), 0.01f);  // half of each
  expect_mixture(root);
  for (const auto& g : svo.geometry) expect_mixture(svo.brdf[g.brdf_index]);
}

// A node of one material keeps it, where its albedo and F0 also fit another (base_color,
// metallic): a dark metal (albedo 0, F0 below the dielectric's 0.04) and a dark dielectric
// (albedo below 0.04) are each the root of the solve their samples' mean metallic is nearest.
TEST(BuildSvo, OneMaterialKeepsItsBaseColourAndMetallic) {
  for (const float metallic : {1.0f, 0.0f}) {
    std::vector<Material> m(2);
    for (Material& x : m) {
      x.params.base_color = {0.02f, 0.025f, 0.03f};
      x.params.metallic = metallic;
    }
    const BuiltSvo svo =
        BuildSvo(PlaneSamples(32, 3), m, nullptr, PlaneOptions(format::Distribution::kVmf));
    for (const auto& g : svo.geometry) {
      const format::DisneyParams& p = svo.brdf[g.brdf_index];
      EXPECT_NEAR(p.metallic, metallic, 0.01f);
      for (std::size_t c = 0; c < 3; ++c)
        EXPECT_NEAR(p.base_color[c], m[0].params.base_color[c], 0.002f) << metallic;
    }
  }
}

TEST(BuildSvo, NoContoursSpanTheVoxel) {
  SvoBuildOptions o = PlaneOptions(format::Distribution::kVmf);
  o.contours = false;
  const BuiltSvo svo = BuildSvo(PlaneSamples(16, 3), TwoMaterials(), nullptr, o);
  for (const auto& g : svo.geometry) {
    EXPECT_EQ(g.plane_near, 0);
    EXPECT_EQ(g.plane_far, format::kPlaneCodeMax);
  }
}

TEST(BuildSvo, SameResultOnOneAndTwoThreads) {
  const auto samples = PlaneSamples(128, 4);
  std::vector<std::byte> one, two;
  {
    oneapi::tbb::global_control c(oneapi::tbb::global_control::max_allowed_parallelism, 1);
    one = format::SerializeSvo(
        BuildSvo(samples, TwoMaterials(), nullptr, PlaneOptions(format::Distribution::kGauss))
            .contents("{}"));
  }
  {
    oneapi::tbb::global_control c(oneapi::tbb::global_control::max_allowed_parallelism, 2);
    two = format::SerializeSvo(
        BuildSvo(samples, TwoMaterials(), nullptr, PlaneOptions(format::Distribution::kGauss))
            .contents("{}"));
  }
  EXPECT_EQ(one, two);
}

// The packed 64-bit sort keys and the wide ones give the same file, with contour planes (whose
// support keys skip the levels where they repeat a node's own samples) and with one plane (the
// samples' mean). 160,000 samples put the nodes near the root past the size whose slabs are
// reduced in parallel chunks, and one thread gives what two do.
TEST(BuildSvo, PackedAndWideKeysAndThreadCountsGiveOneFile) {
  const auto samples = PlaneSamples(400, 5);
  for (const bool single_plane : {false, true}) {
    SvoBuildOptions o = PlaneOptions(format::Distribution::kVmf);
    o.depth = 6;
    o.sample_spacing = 1.0f / 400;
    o.single_plane = single_plane;
    auto bytes = [&](bool wide, int threads) {
      oneapi::tbb::global_control c(oneapi::tbb::global_control::max_allowed_parallelism,
                                    static_cast<std::size_t>(threads));
      SvoBuildOptions with = o;
      with.wide_keys = wide;
      return format::SerializeSvo(BuildSvo(samples, TwoMaterials(), nullptr, with).contents("{}"));
    };
    const std::vector<std::byte> packed = bytes(false, 2);
    EXPECT_EQ(packed, bytes(true, 2)) << single_plane;
    EXPECT_EQ(packed, bytes(false, 1)) << single_plane;
  }
}

TEST(ClusterBrdf, FitsTheIndexAndReportsItsError) {
  // 200,000 distinct colours: more than the 65,536 entries a 16-bit index addresses.
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0, 1);
  std::vector<format::DisneyParams> sets(200000);
  for (auto& s : sets) {
    s.base_color[0] = u(rng), s.base_color[1] = u(rng), s.base_color[2] = u(rng);
    s.roughness = u(rng);
  }
  std::vector<EncodedBrdf> encoded;
  for (const auto& s : sets) encoded.push_back(EncodeBrdfSet(s));
  std::vector<format::DisneyParams> table;
  BrdfClusterReport report;
  const auto index = ClusterBrdfSets(encoded, 65536, &table, &report);
  EXPECT_LE(table.size(), 65536u);
  EXPECT_GT(report.distinct_sets, 65536u);
  EXPECT_GT(report.bits, 0);
  ASSERT_EQ(index.size(), sets.size());
  double worst = 0;
  for (std::size_t i = 0; i < sets.size(); ++i)
    worst =
        std::max(worst, double(std::abs(sets[i].base_color[1] - table[index[i]].base_color[1])));
  // A grid of `bits` bits puts every member within one cell of its entry, give or take the
  // file's half precision (2^-12 at most, for values below 1).
  EXPECT_LE(worst, 1.0 / ((1 << report.bits) - 1) + 0x1p-12);
  EXPECT_NEAR(report.max_error, worst, 0.5);
  EXPECT_GT(report.rms_error, 0);
  EXPECT_LT(report.rms_error, report.max_error);
  // Few distinct sets: no clustering, and the error is only the file's quantization.
  const std::vector<EncodedBrdf> few(1000, encoded[0]);
  const auto same = ClusterBrdfSets(few, 65536, &table, &report);
  EXPECT_EQ(table.size(), 1u);
  EXPECT_EQ(report.bits, 0);
  EXPECT_LT(report.max_error, 1e-3);
}

}  // namespace
}  // namespace svolod::baker
