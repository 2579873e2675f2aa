// Statistical tests of the Disney BRDF and its sampler (svolod/runtime/disney_brdf.h):
//  - chi-square goodness of fit of SampleDisney's distribution against DisneyPdf, after
//    pbrt-v3's tests/bsdfs.cpp and Mitsuba's chi2 test: wi binned in (cos theta, phi), the
//    expected count of each cell from an adaptive Gauss-Kronrod quadrature of the pdf, cells with
//    an expected count below 5 pooled, one extra cell for the samples SampleDisney rejects
//    (expected n (1 - integral of the pdf)), p-value from the regularized incomplete gamma
//    function, rejection at 1% with a Sidak correction for the number of tests;
//  - the pdf's integral over the hemisphere (<= 1, = 1 without horizon loss);
//  - the white furnace (directional albedo of base_color = 1);
//  - reciprocity, known answers, and the consistency of the sample records.
// Every random number comes from a seeded generator: the results are deterministic.
#include "support/figures.h"
#include "svolod/runtime/disney_brdf.h"

#include <gtest/gtest.h>

#include "support/statistics.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace svolod::runtime {
namespace {

constexpr double kPiD = 3.14159265358979323846;

// Line-buffered stdout, so that the measured values show up as the tests run.
const int kLineBuffered = std::setvbuf(stdout, nullptr, _IOLBF, 0);

// PCG32 (O'Neill 2014), XSH-RR output.
class Pcg32 {
 public:
  explicit Pcg32(uint64_t seed, uint64_t stream = 1) : inc_((stream << 1u) | 1u) {
    Next();
    state_ += seed;
    Next();
  }
  uint32_t Next() {
    const uint64_t old = state_;
    state_ = old * 6364136223846793005ull + inc_;
    const auto xorshifted = static_cast<uint32_t>(((old >> 18u) ^ old) >> 27u);
    const auto rot = static_cast<uint32_t>(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
  }
  // Uniform in [0, 1) with 24 random bits: every value is exactly representable.
  float Uniform() { return static_cast<float>(Next() >> 8) * 0x1p-24f; }

 private:
  uint64_t state_ = 0;
  uint64_t inc_;
};

Vec3f Direction(double cos_theta, double phi) {
  const double sin_theta = std::sqrt(std::max(0.0, 1.0 - cos_theta * cos_theta));
  return {static_cast<float>(sin_theta * std::cos(phi)),
          static_cast<float>(sin_theta * std::sin(phi)), static_cast<float>(cos_theta)};
}

Vec3f DirectionDeg(double theta_deg, double phi) {
  return Direction(std::cos(theta_deg * kPiD / 180.0), phi);
}

using test_support::GammaQ;

double Chi2PValue(double statistic, int dof) {
  return test_support::ChiSquarePValue(statistic, dof);
}

TEST(DisneyBrdfStatistics, IncompleteGammaMatchesKnownQuantiles) {
  EXPECT_NEAR(Chi2PValue(3.841459, 1), 0.05, 1e-6);
  EXPECT_NEAR(Chi2PValue(23.209251, 10), 0.01, 1e-7);
  EXPECT_NEAR(Chi2PValue(5.0, 2), std::exp(-2.5), 1e-12);  // dof 2: exp(-x/2)
  EXPECT_NEAR(Chi2PValue(249.4451, 200), 0.01, 1e-5);
  EXPECT_NEAR(Chi2PValue(100.0, 100), 0.48119, 1e-4);
}

// ---------------------------------------------------------------------------------------------
// Adaptive Gauss-Kronrod (7, 15) quadrature (QUADPACK's qk15 nodes and weights).

constexpr std::array<double, 8> kXgk = {
    0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
    0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
    0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
    0.207784955007898467600689403773245, 0.000000000000000000000000000000000};
constexpr std::array<double, 8> kWgk = {
    0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
    0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
    0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
    0.204432940075298892414161999234649, 0.209482141084727828012999174891714};
constexpr std::array<double, 4> kWg = {
    0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
    0.381830050505118944950369775488975, 0.417959183673469387755102040816327};

using Integrand = std::function<double(double)>;

// Stops where |K15 - G7| <= max(abs_tol, rel_tol |K15|) or at depth 0. The pdf sees float
// directions: near a lobe 0.001 rad wide (GTR1 with clearcoat_gloss = 1) their rounding alone
// changes it by ~1e-4 relative, and an inner integral handed to an outer one carries its own
// rel_tol as noise. Tolerances below that noise make the quadrature subdivide to its depth
// limit chasing it.
double AdaptiveGk(const Integrand& f, double a, double b, double abs_tol, double rel_tol,
                  int depth) {
  const double c = 0.5 * (a + b), hw = 0.5 * (b - a);
  const double fc = f(c);
  double kronrod = fc * kWgk[7], gauss = fc * kWg[3];
  for (int j = 0; j < 7; ++j) {
    const double fx = f(c - hw * kXgk[j]) + f(c + hw * kXgk[j]);
    kronrod += kWgk[j] * fx;
    if (j % 2 == 1) gauss += kWg[j / 2] * fx;
  }
  kronrod *= hw;
  gauss *= hw;
  // Below ~1e-5 the float directions the pdf sees cannot resolve the interval any further.
  if (std::abs(kronrod - gauss) <= std::max(abs_tol, rel_tol * std::abs(kronrod)) || depth <= 0 ||
      hw < 1e-5) {
    return kronrod;
  }
  return AdaptiveGk(f, a, c, 0.5 * abs_tol, rel_tol, depth - 1) +
         AdaptiveGk(f, c, b, 0.5 * abs_tol, rel_tol, depth - 1);
}

// The integral over [a, b], split at breakpoint when it lies inside (where the integrand peaks).
double Integrate(const Integrand& f, double a, double b, double breakpoint, double abs_tol,
                 double rel_tol) {
  constexpr int kDepth = 16;
  if (breakpoint > a && breakpoint < b) {
    return AdaptiveGk(f, a, breakpoint, 0.5 * abs_tol, rel_tol, kDepth) +
           AdaptiveGk(f, breakpoint, b, 0.5 * abs_tol, rel_tol, kDepth);
  }
  return AdaptiveGk(f, a, b, abs_tol, rel_tol, kDepth);
}

// ---------------------------------------------------------------------------------------------
// Chi-square goodness of fit.

constexpr int kCosThetaBins = 10, kPhiBins = 20;
constexpr int kCells = kCosThetaBins * kPhiBins;
constexpr double kMinExpected = 5.0;

using PdfFunction = std::function<double(Vec3f wi)>;

// The integral of f(wi) over each (cos theta, phi) cell; the lobes peak around the mirror
// direction of wo, where the quadrature is split.
std::vector<double> IntegrateCells(const PdfFunction& f, Vec3f wo) {
  const double cos_mirror = wo.z;
  double phi_mirror = std::atan2(-static_cast<double>(wo.y), -static_cast<double>(wo.x));
  if (phi_mirror < 0.0) phi_mirror += 2.0 * kPiD;
  std::vector<double> cells(kCells);
  for (int i = 0; i < kCosThetaBins; ++i) {
    const double c0 = double(i) / kCosThetaBins, c1 = double(i + 1) / kCosThetaBins;
    for (int j = 0; j < kPhiBins; ++j) {
      const double p0 = 2.0 * kPiD * j / kPhiBins, p1 = 2.0 * kPiD * (j + 1) / kPhiBins;
      const Integrand over_phi = [&](double c) {
        return Integrate([&](double phi) { return f(Direction(c, phi)); }, p0, p1, phi_mirror,
                         1e-10, 2e-4);
      };
      // |K15 - G7| overestimates K15's error (it is G7's); a relative error e per cell would add
      // at most e^2 n to the chi-square statistic.
      cells[i * kPhiBins + j] = Integrate(over_phi, c0, c1, cos_mirror, 1e-9, 1e-3);
    }
  }
  return cells;
}

int CellOf(Vec3f wi) {
  const int i = std::clamp(static_cast<int>(wi.z * kCosThetaBins), 0, kCosThetaBins - 1);
  double phi = std::atan2(static_cast<double>(wi.y), static_cast<double>(wi.x));
  if (phi < 0.0) phi += 2.0 * kPiD;
  const int j = std::clamp(static_cast<int>(phi / (2.0 * kPiD) * kPhiBins), 0, kPhiBins - 1);
  return i * kPhiBins + j;
}

struct Chi2Outcome {
  double statistic = 0, p_value = 0;
  int dof = 0;
  double pdf_integral = 0;       // of the tested pdf over the hemisphere
  double accepted_fraction = 0;  // of the samples SampleDisney did not reject
  std::string error;             // a hard failure (samples where the pdf is 0, bad records)
};

// Draws n samples of SampleDisney(m, wo) and tests them against the density `pdf` (DisneyPdf
// unless a test deliberately passes a wrong one).
Chi2Outcome RunChi2(const DisneyMaterial& m, Vec3f wo, int n, uint64_t seed,
                    const PdfFunction& pdf) {
  Chi2Outcome out;
  std::vector<double> observed(kCells + 1, 0.0);  // the last cell: rejected samples
  Pcg32 rng(seed);
  int bad_records = 0;
  for (int k = 0; k < n; ++k) {
    const float u_lobe = rng.Uniform();
    const Vec2f u{rng.Uniform(), rng.Uniform()};
    const auto s = SampleDisney(m, wo, u_lobe, u);
    if (!s) {
      observed[kCells] += 1.0;
      continue;
    }
    observed[CellOf(s->wi)] += 1.0;
    if (k % 16 == 0) {  // the record must agree with DisneyEval and DisneyPdf
      const float p = DisneyPdf(m, wo, s->wi);
      const Vec3f f = DisneyEval(m, wo, s->wi);
      const bool same_pdf = std::abs(p - s->pdf) <= 1e-5f * p;
      const bool same_f = std::abs(f.x - s->f.x) <= 1e-5f * f.x &&
                          std::abs(f.y - s->f.y) <= 1e-5f * f.y &&
                          std::abs(f.z - s->f.z) <= 1e-5f * f.z;
      if (!same_pdf || !same_f || std::abs(Length(s->wi) - 1.0f) > 1e-4f) ++bad_records;
    }
  }
  if (bad_records > 0) out.error = std::to_string(bad_records) + " inconsistent sample records";
  out.accepted_fraction = 1.0 - observed[kCells] / n;

  std::vector<double> expected = IntegrateCells(pdf, wo);
  for (double e : expected) out.pdf_integral += e;
  for (double& e : expected) e *= n;
  expected.push_back(std::max(0.0, n * (1.0 - out.pdf_integral)));

  // Pool the cells of low expected count, smallest first (pbrt-v3's Chi2Test).
  std::vector<int> order(expected.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return expected[a] < expected[b]; });
  double pooled_obs = 0, pooled_exp = 0;
  int dof = 0;
  for (int index : order) {
    if (expected[index] <= 0.0) {
      if (observed[index] > 0.0) {
        out.error += " " + std::to_string(static_cast<long>(observed[index])) +
                     " samples in cell " + std::to_string(index) + " of expected count 0";
      }
    } else if (expected[index] < kMinExpected || (pooled_exp > 0.0 && pooled_exp < kMinExpected)) {
      pooled_obs += observed[index];
      pooled_exp += expected[index];
    } else {
      const double d = observed[index] - expected[index];
      out.statistic += d * d / expected[index];
      ++dof;
    }
  }
  if (pooled_exp > 0.0 || pooled_obs > 0.0) {
    const double d = pooled_obs - pooled_exp;
    out.statistic += pooled_exp > 0.0 ? d * d / pooled_exp : 1e30;
    ++dof;
  }
  out.dof = dof - 1;
  out.p_value = out.dof > 0 ? Chi2PValue(out.statistic, out.dof) : 0.0;
  if (out.dof <= 0) out.error += " too few degrees of freedom";
  return out;
}

// The chi-square cases: materials that make one lobe dominant, then random mixtures, each
// seen from three incident directions.
struct Chi2Case {
  std::string name;
  DisneyMaterial material;
};

std::vector<Chi2Case> Chi2Materials() {
  std::vector<Chi2Case> cases;
  DisneyMaterial m;
  m.base_color = {0.8f, 0.6f, 0.4f};
  m.specular = 0;  // Cspec0 = 0: the specular lobe only keeps its Schlick weight
  cases.push_back({"diffuse", m});
  m.subsurface = 1;
  m.roughness = 0.7f;
  cases.push_back({"subsurface", m});
  m = DisneyMaterial{};
  m.base_color = {0.5f, 0.5f, 0.6f};
  m.specular = 0;
  m.sheen = 1;
  m.sheen_tint = 0.5f;
  cases.push_back({"diffuse_sheen", m});
  m = DisneyMaterial{};
  m.base_color = {0.9f, 0.6f, 0.3f};
  m.metallic = 1;
  m.roughness = 0.2f;
  cases.push_back({"metal_r0.2", m});
  m.roughness = 0.5f;
  cases.push_back({"metal_r0.5", m});
  m.anisotropic = 0.8f;
  cases.push_back({"metal_r0.5_aniso0.8", m});
  m = DisneyMaterial{};
  m.base_color = {0, 0, 0};  // a black metal: Fs = Schlick weight only, clearcoat dominates
  m.metallic = 1;
  m.clearcoat = 1;
  m.clearcoat_gloss = 1;  // GTR1 alpha = 0.001
  cases.push_back({"clearcoat_gloss1", m});
  m.clearcoat_gloss = 0;  // alpha = 0.1
  cases.push_back({"clearcoat_gloss0", m});
  Pcg32 rng(2012);
  for (int k = 0; k < 4; ++k) {
    DisneyMaterial r;
    r.base_color = {rng.Uniform(), rng.Uniform(), rng.Uniform()};
    r.metallic = rng.Uniform();
    r.subsurface = rng.Uniform();
    r.specular = rng.Uniform();
    r.specular_tint = rng.Uniform();
    r.roughness = 0.15f + 0.85f * rng.Uniform();
    r.anisotropic = rng.Uniform();
    r.sheen = rng.Uniform();
    r.sheen_tint = rng.Uniform();
    r.clearcoat = rng.Uniform();
    r.clearcoat_gloss = rng.Uniform();
    cases.push_back({"mixture" + std::to_string(k), r});
  }
  return cases;
}

constexpr std::array<double, 3> kIncidentThetaDeg = {2.0, 45.0, 80.0};
constexpr double kIncidentPhi = 0.7;  // off the anisotropy axes
constexpr int kChi2Samples = 1000000;
constexpr double kSignificance = 0.01;

TEST(DisneyBrdfChi2, SamplerMatchesPdf) {
  const std::vector<Chi2Case> cases = Chi2Materials();
  const int tests = static_cast<int>(cases.size() * kIncidentThetaDeg.size());
  // Sidak correction: the family of `tests` tests rejects a correct sampler with probability
  // kSignificance.
  const double alpha = 1.0 - std::pow(1.0 - kSignificance, 1.0 / tests);
  uint64_t seed = 1;
  double min_p = 1.0;
  for (const Chi2Case& c : cases) {
    for (double theta : kIncidentThetaDeg) {
      const Vec3f wo = DirectionDeg(theta, kIncidentPhi);
      const DisneyMaterial& m = c.material;
      const Chi2Outcome r = RunChi2(m, wo, kChi2Samples, seed++,
                                    [&](Vec3f wi) { return double(DisneyPdf(m, wo, wi)); });
      test_support::RecordFigure(test_support::FigureKey("chi2_p", c.name, "theta_o", theta),
                                 r.p_value);
      test_support::RecordFigure(test_support::FigureKey("pdf_integral", c.name, "theta_o", theta),
                                 r.pdf_integral);
      min_p = std::min(min_p, r.p_value);
      EXPECT_TRUE(r.error.empty()) << c.name << " theta_o " << theta << ":" << r.error;
      EXPECT_GT(r.p_value, alpha) << c.name << " theta_o " << theta << ": chi2 " << r.statistic
                                  << " dof " << r.dof;
      // The pdf integrates to at most 1, to what the sampler does not reject.
      EXPECT_LE(r.pdf_integral, 1.0 + 1e-5) << c.name << " theta_o " << theta;
    }
  }
  test_support::RecordFigure("chi2_tests", tests);
  test_support::RecordFigure("chi2_sidak_significance", alpha);
  test_support::RecordFigure("chi2_smallest_p", min_p);
}

double HemisphereIntegral(const PdfFunction& f, Vec3f wo) {
  double sum = 0;
  for (double cell : IntegrateCells(f, wo)) sum += cell;
  return sum;
}

// The test has power: samples of roughness 0.5 against the pdf of roughness 0.55, or a GTR1
// pdf without the reflection Jacobian, are rejected.
TEST(DisneyBrdfChi2, RejectsWrongPdf) {
  DisneyMaterial m;
  m.metallic = 1;
  m.roughness = 0.5f;
  DisneyMaterial wrong = m;
  wrong.roughness = 0.55f;
  const Vec3f wo = DirectionDeg(45.0, kIncidentPhi);
  const Chi2Outcome r =
      RunChi2(m, wo, kChi2Samples, 99, [&](Vec3f wi) { return double(DisneyPdf(wrong, wo, wi)); });
  test_support::RecordFigure("wrong_roughness_chi2_p", r.p_value);
  EXPECT_LT(r.p_value, 1e-6);

  // Clearcoat only (black metal at normal incidence: the specular weight is F(1) = 0): replace
  // D cos(theta_h) / (4 wo.h) by the half-vector density D cos(theta_h) itself, renormalised.
  DisneyMaterial cc;
  cc.base_color = {0, 0, 0};
  cc.metallic = 1;
  cc.clearcoat = 1;
  cc.clearcoat_gloss = 0.5f;
  const Vec3f wo_cc = DirectionDeg(30.0, kIncidentPhi);
  const auto no_jacobian = [&](Vec3f wi) {
    const Vec3f h = Normalize(wo_cc + wi);
    return double(DisneyPdf(cc, wo_cc, wi)) * 4.0 * Dot(wo_cc, h);
  };
  const double scale =
      HemisphereIntegral([&](Vec3f wi) { return double(DisneyPdf(cc, wo_cc, wi)); }, wo_cc) /
      HemisphereIntegral(no_jacobian, wo_cc);
  const Chi2Outcome r2 =
      RunChi2(cc, wo_cc, kChi2Samples, 98, [&](Vec3f wi) { return scale * no_jacobian(wi); });
  test_support::RecordFigure("clearcoat_without_jacobian_chi2_p", r2.p_value);
  EXPECT_LT(r2.p_value, 1e-6);
}

// ---------------------------------------------------------------------------------------------

TEST(DisneyBrdfPdf, IntegratesToAtMostOne) {
  // Without horizon loss: diffuse only (Cspec0 = 0 at normal incidence gives the specular lobe
  // probability 0), and a smooth metal at normal incidence, whose reflected lobe stays above
  // the horizon.
  DisneyMaterial diffuse;
  diffuse.specular = 0;
  const Vec3f normal{0, 0, 1};
  ASSERT_EQ(DisneyLobeSelection(diffuse, normal).diffuse, 1.0f);
  const double d =
      HemisphereIntegral([&](Vec3f wi) { return DisneyPdf(diffuse, normal, wi); }, normal);
  test_support::RecordFigure("pdf_integral_diffuse", d);
  EXPECT_NEAR(d, 1.0, 1e-5);
  DisneyMaterial metal;
  metal.metallic = 1;
  metal.roughness = 0.2f;
  const double s =
      HemisphereIntegral([&](Vec3f wi) { return DisneyPdf(metal, normal, wi); }, normal);
  // Seen from the normal, visible-normal sampling is D(h) cos(theta_h) sampling, and the
  // reflection falls below the horizon exactly when theta_h > 45 degrees: GGX puts
  // alpha^2 / (1 + alpha^2) of its mass there (the CDF of tan^2 theta_h is t / (alpha^2 + t)).
  const double alpha2 = std::pow(0.2, 4.0);
  test_support::RecordFigure("pdf_integral_metal_r0.2_normal", s);
  EXPECT_NEAR(s, 1.0 - alpha2 / (1.0 + alpha2), 1e-5);
  // Rough and grazing: below 1, never above.
  Pcg32 rng(7);
  for (int k = 0; k < 12; ++k) {
    DisneyMaterial m;
    m.base_color = {rng.Uniform(), rng.Uniform(), rng.Uniform()};
    m.metallic = rng.Uniform();
    m.roughness = rng.Uniform();
    m.anisotropic = rng.Uniform();
    m.clearcoat = rng.Uniform();
    m.clearcoat_gloss = rng.Uniform();
    const Vec3f wo = DirectionDeg(89.0 * rng.Uniform(), 2.0 * kPiD * rng.Uniform());
    const double i = HemisphereIntegral([&](Vec3f wi) { return DisneyPdf(m, wo, wi); }, wo);
    EXPECT_LE(i, 1.0 + 1e-5) << "material " << k;
    EXPECT_GT(i, 0.5) << "material " << k;
  }
}

// ---------------------------------------------------------------------------------------------

struct Albedo {
  double mean = 0, sigma = 0;
};

// The directional albedo integral of f cos over the hemisphere, by importance sampling with
// SampleDisney (rejected samples count as 0).
Albedo MonteCarloAlbedo(const DisneyMaterial& m, Vec3f wo, int n, uint64_t seed) {
  Pcg32 rng(seed);
  double sum = 0, sum2 = 0;
  for (int k = 0; k < n; ++k) {
    const float u_lobe = rng.Uniform();
    const Vec2f u{rng.Uniform(), rng.Uniform()};
    const auto s = SampleDisney(m, wo, u_lobe, u);
    if (!s) continue;
    const double v = double(Luminance(s->f)) * s->wi.z / s->pdf;
    sum += v;
    sum2 += v * v;
  }
  const double mean = sum / n;
  return {mean, std::sqrt(std::max(0.0, sum2 / n - mean * mean) / n)};
}

// With base_color = 1 the furnace albedo of the metal is at most 1 (Smith GGX loses energy,
// F = 1; measured maximum 1.0000). The dielectric is the Disney diffuse plus a specular added on
// top, which Burley's model does not compensate, and the retro-reflective diffuse itself
// reflects more than Lambert for rough surfaces. Measured (200k samples each): metallic 0 up to
// 1.047 at normal incidence (roughness 1), 1.076 at 60 degrees, 1.436 at 85 degrees (roughness
// 1); metallic 0.5 up to 1.181 (85 degrees, roughness 0.1).
TEST(DisneyBrdfFurnace, AlbedoOfWhiteMaterial) {
  constexpr int kSamples = 200000;
  const std::array<float, 6> roughness = {0.0f, 0.1f, 0.25f, 0.5f, 0.75f, 1.0f};
  const std::array<float, 3> metallic = {0.0f, 0.5f, 1.0f};
  const std::array<double, 5> theta = {0.0, 30.0, 60.0, 75.0, 85.0};
  uint64_t seed = 100;
  double max_metal = 0, max_any = 0;
  for (float r : roughness) {
    for (float mt : metallic) {
      for (double t : theta) {
        DisneyMaterial m;
        m.base_color = {1, 1, 1};
        m.roughness = r;
        m.metallic = mt;
        const Albedo a = MonteCarloAlbedo(m, DirectionDeg(t, kIncidentPhi), kSamples, seed++);
        test_support::RecordFigure(
            test_support::FigureKey("furnace_r", r, "metallic", mt, "theta_o", t), a.mean);
        max_any = std::max(max_any, a.mean);
        if (mt == 1.0f) {
          max_metal = std::max(max_metal, a.mean);
          EXPECT_LE(a.mean, 1.0 + 3.0 * a.sigma) << "r " << r << " theta " << t;
        }
        // The bound for the dielectric part: the specular lobe alone (F <= 1, Smith G1 <= 1)
        // conserves energy, and the (1 - metallic) diffuse on top of it, without a (1 - F)
        // coupling, overshoots by at most 0.44 (measured: roughness 1, theta_o 85 degrees).
        EXPECT_LE(a.mean, 1.0 + 0.5 * (1.0 - mt) + 3.0 * a.sigma)
            << "r " << r << " metallic " << mt << " theta " << t;
      }
    }
  }
  test_support::RecordFigure("furnace_max_metal", max_metal);
  test_support::RecordFigure("furnace_max_any", max_any);
}

// Importance sampling is unbiased: the Monte Carlo albedo agrees with a quadrature of f cos.
TEST(DisneyBrdfFurnace, MonteCarloMatchesQuadrature) {
  const std::vector<Chi2Case> cases = Chi2Materials();
  uint64_t seed = 500;
  for (const Chi2Case& c : cases) {
    const Vec3f wo = DirectionDeg(60.0, kIncidentPhi);
    const DisneyMaterial& m = c.material;
    const double quad = HemisphereIntegral(
        [&](Vec3f wi) { return double(Luminance(DisneyEval(m, wo, wi))) * wi.z; }, wo);
    const Albedo mc = MonteCarloAlbedo(m, wo, 200000, seed++);
    test_support::RecordFigure(test_support::FigureKey("albedo_quadrature", c.name), quad);
    test_support::RecordFigure(test_support::FigureKey("albedo_monte_carlo", c.name), mc.mean);
    EXPECT_NEAR(mc.mean, quad, 4.0 * mc.sigma + 1e-4) << c.name;
  }
}

// ---------------------------------------------------------------------------------------------

DisneyMaterial RandomMaterial(Pcg32& rng) {
  DisneyMaterial m;
  m.base_color = {rng.Uniform(), rng.Uniform(), rng.Uniform()};
  m.metallic = rng.Uniform();
  m.subsurface = rng.Uniform();
  m.specular = rng.Uniform();
  m.specular_tint = rng.Uniform();
  m.roughness = rng.Uniform();
  m.anisotropic = rng.Uniform();
  m.sheen = rng.Uniform();
  m.sheen_tint = rng.Uniform();
  m.clearcoat = rng.Uniform();
  m.clearcoat_gloss = rng.Uniform();
  return m;
}

Vec3f UniformHemisphere(Pcg32& rng) {
  return Direction(std::max(1e-3, double(rng.Uniform())), 2.0 * kPiD * rng.Uniform());
}

// Every lobe of disney.brdf is symmetric in l and v (Fd, Fss and the Smith terms are products
// of one factor per direction, FH and D depend on h and theta_d only), sheen included.
TEST(DisneyBrdfProperties, Reciprocity) {
  Pcg32 rng(3);
  double worst = 0;
  for (int k = 0; k < 20000; ++k) {
    const DisneyMaterial m = RandomMaterial(rng);
    const Vec3f a = UniformHemisphere(rng), b = UniformHemisphere(rng);
    const Vec3f fab = DisneyEval(m, a, b), fba = DisneyEval(m, b, a);
    for (int c = 0; c < 3; ++c) {
      const double rel =
          std::abs(double(fab[c]) - fba[c]) / std::max({double(fab[c]), double(fba[c]), 1e-30});
      worst = std::max(worst, rel);
      ASSERT_LE(rel, 1e-4) << "pair " << k << " channel " << c;
    }
  }
  test_support::RecordFigure("reciprocity_largest_relative_difference", worst);
}

TEST(DisneyBrdfProperties, BelowHorizon) {
  const DisneyMaterial m;
  const Vec3f up = DirectionDeg(30, 0.2), down{0.3f, 0.2f, -0.9f};
  const Vec3f f = DisneyEval(m, up, Normalize(down));
  EXPECT_EQ(f.x, 0.0f);
  EXPECT_EQ(f.y, 0.0f);
  EXPECT_EQ(f.z, 0.0f);
  EXPECT_EQ(DisneyEval(m, Normalize(down), up).x, 0.0f);
  EXPECT_EQ(DisneyPdf(m, up, Normalize(down)), 0.0f);
  EXPECT_EQ(DisneyPdf(m, Normalize(down), up), 0.0f);
  for (float u : {0.1f, 0.5f, 0.99f}) {
    EXPECT_FALSE(SampleDisney(m, Normalize(down), u, {0.3f, 0.6f}).has_value());
  }
}

// Every record SampleDisney returns is a unit direction above the horizon with f and pdf equal
// to DisneyEval and DisneyPdf there, and the lobes are chosen with DisneyLobeSelection's
// probabilities.
TEST(DisneyBrdfProperties, SampleRecordsAndLobeFrequencies) {
  Pcg32 rng(11);
  for (int k = 0; k < 200; ++k) {
    const DisneyMaterial m = RandomMaterial(rng);
    const Vec3f wo = UniformHemisphere(rng);
    const DisneyLobeProbabilities w = DisneyLobeSelection(m, wo);
    EXPECT_NEAR(w.diffuse + w.specular + w.clearcoat, 1.0f, 1e-5f);
    std::array<int, 3> chosen{};
    constexpr int kN = 2000;
    for (int j = 0; j < kN; ++j) {
      const float u_lobe = rng.Uniform();
      const auto s = SampleDisney(m, wo, u_lobe, {rng.Uniform(), rng.Uniform()});
      const DisneyLobe expected_lobe = u_lobe < w.diffuse                ? DisneyLobe::kDiffuse
                                       : u_lobe < w.diffuse + w.specular ? DisneyLobe::kSpecular
                                                                         : DisneyLobe::kClearcoat;
      if (!s) {
        EXPECT_NE(expected_lobe, DisneyLobe::kDiffuse);  // cosine sampling never fails
        continue;
      }
      ++chosen[static_cast<std::size_t>(s->lobe)];
      EXPECT_EQ(s->lobe, expected_lobe);
      EXPECT_GT(s->wi.z, 0.0f);
      EXPECT_NEAR(Length(s->wi), 1.0f, 1e-4f);
      EXPECT_NEAR(s->pdf, DisneyPdf(m, wo, s->wi), 1e-5f * s->pdf);
      const Vec3f f = DisneyEval(m, wo, s->wi);
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(s->f[c], f[c], 1e-5f * f[c]);
    }
    EXPECT_EQ(chosen[static_cast<std::size_t>(DisneyLobe::kClearcoat)] > 0 || w.clearcoat < 0.01f,
              true);
  }
}

// ---------------------------------------------------------------------------------------------
// Known answers, derived by hand from disney.brdf.

TEST(DisneyBrdfKnownAnswers, RoughDiffuseIsLambertAtNormalIncidence) {
  DisneyMaterial m;
  m.base_color = {0.5f, 0.4f, 0.3f};
  m.metallic = 0;
  m.roughness = 1;
  m.specular = 0;
  m.sheen = 0;
  const Vec3f n{0, 0, 1};
  // wo = wi = n: F(1) = 0, so Fd = 1 and the specular Fresnel mix(0, 1, 0) = 0: f = base / pi.
  const Vec3f f = DisneyEval(m, n, n);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(f[c], m.base_color[c] / kPiD, 1e-6) << c;
  // wi at 60 degrees: theta_d = 30 degrees, Fd90 = 0.5 + 2 cos^2(30) = 2, F(cos 60) = 1/32, so
  // Fd = 1 + 1/32. Specular with alpha = 1: D = 1/pi, G1/(2 cos) = 1/(cos + 1), Fs = F(cos 30).
  const Vec3f wi = DirectionDeg(60.0, 0.4);
  const double fh = std::pow(1.0 - std::cos(kPiD / 6.0), 5.0);
  const double spec = (1.0 / kPiD) * fh * (1.0 / 2.0) * (1.0 / 1.5);
  const Vec3f f60 = DisneyEval(m, n, wi);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(f60[c], m.base_color[c] / kPiD * (1.0 + 1.0 / 32.0) + spec, 1e-6) << c;
  }
  // Diffuse albedo at normal incidence: analytically (1/pi) int (1 + (Fd90 - 1) F(cos)) cos dw
  // > 1 per unit base colour for roughness 1; here just that f is Lambert-like: within 10%.
  const Vec3f f30 = DisneyEval(m, n, DirectionDeg(30.0, 1.0));
  EXPECT_NEAR(f30.x, 0.5 / kPiD, 0.1 * 0.5 / kPiD);
}

