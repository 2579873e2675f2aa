// The shading-normal samplers of the paper's Section 5.3 (runtime/normal_distribution.h) against
// their own densities: a chi-square goodness-of-fit test per parameter set (the approach of
// Mitsuba's chi2 tests: histogram on the sphere, expected counts from numerically integrating the
// pdf per cell, low-expectation cells pooled), every pdf integrating to 1, the Gauss closed form
// against brute-force quadrature, and round trips through the baker's fits (normal_fit.h): what
// the sampler draws, the baker fits back to the parameters it was drawn from.
#include <gtest/gtest.h>

#include "support/figures.h"
#include "support/statistics.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "svolod/baker/normal_fit.h"
#include "svolod/runtime/normal_distribution.h"

namespace svolod::runtime {
namespace {

constexpr double kPiD = 3.14159265358979323846;

// ---- statistics ----------------------------------------------------------------------------

using test_support::GammaQ;

TEST(ChiSquareMachinery, IncompleteGammaMatchesClosedForms) {
  for (double x : {0.01, 0.5, 1.0, 3.0, 10.0, 50.0}) {
    EXPECT_NEAR(GammaQ(1, x), std::exp(-x), 1e-14 + 1e-12 * std::exp(-x)) << x;
    EXPECT_NEAR(GammaQ(0.5, x), std::erfc(std::sqrt(x)), 1e-14 + 1e-10 * std::erfc(std::sqrt(x)))
        << x;
    // Integer a: Q(k, x) = exp(-x) sum_{j<k} x^j / j!.
    double s = 0, term = 1;
    for (int j = 0; j < 7; ++j) {
      s += term;
      term *= x / (j + 1);
    }
    EXPECT_NEAR(GammaQ(7, x), std::exp(-x) * s, 1e-13 + 1e-10 * std::exp(-x) * s) << x;
  }
  // The chi-square median for large dof is close to dof (1 - 2 / (9 dof))^3.
  const double dof = 1000, median = dof * std::pow(1 - 2 / (9 * dof), 3);
  EXPECT_NEAR(GammaQ(dof / 2, median / 2), 0.5, 1e-3);
}

// Uniform floats in [0, 1) on the 2^-24 grid (std::uniform_real_distribution<float> may return 1).
struct Rng {
  std::mt19937_64 engine;
  explicit Rng(std::uint64_t seed) : engine(seed) {}
  float Uniform() { return static_cast<float>(engine() >> 40) * 0x1p-24f; }
  Vec2f Uniform2() { return {Uniform(), Uniform()}; }
  Vec3f Uniform3() { return {Uniform(), Uniform(), Uniform()}; }
};

// Histogram cells in (theta, phi) about `mean` in Frame::FromNormal(mean): rings of constant
// width up to theta_max, where the mass is, and coarser rings beyond it to pi.
struct SphereGrid {
  Frame frame;
  std::vector<double> theta_edges;
  int phi_cells = 0;

  SphereGrid(Vec3f mean, double theta_max, int fine_rings, int far_rings, int phi) {
    frame = Frame::FromNormal(mean);
    phi_cells = phi;
    theta_max = std::min(theta_max, kPiD);
    for (int i = 0; i <= fine_rings; ++i) theta_edges.push_back(theta_max * i / fine_rings);
    if (theta_max < kPiD)
      for (int i = 1; i <= far_rings; ++i)
        theta_edges.push_back(theta_max + (kPiD - theta_max) * i / far_rings);
  }
  int rings() const { return static_cast<int>(theta_edges.size()) - 1; }
  int cells() const { return rings() * phi_cells; }

  int Cell(Vec3f n) const {
    const Vec3f l = frame.ToLocal(n);
    const double x = l.x, y = l.y, z = l.z;
    const double theta = std::atan2(std::sqrt(x * x + y * y), z);  // accurate near the pole
    double phi = std::atan2(y, x);
    if (phi < 0) phi += 2 * kPiD;
    const auto it = std::upper_bound(theta_edges.begin() + 1, theta_edges.end() - 1, theta);
    const int ring = static_cast<int>(it - theta_edges.begin()) - 1;
    const int p = std::min(phi_cells - 1, static_cast<int>(phi / (2 * kPiD) * phi_cells));
    return ring * phi_cells + p;
  }

  Vec3f Direction(double theta, double phi) const {
    const double s = std::sin(theta);
    return frame.ToWorld({static_cast<float>(s * std::cos(phi)),
                          static_cast<float>(s * std::sin(phi)),
                          static_cast<float>(std::cos(theta))});
  }

