// Sampling the per-voxel distribution of shading normals, the paper's Section 5.3: a renderer
// draws one shading normal per shading point from the voxel's distribution around n_geom and
// shades with it. The parameters are exactly those of format/SPEC.md, NORMALS (vMF kappa; ellipse
// alpha, sigma_major, sigma_minor in the frame of Frame::FromNormal(mean); Gauss covariance).
//
// Every sampler has a matching density with respect to solid angle on the unit sphere, so that a
// renderer can weight or MIS-combine the drawn normals and tests can check the samplers against
// it (tests/test_normal_sampling.cpp). `mean` must be a unit vector; uniforms lie in [0, 1).
#pragma once

#include "svolod/runtime/math.h"

namespace svolod::runtime {

// ---- von Mises-Fisher ---------------------------------------------------------------------
// Density kappa / (2 pi (1 - exp(-2 kappa))) exp(kappa (cos theta - 1)) around `mean`.
// Sampling inverts the CDF of cos theta in the numerically stable form of Jakob 2012,
// "Numerically stable sampling of the von Mises Fisher distribution on S2": no exp(kappa), so any
// finite kappa works; kappa = 0 is the uniform sphere and a huge kappa returns `mean`.
Vec3f SampleVmf(Vec3f mean, float kappa, Vec2f u);
float VmfPdf(Vec3f mean, float kappa, Vec3f n);

// ---- ellipse ------------------------------------------------------------------------------
// (u, v) ~ N(0, R(alpha) diag(sigma_major^2, sigma_minor^2) R(alpha)^T) in the tangent frame
// (t, b) of Frame::FromNormal(mean), truncated to the unit disk, is the normal's tangential part:
// n = u t + v b + sqrt(1 - u^2 - v^2) mean (an orthographic projection, the one the baker's PCA
// of n - (n.mean) mean fits, so that fitted and sampled sigmas agree). Drawn by polar Box-Muller
// from u, the radius truncated per direction (u.y the angle), so two uniforms suffice.
Vec3f SampleEllipse(Vec3f mean, float alpha, float sigma_major, float sigma_minor, Vec2f u);
// The solid-angle density of SampleEllipse: with (u, v) = (n.t, n.b) and dA = cos(theta) domega
// (cos theta = n.mean), p(n) = p_2D(u, v) cos(theta) / K(phi), K the mass the Gaussian keeps
// inside the disk along the polar angle phi of (u, v) in the ellipse's normalized coordinates;
// 0 on the far hemisphere (n.mean <= 0), which the map never reaches. Zero sigmas make the
// distribution singular (a curve or a point); they are floored at 1e-6 here, so the density is
// finite but very large on that set.
float EllipsePdf(Vec3f mean, float alpha, float sigma_major, float sigma_minor, Vec3f n);

// ---- 3D Gauss -----------------------------------------------------------------------------
// The covariance of a Gauss normal distribution, ready to sample and evaluate: Sigma is
// regularized until it has a Cholesky factor L (Sigma' = L L^T) whose pivots exceed 1e-12: as
// stored; else with 1e-8 added to the diagonal (a fit of normals confined to a plane is
// singular); else (not positive semi-definite: rounding, or a corrupt-but-finite file) with its
// eigenvalues clamped to >= 1e-8. Non-finite entries are read as 0. Sampling and density both use
// Sigma', so they agree whatever was stored. Build it once per voxel when drawing many normals.
struct GaussCovariance {
  double l[6] = {1, 0, 0, 1, 0, 1};  // lower-triangular L: l00, l10, l11, l20, l21, l22
  // 0: the stored matrix, 1: diagonal +1e-8, 2: eigenvalue clamp.
  int regularization = 0;
  static GaussCovariance FromStored(const float cov[6]);  // xx, xy, xz, yy, yz, zz
};

// n = normalize(mean + L z), z ~ N(0, I). Each component of z comes from one uniform through the
// inverse normal CDF (Acklam's rational approximation refined by one Halley step), so three
// uniforms suffice and stratified uniforms stay stratified.
Vec3f SampleGauss(Vec3f mean, const float cov[6], Vec3f u3);
Vec3f SampleGauss(Vec3f mean, const GaussCovariance& cov, Vec3f u3);
// The density of n = X / |X| for X ~ N(mean, Sigma'): the radial integral
// p(n) = int_0^inf t^2 N(t n; mean, Sigma') dt, in closed form. With a = n' S n, b = n' S mean,
// c = mean' S mean (S = Sigma'^-1), s = a^-1/2, beta = b s:
//   p(n) = s^3 / ((2 pi)^3/2 sqrt|Sigma'|) *
//          [ (beta^2 + 1) sqrt(2 pi) Phi(beta) exp(-(c - beta^2)/2) + beta exp(-c/2) ],
// from completing the square in t and the moments of a truncated normal. For beta < 0 the bracket
// cancels; it is evaluated there as exp(-c/2) ((beta^2 + 1) M(-beta) + beta) with the Mills ratio
// M(x) = (1 - Phi(x)) / phi(x) (a continued fraction for large x), which loses at most
// log10(x^4 / 2) digits, and is 0 once exp(-c/2) <= exp(-beta^2/2) underflows.
float GaussPdf(Vec3f mean, const float cov[6], Vec3f n);
float GaussPdf(Vec3f mean, const GaussCovariance& cov, Vec3f n);

// The standard normal quantile Phi^-1(p) for p in (0, 1); +-infinity at 0 and 1.
double NormalQuantile(double p);

}  // namespace svolod::runtime
