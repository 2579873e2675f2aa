#include "svolod/tools/shapes.h"

#include <algorithm>
#include <cmath>
#include <fstream>

#include "svolod/baker/build_svo.h"
#include "svolod/format/writer.h"

namespace svolod::tools {

using baker::TriangleMesh;

TriangleMesh Box(Vec3f lo, Vec3f hi, bool inward) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.positions.push_back(
        {(i & 1) ? hi[0] : lo[0], (i & 2) ? hi[1] : lo[1], (i & 4) ? hi[2] : lo[2]});
  // Each face as a quad wound counter-clockwise seen from outside.
  const std::uint32_t quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                     {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.triangles.push_back({q[0], q[1], q[2]});
    m.triangles.push_back({q[0], q[2], q[3]});
  }
  if (inward)
    for (auto& t : m.triangles) std::swap(t[1], t[2]);
  m.materials.resize(1);
  return m;
}

TriangleMesh Square() {
  TriangleMesh m;
  m.positions = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  m.corner_uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 0}, {1, 1}, {0, 1}};
  m.materials.resize(1);
  return m;
}

void WriteGreyImage(const std::filesystem::path& path, int width, int height,
                    const std::function<float(int, int)>& value) {
  std::ofstream out(path, std::ios::binary);
  out << "P5\n" << width << " " << height << "\n255\n";
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      out.put(static_cast<char>(std::lround(std::clamp(value(x, y), 0.0f, 1.0f) * 255)));
}

TriangleMesh UvSphere(float radius, int rings, int segments) {
  TriangleMesh m;
  for (int i = 0; i <= rings; ++i) {
    const double theta = M_PI * i / rings;
    for (int j = 0; j <= segments; ++j) {
      const double phi = 2 * M_PI * j / segments;
      const Vec3f n = {static_cast<float>(std::sin(theta) * std::cos(phi)),
                       static_cast<float>(std::sin(theta) * std::sin(phi)),
                       static_cast<float>(std::cos(theta))};
      m.positions.push_back({radius * n[0], radius * n[1], radius * n[2]});
      m.normals.push_back(n);
    }
  }
  const auto index = [&](int i, int j) {
    return static_cast<std::uint32_t>(i * (segments + 1) + j);
  };
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const std::uint32_t a = index(i, j), b = index(i + 1, j), c = index(i + 1, j + 1),
                          d = index(i, j + 1);
      const float u0 = static_cast<float>(j) / static_cast<float>(segments);
      const float u1 = static_cast<float>(j + 1) / static_cast<float>(segments);
      const float v0 = 1 - static_cast<float>(i) / static_cast<float>(rings);
      const float v1 = 1 - static_cast<float>(i + 1) / static_cast<float>(rings);
      if (i > 0) {  // the top row's first triangle would be degenerate at the pole
        m.triangles.push_back({a, b, d});
        m.corner_uvs.insert(m.corner_uvs.end(), {{u0, v0}, {u0, v1}, {u1, v0}});
      }
      if (i < rings - 1) {
        m.triangles.push_back({b, c, d});
        m.corner_uvs.insert(m.corner_uvs.end(), {{u0, v1}, {u1, v1}, {u1, v0}});
      }
    }
  m.materials.resize(1);
  return m;
}

void Append(TriangleMesh& a, const TriangleMesh& b) {
  const auto offset = static_cast<std::uint32_t>(a.positions.size());
  const auto material_offset = static_cast<std::uint32_t>(a.materials.size());
  if (a.triangle_materials.empty()) a.triangle_materials.assign(a.triangles.size(), 0);
  a.positions.insert(a.positions.end(), b.positions.begin(), b.positions.end());
  for (const auto& t : b.triangles) {
    a.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
    a.triangle_materials.push_back(material_offset);
  }
  a.materials.insert(a.materials.end(), b.materials.begin(), b.materials.end());
  a.normals.clear();  // mixed meshes use n_geom
  a.corner_uvs.clear();
}

std::filesystem::path BakeTriangleMesh(const TriangleMesh& mesh, std::uint32_t depth, float lo,
                                       float size, const std::filesystem::path& path,
                                       baker::SamplingMode mode, bool contours, bool single_plane,
                                       format::Distribution distribution) {
  baker::SampleOptions so;
  so.vres = 1u << depth;
  so.root_min = {lo, lo, lo};
  so.root_size = size;
  so.mode = mode;
  const baker::SampleSet set = baker::SampleSixAxes(mesh, so, nullptr);
  baker::SvoBuildOptions bo;
  bo.depth = depth;
  bo.root_min = so.root_min;
  bo.root_size = size;
  bo.bbox_min = {lo, lo, lo};
  bo.bbox_max = {lo + size, lo + size, lo + size};
  bo.sample_spacing = set.sample_spacing;
  bo.contours = contours;
  bo.single_plane = single_plane;
  bo.distribution = distribution;
  format::WriteSvo(
      path,
      baker::BuildSvo(set.samples, mesh.materials, nullptr, bo, &set.first_hits).contents("{}"));
  return path;
}

}  // namespace svolod::tools
