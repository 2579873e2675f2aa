// Displace: offset = scale * height(uv) + bias along n_shade (Material::displacement), then
// n_shade again from the displaced triangles, since the paper's normal distributions (Section
// 5.3) are built from the normals of the displaced surface.
#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "detail.h"
#include "svolod/baker/error.h"
#include "svolod/baker/texture_cache.h"

namespace svolod::baker::tessellate_detail {

namespace {

float UvDistance(const Vec2f& a, const Vec2f& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1]);
}

}  // namespace

void Displace(const std::string& source, TriangleMesh& mesh, TextureCache* textures,
              std::string* warning) {
  std::vector<char> displaces(mesh.materials.size(), 0);
  bool any = false;
  for (std::size_t m = 0; m < mesh.materials.size(); ++m)
    if (!mesh.materials[m].textures.displacement.empty()) displaces[m] = 1, any = true;
  if (!any) return;
  if (!textures) {
    AppendWarning(warning, "displacement textures ignored (no texture cache)");
    return;
  }
  const auto material_of = [&](std::size_t t) -> std::size_t {
    return mesh.triangle_materials.empty() ? 0 : mesh.triangle_materials[t];
  };
  bool used = false;
  for (std::size_t t = 0; t < mesh.triangles.size() && !used; ++t)
    used = displaces[material_of(t)] != 0;
  if (!used) return;
  if (mesh.corner_uvs.empty()) {
    for (std::size_t m = 0; m < mesh.materials.size(); ++m)
      if (displaces[m])
        throw InputError(source + ": material '" + mesh.materials[m].name +
                         "' has a displacement texture but the mesh has no UVs");
  }
  // Open every texture up front, in material order, so that an unreadable one is reported the
  // same way whatever the threads do.
  for (std::size_t m = 0; m < mesh.materials.size(); ++m)
    if (displaces[m]) textures->Require(mesh.materials[m].textures.displacement);

  // A vertex shared by faces with different UVs (a seam) or materials takes them from the first
  // triangle corner that uses it: deterministic, and the shared position keeps the mesh closed.
  constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
  const std::size_t nv = mesh.positions.size();
  std::vector<std::uint32_t> first_corner(nv, kNone);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (std::size_t c = 0; c < 3; ++c) {
      std::uint32_t& fc = first_corner[mesh.triangles[t][c]];
      if (fc == kNone) fc = static_cast<std::uint32_t>(3 * t + c);
    }

  oneapi::tbb::parallel_for(
      oneapi::tbb::blocked_range<std::size_t>(0, nv, 256),
      [&](const oneapi::tbb::blocked_range<std::size_t>& range) {
        for (std::size_t v = range.begin(); v != range.end(); ++v) {
          const std::uint32_t corner = first_corner[v];
          if (corner == kNone) continue;
          const std::size_t t = corner / 3;
          const Material& material = mesh.materials[material_of(t)];
          if (material.textures.displacement.empty()) continue;
          const std::size_t base = 3 * t, c = corner - base;
          const Vec2f& uv = mesh.corner_uvs[corner];
          // Footprint: the shorter UV edge at this corner, i.e. the micro-edge rather than the
          // diagonal of a split quad, so the MIP level matches the tessellation.
          const float width = std::min(UvDistance(uv, mesh.corner_uvs[base + (c + 1) % 3]),
                                       UvDistance(uv, mesh.corner_uvs[base + (c + 2) % 3]));
          float height = 0;
          textures->Lookup(material.textures.displacement, uv[0], uv[1], width, 1, &height);
          const float offset = material.displacement.scale * height + material.displacement.bias;
          for (int k = 0; k < 3; ++k) mesh.positions[v][k] += offset * mesh.normals[v][k];
        }
      });

  // n_shade from the displaced surface around every vertex of a displaced triangle (its
  // neighbourhood moved); elsewhere the limit normals stay.
  const std::vector<Vec3f> displaced = AreaWeightedNormals(mesh.positions, mesh.triangles);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    if (!displaces[material_of(t)]) continue;
    for (std::uint32_t v : mesh.triangles[t]) {
      const Vec3f& n = displaced[v];
      if (n[0] != 0 || n[1] != 0 || n[2] != 0) mesh.normals[v] = n;
    }
  }
}

}  // namespace svolod::baker::tessellate_detail
