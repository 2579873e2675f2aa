// View-dependent resolution selection, the paper's Section 4: Eq. (1) gives the voxel resolution a
// view needs, Eq. (2) decides whether an SVO may replace the geometry at all.
#pragma once

#include <cstdint>

#include "svolod/math/vecmath.h"

namespace svolod::scene {

struct PinholeView {
  Vec3d eye;
  double vertical_fov_radians = 0.8;
  std::uint32_t image_height = 512;
};

// Shortest distance between a point and a box (0 inside): ||e - b|| of Eq. (1).
double DistanceToBox(Vec3d point, const Box3d& box);

// The ray diameter d(t) at distance t: the footprint of one pixel, the isotropic approximation of
// ray differentials (Igehy 1999) used by the paper after Yoon et al. 2006.
double RayDiameter(const PinholeView& view, double distance);

// Eq. (1): vres = max(bx, by, bz) / d(||e - b||). Infinite when the eye is inside the box.
double RequiredResolution(const PinholeView& view, const Box3d& box);

// Eq. (2): vres <= lambda * vmax. lambda is the largest voxel extent in pixels the user accepts
// (0 keeps everything as triangles). Off-screen nodes pass lambda * offscreen_multiplier.
bool PassesLodTest(double vres, double lambda, double vmax);

// The resolution to bake a node that passes Eq. (2) with: voxels of lambda pixels, vres / lambda
// rounded up, at most vmax, at least 1. Any integer: the bake pads the octree's root cube to the
// next power of two (FitRootCube), so lambda keeps meaning voxel extent in pixels.
std::uint32_t BakeResolution(double vres, double lambda, std::uint32_t vmax);

}  // namespace svolod::scene
