// The stability suite: one case for each way LOD methods are known to fail (the evaluation
// issue's list), each a measurement with a criterion. `svolod bench` reports every case
// (report.md's Stability section, stability.csv, Figure 4); tests/test_stability.cpp asserts each
// criterion on the same small scenes, so a regression fails the test suite, not only the report.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "svolod/runtime/path_tracer.h"

namespace svolod::tools {

struct StabilityFigure {
  std::string name;
  double value = 0;
};

struct StabilityCase {
  std::string failure_mode;  // the known failure, as the issue names it
  std::string criterion;     // what must hold, in words
  std::vector<StabilityFigure> figures;
  bool passed = false;
  std::string detail;                          // what went wrong, when something threw
  double Figure(std::string_view name) const;  // NaN when there is no such figure
};

// vMF on anisotropic normals, one voxel (the paper's Figure 4): grooved normals, the three
// distributions fitted to them and sampled; the JSD of each sample's tangent-plane histogram
// against the input's. With `figure4`, the four histograms side by side (input, vMF, ellipse,
// Gauss).
StabilityCase AnisotropicVoxel(runtime::Image* figure4 = nullptr);
// vMF on anisotropic normals, in an image: a grooved plane baked with each distribution, its
// mean normal JSD (runtime/normal_divergence.h) against the triangles.
StabilityCase GroovedSurface(const std::filesystem::path& dir);
// Thin sheets thinner than a voxel (foliage): silhouette bloat as the covered-pixel fraction
// against the triangles', and holes (pixels the triangles cover and the SVO does not).
StabilityCase ThinSheets(const std::filesystem::path& dir);
// Two contour planes against one plane per node and against none: holes in a closed sphere
// (lines through it that pass), and light leaking into a closed box lit from outside.
StabilityCase ClosedSurfaces(const std::filesystem::path& dir);
// A cavity no axis sees: the inner walls first-hit sampling loses and all-hits regains.
StabilityCase Cavity();
// Over-occlusion by thick slabs: the fraction of bounce and shadow rays leaving the surface
// that hit it again, against the triangles'.
StabilityCase OverOcclusion(const std::filesystem::path& dir);
// Fireflies: the pixel values of many seeds: none NaN or infinite, the brightest within a factor
// of the triangles' brightest.
StabilityCase Fireflies(const std::filesystem::path& dir);
// Extremes: a sub-voxel object, a scene spanning six orders of magnitude, a very large lambda,
// a non-manifold cage, a group with no geometry left: each bakes (or stays triangles) and
// renders finite pixels.
StabilityCase Extremes(const std::filesystem::path& dir);

// Every case, in the order above; scratch files go under `dir`.
std::vector<StabilityCase> RunStabilitySuite(const std::filesystem::path& dir,
                                             runtime::Image* figure4 = nullptr);

}  // namespace svolod::tools
