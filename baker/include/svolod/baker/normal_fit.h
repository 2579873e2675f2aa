// Fitting the per-voxel normal distribution of shading normals (the paper's Section 5.3).
#pragma once

#include <array>
#include <cstddef>
#include <span>

#include "svolod/format/codecs.h"
#include "svolod/math/vecmath.h"

namespace svolod::baker {

// Largest kappa stored (format/codecs.h): a voxel of identical normals (mean resultant length 1,
// kappa -> infinity) stays representable.
using format::kMaxKappa;

// The mean direction and the concentration kappa of a von Mises-Fisher distribution fitted to unit
// normals: kappa is the maximum-likelihood estimate from the mean resultant length R, solving
// coth(kappa) - 1/kappa = R from Banerjee et al. 2005's closed form R (3 - R^2) / (1 - R^2) with
// two Newton steps, clamped to [0, kMaxKappa]. An empty set gives +z and 0.
struct VmfFit {
  Vec3f mean_direction{0, 0, 1};
  float mean_resultant_length = 0;
  float kappa = 0;
};
VmfFit FitVmf(std::span<const Vec3f> normals);

// Kappa from a mean resultant length alone (the same estimate).
float VmfKappaFromMeanResultant(float r);

// Sufficient statistics of a set of shading normals: enough to fit every distribution around any
// mean direction, and additive, so a parent node's statistics are the sum of its children's.
struct NormalMoments {
  double count = 0;
  double sum[3] = {0, 0, 0};              // sum of n
  double second[6] = {0, 0, 0, 0, 0, 0};  // sum of n n^T: xx, xy, xz, yy, yz, zz
  void Add(const Vec3f& n);
  void Add(const NormalMoments& other);
};

// vMF concentration around a given mean direction mu (the paper fixes mu = n_geom): the ML
// estimate for fixed mu uses R = mean(mu . n) in place of the mean resultant length.
float VmfKappaAround(const NormalMoments& m, const Vec3f& mu);

// The paper's ellipse (Section 5.3, Figure 3): normals projected onto the tangent plane of mu,
// a PCA of the projected normals in the frame of format/frame.h. The second moment is taken about
// mu (not about the projected mean), matching a renderer that samples around mu; it keeps a
// systematic tilt as well as the spread. alpha: angle of the major axis from the frame's t.
struct EllipseFit {
  float alpha = 0;
  float sigma_major = 0;
  float sigma_minor = 0;
};
EllipseFit FitEllipse(const NormalMoments& m, const Vec3f& mu);

// 3D Gauss: covariance of the normals about mu, E[(n - mu)(n - mu)^T] (xx, xy, xz, yy, yz, zz).
std::array<float, 6> GaussCovarianceAround(const NormalMoments& m, const Vec3f& mu);

}  // namespace svolod::baker