  // Integral of pdf over each cell: 2 x 2 sub-cells of 5-point Gauss-Legendre in theta and phi,
  // with the solid-angle element sin(theta) dtheta dphi.
  std::vector<double> Integrate(const std::function<double(Vec3f)>& pdf) const {
    static constexpr double x5[5] = {-0.9061798459386640, -0.5384693101056831, 0.0,
                                     0.5384693101056831, 0.9061798459386640};
    static constexpr double w5[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                                     0.4786286704993665, 0.2369268850561891};
    std::vector<double> mass(static_cast<std::size_t>(cells()), 0.0);
    const double dphi = 2 * kPiD / phi_cells;
    for (int r = 0; r < rings(); ++r) {
      const double t0 = theta_edges[r], dt = theta_edges[r + 1] - t0;
      for (int p = 0; p < phi_cells; ++p) {
        double sum = 0;
        for (int st = 0; st < 2; ++st)
          for (int sp = 0; sp < 2; ++sp)
            for (int i = 0; i < 5; ++i) {
              const double theta = t0 + dt * (st + 0.5 + 0.5 * x5[i]) / 2;
              const double st_w = std::sin(theta) * w5[i];
              for (int j = 0; j < 5; ++j) {
                const double phi = dphi * (p + (sp + 0.5 + 0.5 * x5[j]) / 2);
                sum += st_w * w5[j] * pdf(Direction(theta, phi));
              }
            }
        mass[static_cast<std::size_t>(r * phi_cells + p)] = sum * (dt / 4) * (dphi / 4);
      }
    }
    return mass;
  }
};

// All chi-square tests of this file: the Sidak-corrected level keeps the chance of any false
// rejection at 1% (Sidak 1967).
constexpr int kChiSquareTests = 14;
const double kAlpha = 1 - std::pow(1 - 0.01, 1.0 / kChiSquareTests);

struct ChiSquareResult {
  double chi2 = 0, p_value = 0, total_mass = 0;
  int dof = 0;
  std::uint64_t outside_support = 0;
};

ChiSquareResult ChiSquare(const SphereGrid& grid, const std::function<Vec3f(Rng&)>& sample,
                          const std::function<double(Vec3f)>& pdf, std::uint64_t seed,
                          int samples = 1000000) {
  ChiSquareResult res;
  std::vector<double> observed(static_cast<std::size_t>(grid.cells()), 0.0);
  Rng rng(seed);
  for (int i = 0; i < samples; ++i) {
    const Vec3f n = sample(rng);
    ++observed[static_cast<std::size_t>(grid.Cell(n))];
  }
  std::vector<double> mass = grid.Integrate(pdf);
  for (double m : mass) res.total_mass += m;
  // Expected counts from the integrated pdf, renormalized: this is a test of shape; the total is
  // checked separately (PdfsIntegrateToOne).
  struct CellCount {
    double expected, observed;
  };
  std::vector<CellCount> c;
  for (std::size_t i = 0; i < mass.size(); ++i) {
    const double e = mass[i] / res.total_mass * samples;
    if (e < 1e-7 && observed[i] > 0) res.outside_support += static_cast<std::uint64_t>(observed[i]);
    c.push_back({e, observed[i]});
  }
  // Pool the cells of lowest expectation until each pool expects at least 5 (Cochran's rule);
  // a last pool short of 5 joins the previous one.
  std::sort(c.begin(), c.end(),
            [](const CellCount& a, const CellCount& b) { return a.expected < b.expected; });
  std::vector<CellCount> pooled;
  CellCount pool{0, 0};
  for (const CellCount& x : c) {
    pool.expected += x.expected;
    pool.observed += x.observed;
    if (pool.expected >= 5) {
      pooled.push_back(pool);
      pool = {0, 0};
    }
  }
  if (pool.expected > 0 || pool.observed > 0) {
    if (pooled.empty()) {
      pooled.push_back(pool);
    } else {
      pooled.back().expected += pool.expected;
      pooled.back().observed += pool.observed;
    }
  }
  for (const CellCount& x : pooled) {
    const double d = x.observed - x.expected;
    res.chi2 += d * d / x.expected;
  }
  res.dof = static_cast<int>(pooled.size()) - 1;
  res.p_value = GammaQ(res.dof / 2.0, res.chi2 / 2);
  return res;
}

void ExpectFits(const std::string& name, const ChiSquareResult& r) {
  test_support::RecordFigure(test_support::FigureKey("chi2_p", name), r.p_value);
  EXPECT_EQ(r.outside_support, 0u) << name << ": samples where the pdf integrates to ~0";
  EXPECT_GT(r.dof, 50) << name << ": too few cells to test anything";
  EXPECT_GE(r.p_value, kAlpha) << name << ": chi2 " << r.chi2 << " with " << r.dof << " dof";
  EXPECT_NEAR(r.total_mass, 1.0, 0.01) << name;
}

Vec3f Unit(float x, float y, float z) {
  return Normalize(Vec3f{x, y, z});
}

// Means off the axes, and one on each branch of Duff et al.'s frame (n.z >= 0 and < 0).
const Vec3f kMeans[] = {Unit(0.3f, -0.5f, 0.8f), Unit(-0.6f, 0.2f, -0.7f), Vec3f{0, 0, -1}};

// ---- vMF ----------------------------------------------------------------------------------

TEST(NormalSampling, VmfMatchesItsPdf) {
  const float kappas[] = {0, 1, 10, 100, 1000};
  int k = 0;
  for (float kappa : kappas) {
    const Vec3f mean = kMeans[k % 3];
    const double theta_max = kappa < 3 ? kPiD : 6 / std::sqrt(kappa);
    const SphereGrid grid(mean, theta_max, 40, 10, 48);
    const auto r = ChiSquare(
        grid, [&](Rng& rng) { return SampleVmf(mean, kappa, rng.Uniform2()); },
        [&](Vec3f n) { return VmfPdf(mean, kappa, n); }, 100 + static_cast<std::uint64_t>(k));
    ExpectFits("vMF kappa=" + std::to_string(kappa), r);
    ++k;
  }
}

TEST(NormalSampling, VmfExtremes) {
  const Vec3f mean = kMeans[0];
  Rng rng(5);
  for (int i = 0; i < 1000; ++i) {
    const Vec2f u = rng.Uniform2();
    // Huge (and infinite) kappa: exactly the mean, no NaN from exp(kappa).
    for (float kappa : {1e30f, INFINITY}) {
      const Vec3f n = SampleVmf(mean, kappa, u);
      EXPECT_NEAR(n.x, mean.x, 1e-6f);
      EXPECT_NEAR(n.y, mean.y, 1e-6f);
      EXPECT_NEAR(n.z, mean.z, 1e-6f);
    }
    // kappa = 0 and a denormal kappa: unit vectors, the uniform density.
    for (float kappa : {0.0f, 1e-40f, 1e-6f}) {
      const Vec3f n = SampleVmf(mean, kappa, u);
      EXPECT_NEAR(Length(n), 1.0f, 1e-5f);
      EXPECT_NEAR(VmfPdf(mean, kappa, n), 1 / (4 * kPiD), 1e-6);
    }
  }
  // The largest kappa a file stores: the density stays finite at and away from the mean, where a
  // naive exp(kappa cos) / sinh(kappa) overflows.
  const float k_max = baker::kMaxKappa;
  EXPECT_NEAR(VmfPdf(mean, k_max, mean), k_max / (2 * kPiD), k_max / (2 * kPiD) * 1e-6);
  const Vec3f off = SampleVmf(mean, k_max, {0.5f, 0.25f});
  EXPECT_TRUE(std::isfinite(VmfPdf(mean, k_max, off)));
  EXPECT_GT(VmfPdf(mean, k_max, off), 0.0f);
  // u = 0 and the largest uniform below 1 give the pole and a finite far point.
  EXPECT_NEAR(Dot(SampleVmf(mean, 10, {0.0f, 0.3f}), mean), 1.0f, 1e-6f);
  const Vec3f far = SampleVmf(mean, 10, {1 - 0x1p-24f, 0.3f});
  EXPECT_TRUE(std::isfinite(far.x) && std::isfinite(far.y) && std::isfinite(far.z));
  EXPECT_NEAR(Length(far), 1.0f, 1e-5f);
}

// ---- ellipse ------------------------------------------------------------------------------

struct EllipseCase {
  float alpha, sigma_major, sigma_minor;
};

TEST(NormalSampling, EllipseMatchesItsPdf) {
  const EllipseCase cases[] = {
      {0.0f, 0.2f, 0.2f},     // isotropic
      {0.0f, 0.4f, 0.04f},    // strongly anisotropic, along t
      {0.7f, 0.4f, 0.04f},    //   rotated
      {-2.0f, 0.3f, 0.015f},  //   rotated past -pi/2, thinner
      {1.2f, 1.5f, 0.5f},     // wide: much of the mass near the equator, where 1/cos^3 matters
  };
  int k = 0;
  for (const EllipseCase& e : cases) {
    const Vec3f mean = kMeans[k % 3];
    const double theta_max = std::atan(5.5 * e.sigma_major);
    const SphereGrid grid(mean, theta_max, 40, 10, 64);
    const auto r = ChiSquare(
        grid,
        [&](Rng& rng) {
          return SampleEllipse(mean, e.alpha, e.sigma_major, e.sigma_minor, rng.Uniform2());
        },
        [&](Vec3f n) { return EllipsePdf(mean, e.alpha, e.sigma_major, e.sigma_minor, n); },
        200 + static_cast<std::uint64_t>(k));
    char name[96];
    std::snprintf(name, sizeof name, "ellipse alpha=%.2f sigma=(%.3f, %.3f)", e.alpha,
                  e.sigma_major, e.sigma_minor);
    ExpectFits(name, r);
    ++k;
  }
}

TEST(NormalSampling, EllipseUsesTheFormatFrame) {
  // SPEC.md: alpha is the angle from t to the major axis in Frame::FromNormal(n_geom); with the
  // minor deviation 0 every sample lies in the plane spanned by mean and the major axis, on the
  // side Box-Muller's cosine gives it.
  for (const Vec3f mean : kMeans) {
    const Frame f = Frame::FromNormal(mean);
    for (float alpha : {0.0f, 0.5f, 2.0f, -1.0f}) {
      const Vec3f axis = f.t * std::cos(alpha) + f.b * std::sin(alpha);
      const Vec2f u{0.7f, 0.0f};  // phi = 0: g = (0.25 rho, 0), rho from the truncated Rayleigh
      const double kept = -std::expm1(-0.5 / (0.25 * 0.25));
      const auto g = static_cast<float>(0.25 * std::sqrt(-2 * std::log1p(-0.7 * kept)));
      const Vec3f expected = axis * g + mean * std::sqrt(1 - g * g);
      const Vec3f n = SampleEllipse(mean, alpha, 0.25f, 0.0f, u);
      EXPECT_NEAR(n.x, expected.x, 1e-5f);
      EXPECT_NEAR(n.y, expected.y, 1e-5f);
      EXPECT_NEAR(n.z, expected.z, 1e-5f);
    }
  }
}

TEST(NormalSampling, EllipsePdfVanishesOnTheFarHemisphere) {
  const Vec3f mean = kMeans[0];
  const Frame f = Frame::FromNormal(mean);
  EXPECT_EQ(EllipsePdf(mean, 0.3f, 2.0f, 1.0f, -mean), 0.0f);
  EXPECT_EQ(EllipsePdf(mean, 0.3f, 2.0f, 1.0f, f.t), 0.0f);  // dot = 0: the map never reaches it
  EXPECT_EQ(EllipsePdf(mean, 0.3f, 2.0f, 1.0f, Normalize(f.b - 0.01f * mean)), 0.0f);
  EXPECT_GT(EllipsePdf(mean, 0.3f, 2.0f, 1.0f, Normalize(f.b + 0.3f * mean)), 0.0f);
  // Zero deviations: samples are the mean, the density finite.
  EXPECT_NEAR(Dot(SampleEllipse(mean, 0, 0, 0, {0.9f, 0.1f}), mean), 1.0f, 1e-6f);
  EXPECT_TRUE(std::isfinite(EllipsePdf(mean, 0, 0, 0, mean)));
}

// ---- 3D Gauss -----------------------------------------------------------------------------

// A covariance from deviations along the mean's tangent frame rotated by alpha and along the
// mean itself: the shape a fit of unit normals around n_geom has (GaussCovarianceAround).
std::array<float, 6> FrameCovariance(Vec3f mean, float alpha, float s_major, float s_minor,
                                     float s_normal) {
  const Frame f = Frame::FromNormal(mean);
  const Vec3f e1 = f.t * std::cos(alpha) + f.b * std::sin(alpha);
  const Vec3f e2 = f.b * std::cos(alpha) - f.t * std::sin(alpha);
  std::array<float, 6> c{};
  const int row[6] = {0, 0, 0, 1, 1, 2}, col[6] = {0, 1, 2, 1, 2, 2};
  for (int e = 0; e < 6; ++e) {
    const int i = row[e], j = col[e];
    c[e] = s_major * s_major * e1[i] * e1[j] + s_minor * s_minor * e2[i] * e2[j] +
           s_normal * s_normal * mean[i] * mean[j];
  }
  return c;
}

struct GaussCase {
  const char* name;
  Vec3f mean;
  std::array<float, 6> cov;
  double theta_max;
};

std::vector<GaussCase> GaussCases() {
  std::vector<GaussCase> cases;
  cases.push_back({"gauss anisotropic", kMeans[0],
                   FrameCovariance(kMeans[0], 0.4f, 0.3f, 0.08f, 0.05f), std::atan(5.5 * 0.3)});
  // Off-frame, with correlations with the mean direction (xz, yz), strongly anisotropic.
  cases.push_back({"gauss general", kMeans[1], {0.05f, 0.012f, -0.01f, 0.01f, 0.004f, 0.02f}, 1.4});
  // Singular (no spread along the mean): regularized by +1e-8 on the diagonal.
  cases.push_back({"gauss tangent-plane (singular)", kMeans[2],
                   FrameCovariance(kMeans[2], -1.0f, 0.2f, 0.05f, 0.0f), std::atan(5.5 * 0.2)});
  // Wide: X often lands behind the origin, so the far hemisphere (beta < 0) carries mass.
  cases.push_back(
      {"gauss wide", kMeans[0], FrameCovariance(kMeans[0], 1.0f, 1.2f, 0.6f, 0.7f), kPiD});
  return cases;
}

TEST(NormalSampling, GaussMatchesItsPdf) {
  int k = 0;
  for (const GaussCase& g : GaussCases()) {
    const GaussCovariance cov = GaussCovariance::FromStored(g.cov.data());
    const SphereGrid grid(g.mean, g.theta_max, 40, 10, 64);
    const auto r = ChiSquare(
        grid, [&](Rng& rng) { return SampleGauss(g.mean, cov, rng.Uniform3()); },
        [&](Vec3f n) { return GaussPdf(g.mean, cov, n); }, 300 + static_cast<std::uint64_t>(k));
    ExpectFits(std::string(g.name) + " (reg " + std::to_string(cov.regularization) + ")", r);
    ++k;
  }
}

TEST(NormalSampling, GaussClosedFormMatchesRadialQuadrature) {
  // p(n) = int_0^inf t^2 N(t n; mean, Sigma) dt by composite Simpson in double, for directions
  // towards, across and away from the mean (beta > 0, ~0, < 0).
  for (const GaussCase& g : GaussCases()) {
    const GaussCovariance cov = GaussCovariance::FromStored(g.cov.data());
    const double* l = cov.l;
    // Sigma^-1 applied through L: |L^-1 x|^2.
    auto mahalanobis2 = [&](const double x[3]) {
      const double y0 = x[0] / l[0];
      const double y1 = (x[1] - l[1] * y0) / l[2];
      const double y2 = (x[2] - l[3] * y0 - l[4] * y1) / l[5];
      return y0 * y0 + y1 * y1 + y2 * y2;
    };
    const double norm = 1 / (std::pow(2 * kPiD, 1.5) * l[0] * l[2] * l[5]);
    Rng rng(17);
    for (int i = 0; i < 40; ++i) {
      Vec3f n = SampleGauss(g.mean, cov, rng.Uniform3());
      if (i % 4 == 1) n = SampleVmf(g.mean, 0, rng.Uniform2());  // anywhere on the sphere
      const double expected_pdf = GaussPdf(g.mean, cov, n);
      const int steps = 400000;
      const double t_max = 12;  // |mean| = 1 and every deviation here is below 1.5
      double sum = 0;
      for (int s = 0; s <= steps; ++s) {
        const double t = t_max * s / steps;
        const double d[3] = {t * n.x - g.mean.x, t * n.y - g.mean.y, t * n.z - g.mean.z};
        const double f = t * t * norm * std::exp(-0.5 * mahalanobis2(d));
        sum += f * (s == 0 || s == steps ? 1 : (s % 2 ? 4 : 2));
      }
      const double quadrature = sum * (t_max / steps) / 3;
      EXPECT_NEAR(expected_pdf, quadrature, 1e-5 * quadrature + 1e-12) << g.name << " " << i;
    }
  }
}

TEST(NormalSampling, GaussRegularizesBadCovariances) {
  const Vec3f mean = kMeans[0];
  // Not positive semi-definite (eigenvalues 3, -1, 0.5): the eigenvalue -1 is clamped to 1e-8.
  const float indefinite[6] = {1, 2, 0, 1, 0, 0.5f};
  const GaussCovariance c = GaussCovariance::FromStored(indefinite);
  EXPECT_EQ(c.regularization, 2);
  const double* l = c.l;
  const double llt[6] = {l[0] * l[0],
                         l[0] * l[1],
                         l[0] * l[3],
                         l[1] * l[1] + l[2] * l[2],
                         l[1] * l[3] + l[2] * l[4],
                         l[3] * l[3] + l[4] * l[4] + l[5] * l[5]};
  const double expected[6] = {1.5, 1.5, 0, 1.5, 0, 0.5};
  for (int e = 0; e < 6; ++e) EXPECT_NEAR(llt[e], expected[e], 1e-7) << e;
  // Zero and non-finite covariances: samples at the mean, finite densities.
  const float zero[6] = {0, 0, 0, 0, 0, 0};
  const float nan[6] = {NAN, 0, 0, INFINITY, 0, 1};
  EXPECT_EQ(GaussCovariance::FromStored(zero).regularization, 1);
  Rng rng(3);
  for (int i = 0; i < 100; ++i) {
    const Vec3f u = rng.Uniform3();
    EXPECT_NEAR(Dot(SampleGauss(mean, zero, u), mean), 1.0f, 1e-5f);
    const Vec3f n = SampleGauss(mean, nan, u);
    EXPECT_NEAR(Length(n), 1.0f, 1e-5f);
    EXPECT_TRUE(std::isfinite(GaussPdf(mean, nan, n)));
    EXPECT_TRUE(std::isfinite(GaussPdf(mean, indefinite, SampleGauss(mean, indefinite, u))));
  }
  // Uniforms 0 and just below 1 stay finite.
  const Vec3f edge = SampleGauss(mean, indefinite, {0.0f, 1 - 0x1p-24f, 0.5f});
  EXPECT_NEAR(Length(edge), 1.0f, 1e-5f);
}

TEST(NormalSampling, NormalQuantileInvertsTheCdf) {
  for (double p :
       {1e-300, 1e-12, 1e-5, 0.01, 0.02425, 0.1, 0.3, 0.5, 0.77, 0.97575, 0.999, 1 - 1e-9}) {
    const double x = NormalQuantile(p);
    const double back = 0.5 * std::erfc(-x / std::sqrt(2.0));
    EXPECT_NEAR(back, p, 1e-13 * std::min(p, 1 - p) + 1e-16) << p;
  }
  EXPECT_EQ(NormalQuantile(0.5), 0.0);
}

// ---- power ---------------------------------------------------------------------------------

TEST(NormalSampling, ChiSquareRejectsSlightlyWrongPdfs) {
  // Negative controls: each mutation below is a plausible bug of a few %, and the test above
  // must reject it by far (p < 1e-6), or its passing would mean little.
  const Vec3f mean = kMeans[0];
  {
    const SphereGrid grid(mean, 6 / std::sqrt(10.0), 40, 10, 48);
    const auto r = ChiSquare(
        grid, [&](Rng& rng) { return SampleVmf(mean, 10, rng.Uniform2()); },
        [&](Vec3f n) { return VmfPdf(mean, 10.4f, n); }, 900);
    EXPECT_LT(r.p_value, 1e-6) << "vMF kappa 10 vs pdf of 10.4";
  }
  {
    const SphereGrid grid(mean, std::atan(5.5 * 0.4), 40, 10, 64);
    auto sample = [&](Rng& rng) { return SampleEllipse(mean, 0.7f, 0.4f, 0.04f, rng.Uniform2()); };
    // The density of the tangent-plane Gaussian without the orthographic Jacobian cos(theta).
    const auto no_jacobian = ChiSquare(
        grid, sample,
        [&](Vec3f n) { return EllipsePdf(mean, 0.7f, 0.4f, 0.04f, n) / Dot(n, mean); }, 901);
    EXPECT_LT(no_jacobian.p_value, 1e-6) << "ellipse without the Jacobian";
    const auto turned = ChiSquare(
        grid, sample, [&](Vec3f n) { return EllipsePdf(mean, 0.73f, 0.4f, 0.04f, n); }, 902);
    EXPECT_LT(turned.p_value, 1e-6) << "ellipse alpha off by 0.03";
  }
  {
    const GaussCase g = GaussCases()[0];
    std::array<float, 6> wider = g.cov;
    for (float& c : wider) c *= 1.04f;
    const SphereGrid grid(g.mean, g.theta_max, 40, 10, 64);
    const auto r = ChiSquare(
        grid, [&](Rng& rng) { return SampleGauss(g.mean, g.cov.data(), rng.Uniform3()); },
        [&](Vec3f n) { return GaussPdf(g.mean, wider.data(), n); }, 903);
    EXPECT_LT(r.p_value, 1e-6) << "Gauss vs a covariance 4% wider";
  }
}

// ---- normalization --------------------------------------------------------------------------

TEST(NormalSampling, PdfsIntegrateToOne) {
  auto total = [](Vec3f mean, double theta_max, const std::function<double(Vec3f)>& pdf) {
    const SphereGrid grid(mean, theta_max, 60, 20, 96);
    double sum = 0;
    for (double m : grid.Integrate(pdf)) sum += m;
    return sum;
  };
  for (float kappa : {0.0f, 0.5f, 1.0f, 10.0f, 100.0f, 1000.0f, 20000.0f}) {
    const Vec3f mean = kMeans[1];
    const double theta_max = kappa < 3 ? kPiD : 7 / std::sqrt(kappa);
    EXPECT_NEAR(total(mean, theta_max, [&](Vec3f n) { return VmfPdf(mean, kappa, n); }), 1, 0.01)
        << "vMF " << kappa;
  }
  const EllipseCase ellipses[] = {{0, 0.2f, 0.2f},
                                  {0.7f, 0.4f, 0.04f},
                                  {-2, 0.05f, 0.01f},
                                  {1.2f, 1.5f, 0.5f},
                                  {0.3f, 4.0f, 3.0f}};
  for (const EllipseCase& e : ellipses) {
    const Vec3f mean = kMeans[0];
    const double theta_max = std::atan(6 * e.sigma_major);
    EXPECT_NEAR(
        total(mean, theta_max,
              [&](Vec3f n) { return EllipsePdf(mean, e.alpha, e.sigma_major, e.sigma_minor, n); }),
        1, 0.01)
        << "ellipse " << e.alpha << " " << e.sigma_major << " " << e.sigma_minor;
  }
  for (const GaussCase& g : GaussCases()) {
    const GaussCovariance cov = GaussCovariance::FromStored(g.cov.data());
    EXPECT_NEAR(total(g.mean, g.theta_max, [&](Vec3f n) { return GaussPdf(g.mean, cov, n); }), 1,
                0.01)
        << g.name;
  }
}

// ---- round trips through the baker's fits ----------------------------------------------------

Vec3f ToBaker(Vec3f v) {
  return {v.x, v.y, v.z};
}

TEST(NormalSampling, VmfRoundTripsThroughTheBakerFit) {
  const int count = 400000;
  int k = 0;
  for (float kappa : {2.0f, 10.0f, 100.0f, 1000.0f}) {
    const Vec3f mean = kMeans[k % 3];
    Rng rng(400 + static_cast<std::uint64_t>(k++));
    std::vector<Vec3f> normals;
    baker::NormalMoments moments;
    for (int i = 0; i < count; ++i) {
      normals.push_back(ToBaker(SampleVmf(mean, kappa, rng.Uniform2())));
      moments.Add(normals.back());
    }
    const baker::VmfFit fit = baker::FitVmf(normals);
    const float around = baker::VmfKappaAround(moments, ToBaker(mean));
    test_support::RecordFigure(test_support::FigureKey("vmf_kappa", kappa, "fit"), fit.kappa);
    test_support::RecordFigure(test_support::FigureKey("vmf_kappa", kappa, "around"), around);
    EXPECT_NEAR(fit.kappa, kappa, 0.02f * kappa) << kappa;
    EXPECT_NEAR(around, kappa, 0.02f * kappa) << kappa;
    const Vec3f fitted{fit.mean_direction[0], fit.mean_direction[1], fit.mean_direction[2]};
    // The mean direction's error is ~ 1 / sqrt(kappa count) radians.
    EXPECT_GT(Dot(fitted, mean), std::cos(5 / std::sqrt(kappa * count))) << kappa;
  }
}

// alpha and alpha + pi describe the same ellipse.
double AxisAngleDifference(double a, double b) {
  double d = std::fmod(a - b, kPiD);
  if (d > kPiD / 2) d -= kPiD;
  if (d < -kPiD / 2) d += kPiD;
  return std::abs(d);
}

TEST(NormalSampling, EllipseRoundTripsThroughTheBakerFit) {
  // The sampler's (u, v) is the normal's tangential part (orthographic), which the baker's PCA
  // fits: the deviations come back as drawn, less only what the truncation to the unit disk cuts
  // off, also for the wide distributions (sigma 0.3 came back 10% low when the sampler placed
  // (u, v) on the tangent plane at distance 1).
  const EllipseCase cases[] = {
      {0.0f, 0.08f, 0.08f}, {0.6f, 0.1f, 0.03f}, {-2.5f, 0.12f, 0.02f}, {1.4f, 0.05f, 0.005f}};
  const int count = 400000;
  int k = 0;
  for (const EllipseCase& e : cases) {
    const Vec3f mean = kMeans[k % 3];
    Rng rng(500 + static_cast<std::uint64_t>(k++));
    baker::NormalMoments m;
    for (int i = 0; i < count; ++i)
      m.Add(ToBaker(SampleEllipse(mean, e.alpha, e.sigma_major, e.sigma_minor, rng.Uniform2())));
    const baker::EllipseFit fit = baker::FitEllipse(m, ToBaker(mean));
    const std::string ellipse =
        test_support::FigureKey("ellipse", e.alpha, e.sigma_major, e.sigma_minor);
    test_support::RecordFigure(ellipse + "_alpha", fit.alpha);
    test_support::RecordFigure(ellipse + "_sigma_major", fit.sigma_major);
    test_support::RecordFigure(ellipse + "_sigma_minor", fit.sigma_minor);
    EXPECT_NEAR(fit.sigma_major, e.sigma_major, 0.01f * e.sigma_major);
    EXPECT_NEAR(fit.sigma_minor, e.sigma_minor, 0.01f * e.sigma_minor);
    if (e.sigma_major > 1.2f * e.sigma_minor) {
      EXPECT_LT(AxisAngleDifference(fit.alpha, e.alpha), 0.02) << e.alpha;
    }
  }
  // Wide: within 2% too.
  Rng rng(599);
  baker::NormalMoments m;
  const Vec3f mean = kMeans[0];
  for (int i = 0; i < count; ++i)
    m.Add(ToBaker(SampleEllipse(mean, 0.3f, 0.3f, 0.1f, rng.Uniform2())));
  const baker::EllipseFit wide = baker::FitEllipse(m, ToBaker(mean));
  test_support::RecordFigure("wide_ellipse_alpha", wide.alpha);
  test_support::RecordFigure("wide_ellipse_sigma_major", wide.sigma_major);
  test_support::RecordFigure("wide_ellipse_sigma_minor", wide.sigma_minor);
  EXPECT_NEAR(wide.sigma_major, 0.3f, 0.02f * 0.3f);
  EXPECT_NEAR(wide.sigma_minor, 0.1f, 0.02f * 0.1f);
  EXPECT_LT(AxisAngleDifference(wide.alpha, 0.3f), 0.02);
}

TEST(NormalSampling, GaussRoundTripsThroughTheBakerFit) {
  // A fit of unit normals about n_geom: tangential spread, and along n_geom only the second-order
  // cos(theta) - 1 ~ -theta^2 / 2. Sampling normalizes X, which discards any stored spread along
  // the mean, so the round trip is exact to first order only for this tangent-plane shape (the
  // shape GaussCovarianceAround produces); the tangential block comes back ~sigma^2 low, as for
  // the ellipse.
  struct Case {
    Vec3f mean;
    float alpha, s_major, s_minor;
  };
  const Case cases[] = {{kMeans[0], 0.4f, 0.1f, 0.04f},
                        {kMeans[1], -1.3f, 0.06f, 0.06f},
                        {kMeans[2], 2.0f, 0.1f, 0.01f}};
  const int count = 400000;
  int k = 0;
  for (const Case& c : cases) {
    const std::array<float, 6> cov = FrameCovariance(c.mean, c.alpha, c.s_major, c.s_minor, 0);
    Rng rng(600 + static_cast<std::uint64_t>(k++));
    baker::NormalMoments m;
    for (int i = 0; i < count; ++i) m.Add(ToBaker(SampleGauss(c.mean, cov.data(), rng.Uniform3())));
    const std::array<float, 6> fit = baker::GaussCovarianceAround(m, ToBaker(c.mean));
    double diff = 0, ref = 0;
    for (int e = 0; e < 6; ++e) {
      const double w = (e == 0 || e == 3 || e == 5) ? 1 : 2;  // off-diagonals count twice
      diff += w * (fit[e] - cov[e]) * (fit[e] - cov[e]);
      ref += w * cov[e] * cov[e];
    }
    const double rel = std::sqrt(diff / ref);
    test_support::RecordFigure(
        test_support::FigureKey("gauss_sigma", c.s_major, c.s_minor, "relative_frobenius_error"),
        rel);
    EXPECT_LT(rel, 0.04);
    // The fitted deviations along the frame's rotated axes, each within a few %.
    const Frame f = Frame::FromNormal(c.mean);
    const Vec3f e1 = f.t * std::cos(c.alpha) + f.b * std::sin(c.alpha);
    const Vec3f e2 = f.b * std::cos(c.alpha) - f.t * std::sin(c.alpha);
    auto quad = [&](Vec3f v) {
      const float s[3][3] = {
          {fit[0], fit[1], fit[2]}, {fit[1], fit[3], fit[4]}, {fit[2], fit[4], fit[5]}};
      double q = 0;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) q += v[i] * s[i][j] * v[j];
      return std::sqrt(q);
    };
    EXPECT_NEAR(quad(e1), c.s_major, 0.03 * c.s_major);
    EXPECT_NEAR(quad(e2), c.s_minor, 0.03 * c.s_minor);
  }
}

}  // namespace
}  // namespace svolod::runtime
