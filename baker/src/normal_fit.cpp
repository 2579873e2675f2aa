#include "svolod/baker/normal_fit.h"

#include <algorithm>
#include <cmath>

#include "svolod/format/frame.h"

namespace svolod::baker {

float VmfKappaFromMeanResultant(float r) {
  const double rr = std::clamp(static_cast<double>(r), 0.0, 1.0);
  if (rr >= 1.0) return kMaxKappa;
  double kappa = rr * (3.0 - rr * rr) / (1.0 - rr * rr);
  // The closed form is off by up to 4% near kappa = 10; two Newton steps on the exact condition
  // A(kappa) = coth(kappa) - 1/kappa = R (Banerjee et al. 2005, Section 8.1) remove that. Tiny
  // kappa is left alone, where A(kappa) ~ kappa / 3 cancels catastrophically.
  for (int i = 0; i < 2 && kappa > 1e-3 && kappa < kMaxKappa; ++i) {
    const double a = 1.0 / std::tanh(kappa) - 1.0 / kappa;
    const double s = kappa < 350.0 ? std::sinh(kappa) : HUGE_VAL;
    const double da = 1.0 / (kappa * kappa) - 1.0 / (s * s);
    if (!(da > 0)) break;
    kappa = std::max(kappa - (a - rr) / da, 0.5 * kappa);
  }
  return static_cast<float>(std::min(kappa, static_cast<double>(kMaxKappa)));
}

VmfFit FitVmf(std::span<const Vec3f> normals) {
  VmfFit fit;
  if (normals.empty()) return fit;
  double sum[3] = {0, 0, 0};
  for (const Vec3f& n : normals)
    for (int a = 0; a < 3; ++a) sum[a] += n[a];
  const double len = std::sqrt(sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2]);
  if (len > 0)
    for (int a = 0; a < 3; ++a) fit.mean_direction[a] = static_cast<float>(sum[a] / len);
  fit.mean_resultant_length = static_cast<float>(len / static_cast<double>(normals.size()));
  fit.kappa = VmfKappaFromMeanResultant(fit.mean_resultant_length);
  return fit;
}

void NormalMoments::Add(const Vec3f& n) {
  count += 1;
  for (int a = 0; a < 3; ++a) sum[a] += n[a];
  second[0] += double{n[0]} * n[0];
  second[1] += double{n[0]} * n[1];
  second[2] += double{n[0]} * n[2];
  second[3] += double{n[1]} * n[1];
  second[4] += double{n[1]} * n[2];
  second[5] += double{n[2]} * n[2];
}

void NormalMoments::Add(const NormalMoments& o) {
  count += o.count;
  for (int a = 0; a < 3; ++a) sum[a] += o.sum[a];
  for (int k = 0; k < 6; ++k) second[k] += o.second[k];
}

float VmfKappaAround(const NormalMoments& m, const Vec3f& mu) {
  if (m.count <= 0) return 0;
  const double r = (m.sum[0] * mu[0] + m.sum[1] * mu[1] + m.sum[2] * mu[2]) / m.count;
  return VmfKappaFromMeanResultant(static_cast<float>(std::max(0.0, r)));
}

namespace {

// x^T S y for the symmetric matrix S stored as (xx, xy, xz, yy, yz, zz).
double Quadratic(const double s[6], const double x[3], const double y[3]) {
  const double sx[3] = {s[0] * x[0] + s[1] * x[1] + s[2] * x[2],
                        s[1] * x[0] + s[3] * x[1] + s[4] * x[2],
                        s[2] * x[0] + s[4] * x[1] + s[5] * x[2]};
  return sx[0] * y[0] + sx[1] * y[1] + sx[2] * y[2];
}

}  // namespace

EllipseFit FitEllipse(const NormalMoments& m, const Vec3f& mu) {
  EllipseFit fit;
  if (m.count <= 0) return fit;
  Vec3f t, b;
  format::TangentFrame({mu[0], mu[1], mu[2]}, &t, &b);
  const double td[3] = {t.x, t.y, t.z}, bd[3] = {b.x, b.y, b.z};
  // 2x2 second moment of the projected coordinates (n . t, n . b).
  const double ctt = Quadratic(m.second, td, td) / m.count;
  const double ctb = Quadratic(m.second, td, bd) / m.count;
  const double cbb = Quadratic(m.second, bd, bd) / m.count;
  const double mean = 0.5 * (ctt + cbb);
  const double radius = std::sqrt(0.25 * (ctt - cbb) * (ctt - cbb) + ctb * ctb);
  fit.sigma_major = static_cast<float>(std::sqrt(std::max(0.0, mean + radius)));
  fit.sigma_minor = static_cast<float>(std::sqrt(std::max(0.0, mean - radius)));
  fit.alpha = static_cast<float>(0.5 * std::atan2(2 * ctb, ctt - cbb));
  return fit;
}

std::array<float, 6> GaussCovarianceAround(const NormalMoments& m, const Vec3f& mu) {
  std::array<float, 6> cov{};
  if (m.count <= 0) return cov;
  // E[n n^T] - mu E[n]^T - E[n] mu^T + mu mu^T, entry by entry.
  const int row[6] = {0, 0, 0, 1, 1, 2}, col[6] = {0, 1, 2, 1, 2, 2};
  for (int k = 0; k < 6; ++k) {
    const int i = row[k], j = col[k];
    const double e = m.second[k] / m.count - mu[i] * m.sum[j] / m.count -
                     m.sum[i] * mu[j] / m.count + double{mu[i]} * mu[j];
    cov[k] = static_cast<float>(e);
  }
  // Rounding can leave a tiny negative variance.
  for (int k : {0, 3, 5}) cov[k] = std::max(cov[k], 0.0f);
  return cov;
}

}  // namespace svolod::baker
