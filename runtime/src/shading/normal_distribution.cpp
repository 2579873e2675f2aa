#include "svolod/runtime/normal_distribution.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace svolod::runtime {

namespace {

constexpr double kPiD = 3.14159265358979323846;
constexpr double kTwoPi = 2 * kPiD;

// A uniform in [0, 1) kept off 0 and 1, so that logarithms and quantiles stay finite: the floor
// 2^-32 is below the float grid of [0, 1) (2^-24), so it moves no representable sample.
double OpenUnit(float u) {
  constexpr double kTiny = 0x1p-32;
  return std::clamp(static_cast<double>(u), kTiny, 1.0 - kTiny);
}

Vec3f FromLocal(Vec3f mean, double x, double y, double z) {
  const Frame f = Frame::FromNormal(mean);
  return f.ToWorld({static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)});
}

// Standard normal CDF, through erfc so that the lower tail keeps its relative precision.
double NormalCdf(double x) {
  return 0.5 * std::erfc(-x / std::sqrt(2.0));
}

// Mills ratio M(x) = (1 - Phi(x)) / phi(x) for x >= 0. Below 5 from erfc (whose relative error
// stays ~1e-16 there); above it the classical continued fraction
// M(x) = 1 / (x + 1 / (x + 2 / (x + 3 / (x + ...)))) (Abramowitz and Stegun 26.2.14), evaluated
// backwards; 120 terms reach double precision from x = 5 up.
double MillsRatio(double x) {
  if (x < 5) return std::sqrt(kPiD / 2) * std::erfc(x / std::sqrt(2.0)) * std::exp(0.5 * x * x);
  double f = x;
  for (int k = 120; k >= 1; --k) f = x + k / f;
  return 1 / f;
}

}  // namespace

// ---- vMF ----------------------------------------------------------------------------------

Vec3f SampleVmf(Vec3f mean, float kappa, Vec2f u) {
  const double k = std::max(0.0, static_cast<double>(kappa));
  const double ux = std::clamp(static_cast<double>(u.x), 0.0, 1.0 - 0x1p-32);
  // Jakob 2012, Eq. 8: W = 1 + log(xi + (1 - xi) exp(-2 kappa)) / kappa with xi = 1 - ux, written
  // as q = 1 - W = -log1p(ux expm1(-2 kappa)) / kappa: no cancellation for small kappa (where
  // q -> 2 ux, the uniform sphere) and no loss of 1 - W for large kappa, where sin(theta) =
  // sqrt(q (2 - q)) needs it.
  double q = 2 * ux;
  if (k > 0) q = -std::log1p(ux * std::expm1(-2 * k)) / k;
  q = std::clamp(q, 0.0, 2.0);
  const double sin_theta = std::sqrt(q * (2 - q));
  const double phi = kTwoPi * static_cast<double>(u.y);
  return FromLocal(mean, sin_theta * std::cos(phi), sin_theta * std::sin(phi), 1 - q);
}

float VmfPdf(Vec3f mean, float kappa, Vec3f n) {
  const double k = std::max(0.0, static_cast<double>(kappa));
  if (k == 0) return static_cast<float>(1 / (4 * kPiD));
  // cos(theta) - 1 = -|n - mean|^2 / 2 for unit vectors: exact where the two are close, which is
  // where a large kappa puts all the mass (1 - cos(theta) itself would cancel).
  const double dx = double{n.x} - mean.x, dy = double{n.y} - mean.y, dz = double{n.z} - mean.z;
  const double cos_minus_1 = -0.5 * (dx * dx + dy * dy + dz * dz);
  return static_cast<float>(k / (kTwoPi * -std::expm1(-2 * k)) * std::exp(k * cos_minus_1));
}

// ---- ellipse ------------------------------------------------------------------------------

namespace {

// The mass the ellipse's Gaussian keeps inside the unit disk along the ray of polar angle phi in
// its normalized coordinates (x, y) = (g_major / s1, g_minor / s2), from s1 cos(phi) and
// s2 sin(phi): the disk's edge is at rho_max^2 = 1 / ((s1 cos phi)^2 + (s2 sin phi)^2), and a
// Rayleigh rho keeps 1 - exp(-rho_max^2 / 2) of its mass below it.
double KeptMass(double s1_cos, double s2_sin) {
  const double q = s1_cos * s1_cos + s2_sin * s2_sin;
  return q > 0 ? -std::expm1(-0.5 / q) : 1.0;
}

}  // namespace

