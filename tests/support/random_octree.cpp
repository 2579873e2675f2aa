#include "random_octree.h"

#include <algorithm>
#include <random>

#include "svolod/format/codecs.h"

namespace svolod::test_support {

namespace {

format::GeometryRecord RandomGeometry(std::mt19937_64& rng, std::size_t brdf_entries) {
  std::uniform_int_distribution<int> code(0, format::kPlaneCodeMax);
  std::normal_distribution<float> gauss;
  format::GeometryRecord g;
  auto a = static_cast<format::PlaneCode>(code(rng)), b = static_cast<format::PlaneCode>(code(rng));
  g.plane_near = std::min(a, b);
  g.plane_far = std::max(a, b);
  g.normal = format::EncodeOctahedral({gauss(rng), gauss(rng), gauss(rng)});
  g.brdf_index = static_cast<std::uint16_t>(rng() % brdf_entries);
  return g;
}

format::NormalParams RandomNormal(std::mt19937_64& rng, format::Distribution d) {
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  format::NormalParams p{};
  switch (d) {
    case format::Distribution::kVmf:
      p[0] = 100.0f * u(rng);
      break;
    case format::Distribution::kEllipse: {
      p[0] = 3.1f * (2.0f * u(rng) - 1.0f);
      const float s0 = u(rng), s1 = u(rng);
      p[1] = std::max(s0, s1);
      p[2] = std::min(s0, s1);
      break;
    }
    case format::Distribution::kGauss:
      p = {u(rng), 0.1f * u(rng), -0.1f * u(rng), u(rng), 0.05f * u(rng), u(rng)};
      break;
  }
  return p;
}

}  // namespace

format::SvoContents RandomOctree::contents() const {
  format::SvoContents c;
  c.bbox_min = {-1.0f, -0.5f, -0.25f};
  c.bbox_max = {1.0f, 0.5f, 0.25f};
  c.root_min = {-1.0f, -1.0f, -1.0f};
  c.root_size = 2.0f;
  c.depth = options.depth;
  c.distribution = options.distribution;
  c.contours = true;
  c.SetOctree(topology, geometry, normals, brdf, inner_geometry, inner_normals);
  c.metadata_json = options.metadata;
  return c;
}

RandomOctree MakeRandomOctree(const RandomOctreeOptions& options) {
  RandomOctree t;
  t.options = options;
  std::mt19937_64 rng(options.seed);
  const std::uint64_t cells = std::uint64_t{1} << (3 * options.depth);
  for (std::size_t i = 0; i < options.voxels; ++i) t.codes.push_back(rng() % cells);
  std::sort(t.codes.begin(), t.codes.end());
  t.codes.erase(std::unique(t.codes.begin(), t.codes.end()), t.codes.end());
  t.topology = format::BuildTopology(t.codes, options.depth);

  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const std::size_t entries = std::max<std::size_t>(1, options.brdf_entries);
  for (std::size_t i = 0; i < entries; ++i) {
    format::DisneyParams p;
    for (float& c : p.base_color) c = u(rng);
    p.roughness = u(rng);
    p.metallic = u(rng);
    p.subsurface = u(rng);
    p.specular = u(rng);
    p.sheen = u(rng);
    p.clearcoat = u(rng);
    p.clearcoat_gloss = u(rng);
    t.brdf.push_back(p);
  }
  for (std::size_t i = 0; i < t.codes.size(); ++i) {
    t.geometry.push_back(RandomGeometry(rng, entries));
    t.normals.push_back(RandomNormal(rng, options.distribution));
  }
  if (options.inner_attributes) {
    for (std::uint64_t i = 0; i < t.topology.inner_node_count(); ++i) {
      t.inner_geometry.push_back(RandomGeometry(rng, entries));
      t.inner_normals.push_back(RandomNormal(rng, options.distribution));
    }
  }
  return t;
}

}  // namespace svolod::test_support
