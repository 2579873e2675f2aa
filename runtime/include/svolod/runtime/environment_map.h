// A lat-long (equirectangular) HDR environment map with importance sampling of its radiance, as
// pbrt's image infinite light (Pharr, Jakob and Humphreys, Physically Based Rendering, 4th ed.,
// Section 12.5; pbrt-v4 maps the sphere equal-area, this is the lat-long parameterization of the
// 3rd ed.'s InfiniteAreaLight, Section 14.2.4).
//
// Directions point away from the scene towards the environment, +Y up. A direction d maps to
// the map coordinates (u, v) in [0, 1]^2, u from the left column, v from the top row:
//   u = 0.5 + atan2(d.x, -d.z) / (2 pi),   v = acos(d.y) / pi,
// so the map's centre is seen looking along -Z (the default camera's view), +X is at u = 3/4
// and the top row is the zenith. Its inverse, with phi = 2 pi (u - 0.5) and theta = pi v:
//   d = (sin theta sin phi, cos theta, -sin theta cos phi).
//
// Sampling draws (u, v) from a 2D piecewise-constant distribution (pbrt-v4's
// PiecewiseConstant2D, PBR 4th ed. Section A.5: a marginal over the rows and a conditional per
// row, each inverted through its CDF) over luminance x sin theta, the sin theta making texels
// near the poles, which cover less solid angle, less likely. The solid-angle density is the
// (u, v) density over the Jacobian of the mapping: dw = sin theta dtheta dphi
// = 2 pi^2 sin theta du dv, so p(w) = p(u, v) / (2 pi^2 sin theta).
#pragma once

#include <filesystem>
#include <memory>
#include <vector>

#include "svolod/runtime/math.h"

namespace svolod::runtime {

// A direction drawn from an environment with its density in solid angle.
struct EnvironmentSample {
  Vec3f direction;  // unit length, towards the environment
  float pdf = 0;    // per steradian
};

class EnvironmentMap {
 public:
  // Reads `path` with OpenImageIO (any format it reads: .exr, .hdr, .png, ...). One or two
  // channels are grey, three or more RGB (a fourth, alpha, is ignored); integer files in sRGB are
  // converted to linear by OpenImageIO. Negative texels are clamped to 0. Throws
  // std::runtime_error naming the file and the problem when it is missing, unreadable, has no
  // pixels or holds a NaN or infinity.
  static std::shared_ptr<const EnvironmentMap> Load(const std::filesystem::path& path);
  // Linear RGB texels, row-major from the top (width * height * 3 floats); the same checks.
  static std::shared_ptr<const EnvironmentMap> FromPixels(int width, int height,
                                                          std::vector<float> rgb);

  ~EnvironmentMap();
  EnvironmentMap(const EnvironmentMap&) = delete;
  EnvironmentMap& operator=(const EnvironmentMap&) = delete;

  // The radiance arriving from `direction` (unit length), bilinearly interpolated between texel
  // centres: periodic in u, clamped at the poles.
  Vec3f Lookup(Vec3f direction) const;
  // A direction with probability proportional to (a bilinear-consistent average of) the map's
  // luminance; u in [0, 1)^2. pdf 0 only for an all-black map, which LooksBlack() reports.
  EnvironmentSample Sample(Vec2f u) const;
  // The density with which Sample produces `direction`, per steradian.
  float Pdf(Vec3f direction) const;

  bool LooksBlack() const;  // no texel above 0: no light, nothing to sample
  int width() const;
  int height() const;

  // The mapping of the header comment and its inverse.
  static Vec2f DirectionToUv(Vec3f direction);
  static Vec3f UvToDirection(Vec2f uv);

 private:
  struct Impl;
  explicit EnvironmentMap(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace svolod::runtime
