// Microfacet building blocks of the Disney BRDF (Burley 2012, "Physically Based Shading at
// Disney", SIGGRAPH course notes; the reference code is disney.brdf in Disney's BRDF explorer,
// github.com/wdas/brdf): the generalized Trowbridge-Reitz distributions GTR1 and GTR2, the
// separable Smith masking term for GGX, and the importance sampling routines for both.
//
// All vectors are in the local shading frame: z is the normal, x the tangent (the "X" of
// disney.brdf, along which the anisotropic roughness is ax), y the bitangent.
#pragma once

#include <algorithm>
#include <cmath>

#include "svolod/runtime/math.h"

namespace svolod::runtime::shading {

inline float Sqr(float x) {
  return x * x;
}

// Schlick's Fresnel weight (1 - cos)^5 (Schlick 1994), "SchlickFresnel" in disney.brdf.
inline float SchlickWeight(float cos_theta) {
  const float m = std::clamp(1.0f - cos_theta, 0.0f, 1.0f);
  const float m2 = m * m;
  return m2 * m2 * m;
}

// GTR1: the generalized Trowbridge-Reitz distribution of Burley 2012 (Eq. 4, as corrected on
// Aug 31, 2012) with gamma = 1, normalised so that the projected integral
// of D(h) cos(theta_h) over the hemisphere is 1:
//   D(h) = (alpha^2 - 1) / (pi ln(alpha^2) (1 + (alpha^2 - 1) cos^2 theta_h)).
// alpha >= 1 degenerates to the uniform distribution 1/pi, as in disney.brdf.
inline float Gtr1(float cos_theta_h, float alpha) {
  if (alpha >= 1.0f) return 1.0f / kPi;
  const float a2 = alpha * alpha;
  const float t = 1.0f + (a2 - 1.0f) * cos_theta_h * cos_theta_h;
  return (a2 - 1.0f) / (kPi * std::log(a2) * t);
}

// Anisotropic GTR2 (= GGX / Trowbridge-Reitz), Burley 2012 appendix B, "GTR2_aniso" in
// disney.brdf:
//   D(h) = 1 / (pi ax ay ((hx/ax)^2 + (hy/ay)^2 + hz^2)^2).
inline float Gtr2Aniso(Vec3f h, float ax, float ay) {
  const float d = Sqr(h.x / ax) + Sqr(h.y / ay) + h.z * h.z;
  return 1.0f / (kPi * ax * ay * d * d);
}

// The Smith masking function for anisotropic GGX (Heitz 2014, "Understanding the
// Masking-Shadowing Function", Eq. 86 with Lambda of the GGX distribution):
//   G1(v) = 2 vz / (vz + sqrt((ax vx)^2 + (ay vy)^2 + vz^2)),   vz > 0.
inline float SmithG1Ggx(Vec3f v, float ax, float ay) {
  return 2.0f * v.z / (v.z + std::sqrt(Sqr(ax * v.x) + Sqr(ay * v.y) + v.z * v.z));
}

// G1(v) / (2 cos theta_v), the form disney.brdf uses ("smithG_GGX_aniso"): the product of this
// term for l and v is G(l, v) / (4 cos theta_l cos theta_v), the whole Cook-Torrance
// denominator, without dividing by a cosine that can be 0.
inline float SmithG1GgxOver2Cos(Vec3f v, float ax, float ay) {
  return 1.0f / (v.z + std::sqrt(Sqr(ax * v.x) + Sqr(ay * v.y) + v.z * v.z));
}

// Samples a microfacet normal from the distribution of normals visible from wo (Heitz 2018,
// "Sampling the GGX Distribution of Visible Normals", JCGT 7(4), Appendix A). The density of
// h is D_wo(h) = G1(wo) max(0, wo.h) D(h) / wo.z, so after mirroring wo about h the solid-angle
// density of wi is D_wo(h) / (4 wo.h) = G1(wo) D(h) / (4 wo.z). Requires wo.z > 0.
inline Vec3f SampleGgxVisibleNormal(Vec3f wo, float ax, float ay, Vec2f u) {
  // Stretch the view direction to the configuration where the distribution is the unit
  // hemisphere.
  const Vec3f vh = Normalize(Vec3f{ax * wo.x, ay * wo.y, wo.z});
  // Orthonormal basis around vh (T1 is undefined at normal incidence).
  const float lensq = vh.x * vh.x + vh.y * vh.y;
  const Vec3f t1 = lensq > 0.0f ? Vec3f{-vh.y, vh.x, 0.0f} / std::sqrt(lensq) : Vec3f{1, 0, 0};
  const Vec3f t2 = Cross(vh, t1);
  // Uniform point on the projected area: a disk, its lower half squeezed towards the horizon.
  const float r = std::sqrt(u.x);
  const float phi = 2.0f * kPi * u.y;
  const float p1 = r * std::cos(phi);
  float p2 = r * std::sin(phi);
  const float s = 0.5f * (1.0f + vh.z);
  p2 = (1.0f - s) * std::sqrt(std::max(0.0f, 1.0f - p1 * p1)) + s * p2;
  // Reproject onto the hemisphere and unstretch.
  const Vec3f nh = t1 * p1 + t2 * p2 + vh * std::sqrt(std::max(0.0f, 1.0f - p1 * p1 - p2 * p2));
  return Normalize(Vec3f{ax * nh.x, ay * nh.y, std::max(1e-7f, nh.z)});
}

// Samples h with density D_GTR1(h) cos(theta_h) (Burley 2012, appendix B): inverting the
// CDF of cos theta_h, F(c) = ln(1 + (alpha^2 - 1) c^2) / ln(alpha^2), gives
//   cos^2 theta_h = (1 - alpha^(2 (1 - u))) / (1 - alpha^2),   phi_h = 2 pi u'.
// The solid-angle density of the mirrored wi is then D(h) cos(theta_h) / (4 |wo.h|): do not
// forget the 1 / (4 wo.h) Jacobian of the reflection.
inline Vec3f SampleGtr1(float alpha, Vec2f u) {
  const float a2 = alpha * alpha;
  const float cos2 = alpha >= 1.0f ? 1.0f - u.x : (1.0f - std::pow(a2, 1.0f - u.x)) / (1.0f - a2);
  const float cos_theta = std::sqrt(std::clamp(cos2, 0.0f, 1.0f));
  const float sin_theta = std::sqrt(std::max(0.0f, 1.0f - cos_theta * cos_theta));
  const float phi = 2.0f * kPi * u.y;
  return {sin_theta * std::cos(phi), sin_theta * std::sin(phi), cos_theta};
}

// Cosine-weighted hemisphere sampling (Malley's method on Shirley and Chiu's concentric disk
// mapping, pbrt-v3 section 13.6.3): density cos(theta) / pi.
inline Vec3f SampleCosineHemisphere(Vec2f u) {
  const float ox = 2.0f * u.x - 1.0f, oy = 2.0f * u.y - 1.0f;
  float r = 0, theta = 0;
  if (ox != 0.0f || oy != 0.0f) {
    if (std::abs(ox) > std::abs(oy)) {
      r = ox;
      theta = (kPi / 4.0f) * (oy / ox);
    } else {
      r = oy;
      theta = kPi / 2.0f - (kPi / 4.0f) * (ox / oy);
    }
  }
  const float x = r * std::cos(theta), y = r * std::sin(theta);
  return {x, y, std::sqrt(std::max(0.0f, 1.0f - x * x - y * y))};
}

// Mirror reflection of w about the unit vector h.
inline Vec3f Reflect(Vec3f w, Vec3f h) {
  return h * (2.0f * Dot(w, h)) - w;
}

}  // namespace svolod::runtime::shading