Vec3f SampleEllipse(Vec3f mean, float alpha, float sigma_major, float sigma_minor, Vec2f u) {
  // Polar Box-Muller in the normalized coordinates, the radius truncated to the unit disk of the
  // tangent plane along each direction: inverting the truncated Rayleigh CDF,
  // rho^2 = -2 ln(1 - u.x * kept).
  const double s1 = std::max(0.0, static_cast<double>(sigma_major));
  const double s2 = std::max(0.0, static_cast<double>(sigma_minor));
  const double phi = kTwoPi * static_cast<double>(u.y);
  const double c = std::cos(phi), sn = std::sin(phi);
  const double kept = KeptMass(s1 * c, s2 * sn);
  const double rho =
      std::sqrt(-2 * std::log1p(-std::clamp(double{u.x}, 0.0, 1.0 - 0x1p-32) * kept));
  const double g_major = s1 * rho * c, g_minor = s2 * rho * sn;
  // Rotate from the ellipse's axes to (t, b): the major axis is cos(alpha) t + sin(alpha) b.
  const double ca = std::cos(double{alpha}), sa = std::sin(double{alpha});
  const double pu = ca * g_major - sa * g_minor;
  const double pv = sa * g_major + ca * g_minor;
  // Orthographic: (pu, pv) is the normal's own tangential part, as the baker's fit measures it.
  const double z = std::sqrt(std::max(0.0, 1 - pu * pu - pv * pv));
  const double len = std::sqrt(pu * pu + pv * pv + z * z);
  return FromLocal(mean, pu / len, pv / len, z / len);
}

float EllipsePdf(Vec3f mean, float alpha, float sigma_major, float sigma_minor, Vec3f n) {
  const Frame f = Frame::FromNormal(mean);
  double nt = Dot(n, f.t), nb = Dot(n, f.b), nn = Dot(n, f.n);
  if (!(nn > 0)) return 0;
  const double len = std::sqrt(nt * nt + nb * nb + nn * nn);
  nt /= len, nb /= len, nn /= len;
  // Orthographic projection back to the tangent plane: (u, v) = (n.t, n.b).
  const double ca = std::cos(double{alpha}), sa = std::sin(double{alpha});
  const double g_major = ca * nt + sa * nb;
  const double g_minor = -sa * nt + ca * nb;
  const double s1 = std::max(1e-6, static_cast<double>(sigma_major));
  const double s2 = std::max(1e-6, static_cast<double>(sigma_minor));
  const double x = g_major / s1, y = g_minor / s2;
  const double e = x * x + y * y;
  // The polar angle's kept mass (KeptMass); any direction at the centre itself.
  const double rho = std::sqrt(e);
  const double kept = rho > 0 ? KeptMass(s1 * x / rho, s2 * y / rho) : KeptMass(s1, 0);
  const double p2d = std::exp(-0.5 * e) / (kTwoPi * s1 * s2 * kept);
  // dA = cos(theta) domega: the disk seen from along the mean.
  return static_cast<float>(p2d * nn);
}

// ---- 3D Gauss -----------------------------------------------------------------------------