TEST(DisneyBrdfKnownAnswers, SmoothMetalPeaksAtTheMirrorDirection) {
  DisneyMaterial m;
  m.base_color = {0.9f, 0.7f, 0.5f};
  m.metallic = 1;
  m.roughness = 0.05f;  // alpha = 0.0025
  const double alpha = 0.05 * 0.05;
  const double theta = 30.0 * kPiD / 180.0;
  const Vec3f wo = DirectionDeg(30.0, 0.3);
  const Vec3f mirror = DirectionDeg(30.0, 0.3 + kPiD);
  // At the mirror direction h = n: D = 1 / (pi alpha^2), theta_d = theta_o, and each Smith term
  // G1/(2 cos) = 1 / (cos + sqrt(alpha^2 sin^2 + cos^2)).
  const double c = std::cos(theta), s = std::sin(theta);
  const double g = 1.0 / (c + std::sqrt(alpha * alpha * s * s + c * c));
  const double fh = std::pow(1.0 - c, 5.0);
  const Vec3f f = DisneyEval(m, wo, mirror);
  for (int k = 0; k < 3; ++k) {
    const double fresnel = m.base_color[k] + (1.0 - m.base_color[k]) * fh;
    const double expected = fresnel * g * g / (kPiD * alpha * alpha);
    EXPECT_NEAR(f[k], expected, 1e-3 * expected) << k;
    EXPECT_GT(f[k], 5e3);
  }
  // Away from it, little (GGX's tails fall off as theta_h^-4): 5 and 20 degrees off, and the
  // retro direction.
  EXPECT_LT(MaxComponent(DisneyEval(m, wo, DirectionDeg(35.0, 0.3 + kPiD))), 0.5f);
  EXPECT_LT(MaxComponent(DisneyEval(m, wo, DirectionDeg(50.0, 0.3 + kPiD))), 2e-3f);
  EXPECT_LT(MaxComponent(DisneyEval(m, wo, wo)), 1e-4f);
  // Its white furnace albedo at normal incidence is 1: F = 1 and G ~ 1.
  DisneyMaterial white = m;
  white.base_color = {1, 1, 1};
  const Albedo a = MonteCarloAlbedo(white, Vec3f{0, 0, 1}, 20000, 4);
  EXPECT_NEAR(a.mean, 1.0, 1e-3);
}

}  // namespace
}  // namespace svolod::runtime
