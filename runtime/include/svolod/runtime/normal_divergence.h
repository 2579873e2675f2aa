// The paper's Figure 5 measure of how well an LOD keeps a surface's normals: per pixel, jittered
// camera rays (512 in the paper) go into the LOD and the same rays into the ground truth (the
// densely displaced mesh); the shading normals each finds are histogrammed over the sphere, rays
// that hit nothing in a cell of their own, and the two histograms compared by the Jensen-Shannon
// divergence (Lin 1991). A silhouette that grows or shrinks, a normal distribution too narrow or
// too wide, and a surface in the wrong place all show as divergence.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "svolod/runtime/math.h"
#include "svolod/runtime/path_tracer.h"
#include "svolod/runtime/render_scene.h"

namespace svolod::runtime {

// Counts of unit directions in the cells of the octahedral map (format/codecs.h) cut into
// kSide x kSide squares, and a last cell for rays that hit nothing.
struct NormalHistogram {
  static constexpr int kSide = 8;
  static constexpr int kCells = kSide * kSide + 1;
  static constexpr int kMissCell = kCells - 1;
  std::array<std::uint32_t, kCells> counts{};

  void Add(Vec3f direction);  // need not be normalized; a zero vector counts as +z
  void AddMiss() { ++counts[kMissCell]; }
  std::uint64_t total() const;
  static int CellOf(Vec3f direction);
};

// The Jensen-Shannon divergence of two histograms over the same cells, each normalized, in bits:
// 0 for identical distributions, 1 for disjoint ones. An empty histogram against a non-empty one
// is 1; two empty ones are 0. Throws std::invalid_argument when the cell counts differ.
double JensenShannonDivergence(std::span<const std::uint32_t> p, std::span<const std::uint32_t> q);
double JensenShannonDivergence(const NormalHistogram& p, const NormalHistogram& q);

struct NormalDivergence {
  int width = 0, height = 0;
  std::vector<float> jsd;  // per pixel, row-major from the top
  // Means over the pixels where the test or the reference hits anything: the test against the
  // reference, and the reference against itself with other rays (what the finite ray count alone
  // gives, the floor under any method).
  double mean_jsd = 0, mean_jsd_floor = 0;
  std::size_t pixels = 0;
};

// Per pixel of a width x height image through `camera` (pinhole), `rays_per_pixel` jittered
// camera rays, the same into both scenes. Ray cones as the path tracer's, so each scene shows the
// level of detail it renders with. Throws std::invalid_argument for sizes or counts below 1.
NormalDivergence MeasureNormalDivergence(const RenderScene& test, const RenderScene& reference,
                                         const Camera& camera, int width, int height,
                                         int rays_per_pixel = 512, std::uint64_t seed = 0);

// The paper's heat map: JSD 0 blue, 0.5 green, 1 red (a fixed scale, so that maps of different
// methods compare).
Image NormalDivergenceHeatMap(const NormalDivergence& divergence);

}  // namespace svolod::runtime
