#include "bench_assets.h"

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "svolod/baker/write_obj.h"
#include "svolod/format/atomic_file.h"
#include "svolod/format/error.h"

namespace svolod::tools {
namespace {

using baker::TriangleMesh;

constexpr double kPi = 3.14159265358979323846;

baker::Material NamedMaterial(const char* name, float r, float g, float b, float roughness,
                              float metallic = 0) {
  baker::Material m;
  m.name = name;
  m.params.base_color[0] = r, m.params.base_color[1] = g, m.params.base_color[2] = b;
  m.params.roughness = roughness;
  m.params.metallic = metallic;
  return m;
}

// A closed surface of revolution-free parametrisation: (theta, phi) -> radius(theta, phi) times
// the unit direction, rings x segments quads as triangles, poles shared.
TriangleMesh RadialSurface(int rings, int segments, double (*radius)(double, double)) {
  TriangleMesh m;
  m.positions.push_back({0, 0, static_cast<float>(radius(0, 0))});
  for (int i = 1; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const double theta = kPi * i / rings, phi = 2 * kPi * j / segments;
      const double r = radius(theta, phi);
      m.positions.push_back({static_cast<float>(r * std::sin(theta) * std::cos(phi)),
                             static_cast<float>(r * std::sin(theta) * std::sin(phi)),
                             static_cast<float>(r * std::cos(theta))});
    }
  m.positions.push_back({0, 0, static_cast<float>(-radius(kPi, 0))});
  const auto ring = [&](int i, int j) {
    return static_cast<std::uint32_t>(1 + (i - 1) * segments + (j % segments));
  };
  const auto south = static_cast<std::uint32_t>(m.positions.size() - 1);
  for (int j = 0; j < segments; ++j) {
    m.triangles.push_back({0, ring(1, j), ring(1, j + 1)});
    m.triangles.push_back({south, ring(rings - 1, j + 1), ring(rings - 1, j)});
    for (int i = 1; i + 1 < rings; ++i) {
      m.triangles.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
      m.triangles.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
    }
  }
  m.triangle_materials.assign(m.triangles.size(), 0);
  return m;
}

void AppendMesh(TriangleMesh& to, const TriangleMesh& from, std::uint32_t material) {
  const auto base = static_cast<std::uint32_t>(to.positions.size());
  to.positions.insert(to.positions.end(), from.positions.begin(), from.positions.end());
  for (const auto& t : from.triangles) {
    to.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
    to.triangle_materials.push_back(material);
  }
}

// An oriented box: centre, three half-axes.
TriangleMesh OrientedBox(const Vec3f& c, const Vec3f& a, const Vec3f& b, const Vec3f& d) {
  TriangleMesh m;
  for (int k = 0; k < 8; ++k) {
    Vec3f p = c;
    for (int i = 0; i < 3; ++i)
      p[i] += (k & 1 ? a[i] : -a[i]) + (k & 2 ? b[i] : -b[i]) + (k & 4 ? d[i] : -d[i]);
    m.positions.push_back(p);
  }
  const std::uint32_t quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                     {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.triangles.push_back({q[0], q[1], q[2]});
    m.triangles.push_back({q[0], q[2], q[3]});
  }
  return m;
}

// A tube of `sides` around the segment p0-p1 (a wire, a stem, a bolt), capped.
TriangleMesh Tube(const Vec3f& p0, const Vec3f& p1, float radius, int sides) {
  const Vec3f axis = Normalize(p1 - p0);
  const Vec3f v = Normalize(Cross(axis, std::abs(axis.x) < 0.9f ? Vec3f{1, 0, 0} : Vec3f{0, 1, 0}));
  const Vec3f u = Cross(v, axis);
  TriangleMesh m;
  for (const Vec3f& end : {p0, p1}) {
    for (int s = 0; s < sides; ++s) {
      const double a = 2 * kPi * s / sides;
      const auto ca = static_cast<float>(std::cos(a)), sa = static_cast<float>(std::sin(a));
      m.positions.push_back({end[0] + radius * (ca * u[0] + sa * v[0]),
                             end[1] + radius * (ca * u[1] + sa * v[1]),
                             end[2] + radius * (ca * u[2] + sa * v[2])});
    }
    m.positions.push_back(end);
  }
  const auto n = static_cast<std::uint32_t>(sides);
  const std::uint32_t c0 = n, c1 = 2 * n + 1;
  for (std::uint32_t s = 0; s < n; ++s) {
    const std::uint32_t a0 = s, b0 = (s + 1) % n, a1 = n + 1 + s, b1 = n + 1 + (s + 1) % n;
    m.triangles.push_back({a0, b0, b1});
    m.triangles.push_back({a0, b1, a1});
    m.triangles.push_back({c0, b0, a0});
    m.triangles.push_back({c1, a1, b1});
  }
  return m;
}

BenchAsset WriteMesh(const std::filesystem::path& dir, const std::string& name,
                     const TriangleMesh& mesh) {
  const std::filesystem::path obj = dir / (name + ".obj");
  format::WriteFileAtomically(obj, baker::ObjText(mesh, name + ".mtl"));
  format::WriteFileAtomically(dir / (name + ".mtl"), baker::MtlText(mesh.materials));
  return {name, obj};
}

// Smooth closed: a blob of low-frequency lobes, finely tessellated (a scan-like dense mesh).
BenchAsset SmoothBlob(const std::filesystem::path& dir, bool quick) {
  TriangleMesh m = RadialSurface(quick ? 64 : 160, quick ? 128 : 320, [](double t, double p) {
    return 1 + 0.18 * std::sin(3 * t) * std::cos(2 * p) + 0.08 * std::cos(5 * t + p);
  });
  m.materials = {NamedMaterial("clay", 0.75f, 0.55f, 0.4f, 0.6f)};
  return WriteMesh(dir, "smooth_blob", m);
}

// A displaced subdivision cage: a cube's six quads, Catmull-Clark, displaced along the limit
// normal by a height map of bumps (MTL disp).
BenchAsset DisplacedCage(const std::filesystem::path& dir, bool quick) {
  const int size = quick ? 128 : 512;
  std::vector<unsigned char> height(static_cast<std::size_t>(size) * size);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const double u = static_cast<double>(x) / size, v = static_cast<double>(y) / size;
      const double h = 0.5 + 0.25 * std::sin(12 * kPi * u) * std::sin(12 * kPi * v) +
                       0.2 * std::sin(34 * kPi * (u + 0.3 * v));
      height[static_cast<std::size_t>(y) * size + x] =
          static_cast<unsigned char>(std::clamp(h, 0.0, 1.0) * 255);
    }
  const std::filesystem::path map = dir / "displaced_cage_height.png";
  auto out = OIIO::ImageOutput::create(map.string());
  if (!out || !out->open(map.string(), OIIO::ImageSpec(size, size, 1, OIIO::TypeDesc::UINT8)) ||
      !out->write_image(OIIO::TypeDesc::UINT8, height.data()) || !out->close())
    throw format::IoError(map.string() + ": cannot write the height map");
  std::string obj = "mtllib displaced_cage.mtl\n";
  for (int k = 0; k < 8; ++k)
    obj += std::string("v ") + (k & 1 ? "0.5" : "-0.5") + (k & 2 ? " 0.5" : " -0.5") +
           (k & 4 ? " 0.5\n" : " -0.5\n");
  obj += "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl stone\n";
  obj +=
      "f 1/1 3/2 4/3 2/4\nf 5/1 6/2 8/3 7/4\nf 1/1 2/2 6/3 5/4\nf 3/1 7/2 8/3 4/4\n"
      "f 1/1 5/2 7/3 3/4\nf 2/1 4/2 8/3 6/4\n";
  format::WriteFileAtomically(dir / "displaced_cage.obj", obj);
  format::WriteFileAtomically(
      dir / "displaced_cage.mtl",
      "newmtl stone\nKd 0.6 0.6 0.55\nPr 0.7\ndisp -mm -0.04 0.08 displaced_cage_height.png\n");
  return {"displaced_cage", dir / "displaced_cage.obj"};
}

// A many-part assembly: a plate with rows of bolts and brackets, small parts close together.
BenchAsset Assembly(const std::filesystem::path& dir, bool quick) {
  TriangleMesh m;
  m.materials = {NamedMaterial("steel", 0.7f, 0.7f, 0.72f, 0.35f, 1),
                 NamedMaterial("paint", 0.2f, 0.35f, 0.6f, 0.5f)};
  AppendMesh(m, OrientedBox({0, 0, 0}, {1, 0, 0}, {0, 0.04f, 0}, {0, 0, 1}), 1);
  const int n = quick ? 8 : 16;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> jitter(-0.2f, 0.2f);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const float x = -0.9f + 1.8f * (static_cast<float>(i) + 0.5f) / static_cast<float>(n);
      const float z = -0.9f + 1.8f * (static_cast<float>(j) + 0.5f) / static_cast<float>(n);
      const float h = 0.1f + 0.1f * (1 + jitter(rng));
      AppendMesh(m, Tube({x, 0.04f, z}, {x, 0.04f + h, z}, 0.6f / static_cast<float>(n), 12), 0);
      if ((i + j) % 3 == 0)
        AppendMesh(m,
                   OrientedBox({x + 0.5f / static_cast<float>(n), 0.08f, z},
                               {0.2f / static_cast<float>(n), 0, 0}, {0, 0.04f, 0},
                               {0, 0, 0.4f / static_cast<float>(n)}),
                   1);
    }
  return WriteMesh(dir, "assembly", m);
}