namespace {

// A pivot at or below this (a deviation of 1e-6 rad, invisible in any image) counts as singular:
// it would leave quadratic forms of size ~1 / pivot, whose cancellations GaussPdf could not
// absorb.
constexpr double kMinPivot = 1e-12;

// Cholesky factor of the symmetric (xx, xy, xz, yy, yz, zz) in l (l00, l10, l11, l20, l21, l22);
// false unless every pivot is finite and above kMinPivot.
bool Cholesky(const double m[6], double l[6]) {
  const double p0 = m[0];
  if (!(p0 > kMinPivot) || !std::isfinite(p0)) return false;
  l[0] = std::sqrt(p0);
  l[1] = m[1] / l[0];
  l[3] = m[2] / l[0];
  const double p1 = m[3] - l[1] * l[1];
  if (!(p1 > kMinPivot) || !std::isfinite(p1)) return false;
  l[2] = std::sqrt(p1);
  l[4] = (m[4] - l[3] * l[1]) / l[2];
  const double p2 = m[5] - l[3] * l[3] - l[4] * l[4];
  if (!(p2 > kMinPivot) || !std::isfinite(p2)) return false;
  l[5] = std::sqrt(p2);
  return true;
}

// Eigenvalues clamped to >= floor, by cyclic Jacobi rotations (Golub and Van Loan, Section
// 8.5): a 3x3 converges to double precision in a handful of sweeps.
void ClampEigenvalues(double m[6], double floor) {
  double a[3][3] = {{m[0], m[1], m[2]}, {m[1], m[3], m[4]}, {m[2], m[4], m[5]}};
  double v[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int sweep = 0; sweep < 50; ++sweep) {
    const double off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    const double diag = a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2];
    if (off <= 1e-30 * diag || off == 0) break;
    for (int p = 0; p < 2; ++p) {
      for (int q = p + 1; q < 3; ++q) {
        if (a[p][q] == 0) continue;
        const double theta = (a[q][q] - a[p][p]) / (2 * a[p][q]);
        const double t = std::copysign(1.0, theta) / (std::abs(theta) + std::hypot(theta, 1.0));
        const double c = 1 / std::hypot(t, 1.0), s = t * c;
        for (int k = 0; k < 3; ++k) {  // A <- A J
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - s * akq;
          a[k][q] = s * akp + c * akq;
        }
        for (int k = 0; k < 3; ++k) {  // A <- J^T A
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - s * aqk;
          a[q][k] = s * apk + c * aqk;
        }
        for (int k = 0; k < 3; ++k) {  // V <- V J
          const double vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - s * vkq;
          v[k][q] = s * vkp + c * vkq;
        }
      }
    }
  }
  double lambda[3];
  for (int i = 0; i < 3; ++i) lambda[i] = std::max(a[i][i], floor);
  const int row[6] = {0, 0, 0, 1, 1, 2}, col[6] = {0, 1, 2, 1, 2, 2};
  for (int e = 0; e < 6; ++e) {
    double s = 0;
    for (int k = 0; k < 3; ++k) s += v[row[e]][k] * lambda[k] * v[col[e]][k];
    m[e] = s;
  }
}

// Solves L y = x for the lower-triangular factor.
void ForwardSolve(const double l[6], const double x[3], double y[3]) {
  y[0] = x[0] / l[0];
  y[1] = (x[1] - l[1] * y[0]) / l[2];
  y[2] = (x[2] - l[3] * y[0] - l[4] * y[1]) / l[5];
}

}  // namespace

GaussCovariance GaussCovariance::FromStored(const float cov[6]) {
  constexpr double kEps = 1e-8;
  GaussCovariance g;
  double m[6];
  for (int e = 0; e < 6; ++e) m[e] = std::isfinite(cov[e]) ? double{cov[e]} : 0.0;
  if (Cholesky(m, g.l)) return g;
  for (int e : {0, 3, 5}) m[e] += kEps;
  g.regularization = 1;
  if (Cholesky(m, g.l)) return g;
  g.regularization = 2;
  ClampEigenvalues(m, kEps);
  if (Cholesky(m, g.l)) return g;
  // Only a matrix of huge dynamic range gets here (the clamp leaves condition <= max / 1e-8):
  // fall back to the isotropic floor rather than fail.
  const double d = std::sqrt(kEps);
  for (int e = 0; e < 6; ++e) g.l[e] = (e == 0 || e == 2 || e == 5) ? d : 0.0;
  return g;
}

