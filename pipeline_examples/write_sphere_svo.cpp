// Example: writing an .svo file from your own voxelizer with the format library alone.
//
// It voxelizes an analytic sphere at a chosen resolution: every cell the surface passes through
// becomes a voxel whose attributes come from points sampled on the surface inside the cell (the
// baker does the same with rays cast at a mesh). Inner nodes get the same treatment at their own,
// coarser cell size, so the file carries filtered attributes for every level.
//
//   write_sphere_svo OUT.svo [--vres 64]
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "svolod/baker/normal_fit.h"
#include "svolod/format/codecs.h"
#include "svolod/format/error.h"
#include "svolod/format/morton.h"
#include "svolod/format/topology.h"
#include "svolod/format/writer.h"

namespace {

using svolod::Vec3f;
namespace fmt = svolod::format;

constexpr double kRadius = 1.0;
constexpr double kRootMin = -1.0;  // the root cube [-1, 1]^3 holds the unit sphere
constexpr double kRootSize = 2.0;

struct Cell {
  double min[3];
  double size;
};

Cell CellOf(std::uint64_t code, std::uint32_t level) {
  std::uint32_t x, y, z;
  fmt::MortonDecode(code, &x, &y, &z);
  const double size = kRootSize / static_cast<double>(1u << level);
  return {{kRootMin + x * size, kRootMin + y * size, kRootMin + z * size}, size};
}

// Points of the sphere inside a cell: a grid of directions pushed onto the sphere, kept when they
// fall inside. Their normals are the radial directions.
std::vector<Vec3f> SurfacePointsInCell(const Cell& c, int grid) {
  std::vector<Vec3f> points;
  for (int i = 0; i < grid; ++i)
    for (int j = 0; j < grid; ++j)
      for (int k = 0; k < grid; ++k) {
        const double p[3] = {c.min[0] + (i + 0.5) / grid * c.size,
                             c.min[1] + (j + 0.5) / grid * c.size,
                             c.min[2] + (k + 0.5) / grid * c.size};
        const double len = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        if (len == 0) continue;
        Vec3f n = {static_cast<float>(p[0] / len), static_cast<float>(p[1] / len),
                   static_cast<float>(p[2] / len)};
        bool inside = true;
        for (int a = 0; a < 3; ++a) {
          const double s = n[a] * kRadius;
          inside = inside && s >= c.min[a] && s < c.min[a] + c.size;
        }
        if (inside) points.push_back(n);
      }
  return points;
}

// Does the sphere surface pass through the cell? (nearest and farthest cell points bracket r)
bool SurfaceCrossesCell(const Cell& c) {
  double near2 = 0, far2 = 0;
  for (int a = 0; a < 3; ++a) {
    const double lo = c.min[a], hi = c.min[a] + c.size;
    const double nearest = std::max(lo, std::min(0.0, hi));
    near2 += nearest * nearest;
    far2 += std::max(lo * lo, hi * hi);
  }
  return near2 <= kRadius * kRadius && far2 >= kRadius * kRadius;
}

struct Attributes {
  fmt::GeometryRecord geometry;
  fmt::NormalParams normal{};
};

// n_geom, the contour slab bounding every sample (Section 5.1) and the vMF fit (Section 5.3).
// Material: 0 = red northern hemisphere, 1 = blue southern, 2 = a cell holding both.
Attributes FilterCell(const Cell& c) {
  std::vector<Vec3f> normals = SurfacePointsInCell(c, 12);
  if (normals.empty()) {  // the surface grazes the cell between grid points: use its centre
    const double m[3] = {c.min[0] + c.size / 2, c.min[1] + c.size / 2, c.min[2] + c.size / 2};
    const double len = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
    normals.push_back({static_cast<float>(m[0] / len), static_cast<float>(m[1] / len),
                       static_cast<float>(m[2] / len)});
  }
  const svolod::baker::VmfFit fit = svolod::baker::FitVmf(normals);
  const Vec3f n = fmt::DecodeOctahedral(
      fmt::EncodeOctahedral({fit.mean_direction[0], fit.mean_direction[1], fit.mean_direction[2]}));
  const double centre[3] = {c.min[0] + c.size / 2, c.min[1] + c.size / 2, c.min[2] + c.size / 2};
  double lo = 1e30, hi = -1e30;
  bool north = false, south = false;
  for (const Vec3f& s : normals) {
    double d = 0;
    for (int a = 0; a < 3; ++a) d += (&n.x)[a] * (s[a] * kRadius - centre[a]);
    lo = std::min(lo, d);
    hi = std::max(hi, d);
    (s[2] >= 0 ? north : south) = true;
  }
  const float r = fmt::VoxelHalfDiagonal(static_cast<float>(c.size));
  Attributes out;
  out.geometry.plane_near = fmt::EncodePlaneLower(static_cast<float>(lo), r);
  out.geometry.plane_far = fmt::EncodePlaneUpper(static_cast<float>(hi), r);
  out.geometry.normal = fmt::EncodeOctahedral(n);
  out.geometry.brdf_index = north && south ? 2 : (north ? 0 : 1);
  out.normal[0] = fit.kappa;
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0) {
    std::fprintf(stderr, "usage: write_sphere_svo OUT.svo [--vres N]\n");
    return 2;
  }
  std::uint32_t vres = 64;
  if (argc >= 4 && std::strcmp(argv[2], "--vres") == 0) vres = std::atoi(argv[3]);
  std::uint32_t depth = 0;
  while ((1u << depth) < vres) ++depth;
  if ((1u << depth) != vres || depth > 9) {
    std::fprintf(stderr, "write_sphere_svo: --vres must be a power of two up to 512\n");
    return 2;
  }