// A plant: a stem with leaves, each a thin sheet (two faces a hair apart, far below a voxel).
BenchAsset Foliage(const std::filesystem::path& dir, bool quick) {
  TriangleMesh m;
  m.materials = {NamedMaterial("leaf", 0.15f, 0.45f, 0.1f, 0.5f),
                 NamedMaterial("stem", 0.35f, 0.25f, 0.1f, 0.7f)};
  AppendMesh(m, Tube({0, 0, 0}, {0, 2, 0}, 0.02f, 8), 1);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> unit(0, 1);
  const int leaves = quick ? 40 : 160;
  for (int k = 0; k < leaves; ++k) {
    const float y = 0.2f + 1.8f * unit(rng);
    const float a = static_cast<float>(2 * kPi) * unit(rng), tilt = 0.3f + 0.6f * unit(rng);
    const Vec3f dir_out{std::cos(a) * std::cos(tilt), std::sin(tilt) * 0.5f,
                        std::sin(a) * std::cos(tilt)};
    const float len = 0.35f * (0.6f + 0.4f * unit(rng)), width = 0.35f * len;
    const Vec3f side{-std::sin(a), 0, std::cos(a)};
    // The leaf blade: a diamond of 4 triangles per side, 0.002 thick.
    const Vec3f base{0, y, 0};
    const Vec3f tip{base[0] + len * dir_out[0], base[1] + len * dir_out[1],
                    base[2] + len * dir_out[2]};
    const Vec3f mid{0.5f * (base[0] + tip[0]), 0.5f * (base[1] + tip[1]),
                    0.5f * (base[2] + tip[2])};
    TriangleMesh leaf;
    for (const float offset : {0.001f, -0.001f}) {
      const auto b = static_cast<std::uint32_t>(leaf.positions.size());
      leaf.positions.push_back({base[0], base[1] + offset, base[2]});
      leaf.positions.push_back(
          {mid[0] + width * side[0], mid[1] + offset, mid[2] + width * side[2]});
      leaf.positions.push_back({tip[0], tip[1] + offset, tip[2]});
      leaf.positions.push_back(
          {mid[0] - width * side[0], mid[1] + offset, mid[2] - width * side[2]});
      if (offset > 0) {
        leaf.triangles.push_back({b, b + 2, b + 1});
        leaf.triangles.push_back({b, b + 3, b + 2});
      } else {
        leaf.triangles.push_back({b, b + 1, b + 2});
        leaf.triangles.push_back({b, b + 2, b + 3});
      }
    }
    AppendMesh(m, leaf, 0);
  }
  return WriteMesh(dir, "foliage", m);
}