double NormalQuantile(double p) {
  if (!(p > 0)) return -std::numeric_limits<double>::infinity();
  if (!(p < 1)) return std::numeric_limits<double>::infinity();
  // Acklam's rational approximation (relative error 1.15e-9), then one Halley step on
  // Phi(x) - p, which brings it to double precision (Acklam, "An algorithm for computing the
  // inverse normal cumulative distribution function", 2003).
  static constexpr double a[6] = {-3.969683028665376e+01, 2.209460984245205e+02,
                                  -2.759285104469687e+02, 1.383577518672690e+02,
                                  -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[5] = {-5.447609879822406e+01, 1.615858368580409e+02,
                                  -1.556989798598866e+02, 6.680131188771972e+01,
                                  -1.328068155288572e+01};
  static constexpr double c[6] = {-7.784894002430293e-03, -3.223964580411365e-01,
                                  -2.400758277161838e+00, -2.549732539343734e+00,
                                  4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr double d[4] = {7.784695709041462e-03, 3.224671290700398e-01,
                                  2.445134137142996e+00, 3.754408661907416e+00};
  constexpr double kLow = 0.02425;
  double x;
  if (p < kLow || p > 1 - kLow) {
    const double q = std::sqrt(-2 * std::log(p < kLow ? p : 1 - p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
    if (p > kLow) x = -x;
  } else {
    const double q = p - 0.5, r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
  }
  const double e = NormalCdf(x) - p;
  const double u = e * std::sqrt(kTwoPi) * std::exp(0.5 * x * x);
  return x - u / (1 + 0.5 * x * u);
}

Vec3f SampleGauss(Vec3f mean, const GaussCovariance& cov, Vec3f u3) {
  const double z[3] = {NormalQuantile(OpenUnit(u3.x)), NormalQuantile(OpenUnit(u3.y)),
                       NormalQuantile(OpenUnit(u3.z))};
  const double* l = cov.l;
  const double x = mean.x + l[0] * z[0];
  const double y = mean.y + l[1] * z[0] + l[2] * z[1];
  const double w = mean.z + l[3] * z[0] + l[4] * z[1] + l[5] * z[2];
  const double len = std::sqrt(x * x + y * y + w * w);
  if (!(len > 0)) return mean;  // X = 0 has probability 0; keep the result a unit vector
  return {static_cast<float>(x / len), static_cast<float>(y / len), static_cast<float>(w / len)};
}

Vec3f SampleGauss(Vec3f mean, const float cov[6], Vec3f u3) {
  return SampleGauss(mean, GaussCovariance::FromStored(cov), u3);
}

float GaussPdf(Vec3f mean, const GaussCovariance& cov, Vec3f n) {
  const double nd[3] = {n.x, n.y, n.z}, md[3] = {mean.x, mean.y, mean.z};
  double yn[3], ym[3];
  ForwardSolve(cov.l, nd, yn);
  ForwardSolve(cov.l, md, ym);
  // Quadratic forms with Sigma^-1 = L^-T L^-1.
  const double a = yn[0] * yn[0] + yn[1] * yn[1] + yn[2] * yn[2];
  const double b = yn[0] * ym[0] + yn[1] * ym[1] + yn[2] * ym[2];
  const double c = ym[0] * ym[0] + ym[1] * ym[1] + ym[2] * ym[2];
  if (!(a > 0)) return 0;
  const double s = 1 / std::sqrt(a);
  const double beta = b * s;
  const double sqrt_det = cov.l[0] * cov.l[2] * cov.l[5];
  double bracket;
  if (beta >= 0) {
    // c - beta^2 = c - b^2 / a is the squared part of L^-1 mean orthogonal to L^-1 n. For a thin
    // Sigma both are ~1 / pivot while the gap is ~1, so it is taken from the cross product
    // |yn x ym|^2 / |yn|^2, whose rounding scales with the gap rather than with c.
    const double cx = yn[1] * ym[2] - yn[2] * ym[1];
    const double cy = yn[2] * ym[0] - yn[0] * ym[2];
    const double cz = yn[0] * ym[1] - yn[1] * ym[0];
    const double gap = (cx * cx + cy * cy + cz * cz) / a;
    bracket = (beta * beta + 1) * std::sqrt(kTwoPi) * NormalCdf(beta) * std::exp(-0.5 * gap) +
              beta * std::exp(-0.5 * c);
  } else {
    const double x = -beta;
    // c >= beta^2, so exp(-c/2) <= exp(-x^2/2), which underflows beyond x ~ 38.6.
    if (0.5 * x * x > 745) return 0;
    bracket = std::exp(-0.5 * c) * std::max(0.0, (x * x + 1) * MillsRatio(x) - x);
  }
  return static_cast<float>(s * s * s / (std::pow(kTwoPi, 1.5) * sqrt_det) * bracket);
}

float GaussPdf(Vec3f mean, const float cov[6], Vec3f n) {
  return GaussPdf(mean, GaussCovariance::FromStored(cov), n);
}

}  // namespace svolod::runtime