  // Occupied voxels, in Morton order (the order the format requires within a level).
  std::vector<std::uint64_t> codes;
  for (std::uint64_t code = 0; code < (std::uint64_t{1} << (3 * depth)); ++code)
    if (SurfaceCrossesCell(CellOf(code, depth))) codes.push_back(code);
  const fmt::Topology topology = fmt::BuildTopology(codes, depth);

  // Attributes for every node, inner ones at their own level's cell size.
  std::vector<fmt::GeometryRecord> inner_geometry, geometry;
  std::vector<fmt::NormalParams> inner_normals, normals;
  std::uint64_t index = 0;
  for (std::uint32_t level = 0; level <= depth; ++level) {
    for (std::uint64_t i = 0; i < topology.level_counts[level]; ++i, ++index) {
      const Attributes a = FilterCell(CellOf(topology.cells[index], level));
      (level < depth ? inner_geometry : geometry).push_back(a.geometry);
      (level < depth ? inner_normals : normals).push_back(a.normal);
    }
  }
  fmt::DisneyParams red, blue, both;
  red.base_color[0] = 0.8f, red.base_color[1] = 0.1f, red.base_color[2] = 0.1f;
  blue.base_color[0] = 0.1f, blue.base_color[1] = 0.2f, blue.base_color[2] = 0.8f;
  for (int k = 0; k < 3; ++k) both.base_color[k] = 0.5f * (red.base_color[k] + blue.base_color[k]);
  red.roughness = 0.3f;
  const std::vector<fmt::DisneyParams> brdf = {red, blue, both};

  fmt::SvoContents contents;
  contents.bbox_min = {-1, -1, -1};
  contents.bbox_max = {1, 1, 1};
  contents.root_min = {static_cast<float>(kRootMin), static_cast<float>(kRootMin),
                       static_cast<float>(kRootMin)};
  contents.root_size = static_cast<float>(kRootSize);
  contents.depth = depth;
  contents.distribution = fmt::Distribution::kVmf;
  contents.SetOctree(topology, geometry, normals, brdf, inner_geometry, inner_normals);
  const std::string metadata =
      "{\"tool\": \"write_sphere_svo\", \"source\": {\"path\": "
      "\"analytic unit sphere\"}, \"bake\": {\"vres\": " +
      std::to_string(vres) + "}}";
  contents.metadata_json = metadata;
  try {
    fmt::WriteSvo(argv[1], contents);
  } catch (const fmt::IoError& e) {
    std::fprintf(stderr, "write_sphere_svo: error: %s\n", e.what());
    return 3;
  }
  std::printf("wrote %s: %zu voxels at vres %u\n", argv[1], geometry.size(), vres);
  return 0;
}