// Wires and rails: a fence of rails and thin wires, far thinner than a voxel at these sizes.
BenchAsset Wires(const std::filesystem::path& dir, bool quick) {
  TriangleMesh m;
  m.materials = {NamedMaterial("metal", 0.6f, 0.6f, 0.6f, 0.4f, 1)};
  const int posts = quick ? 5 : 9;
  for (int i = 0; i < posts; ++i) {
    const float x = -1 + 2.0f * static_cast<float>(i) / static_cast<float>(posts - 1);
    AppendMesh(m, Tube({x, 0, 0}, {x, 1, 0}, 0.02f, 8), 0);
  }
  for (int k = 0; k < (quick ? 4 : 8); ++k) {
    const float y = 0.15f + 0.8f * static_cast<float>(k) / (quick ? 4.0f : 8.0f);
    AppendMesh(m, Tube({-1, y, 0}, {1, y, 0}, 0.003f, 6), 0);
  }
  return WriteMesh(dir, "wires", m);
}

}  // namespace

std::vector<BenchAsset> WriteBuiltinBenchAssets(const std::filesystem::path& dir, bool quick) {
  std::filesystem::create_directories(dir);
  return {SmoothBlob(dir, quick), DisplacedCage(dir, quick), Assembly(dir, quick),
          Foliage(dir, quick), Wires(dir, quick)};
}

}  // namespace svolod::tools
