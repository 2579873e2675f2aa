// SimplifyMesh: weld, then per material simplify (falling back to sloppy where it stalls), then
// gather the kept vertices.
#include "svolod/baker/simplify.h"

#include <meshoptimizer.h>

#include <algorithm>
#include <cmath>

namespace svolod::baker {
namespace {

// One index per vertex of `mesh` into a welded vertex set (equal positions become one vertex).
std::vector<std::uint32_t> WeldByPosition(const TriangleMesh& mesh, std::size_t* welded_count) {
  std::vector<std::uint32_t> remap(mesh.positions.size());
  *welded_count =
      meshopt_generateVertexRemap(remap.data(), nullptr, mesh.positions.size(),
                                  mesh.positions.data(), mesh.positions.size(), sizeof(Vec3f));
  return remap;
}

// Welded triangles (indices into the welded positions) of each material, less the degenerate.
std::vector<std::vector<std::uint32_t>> IndicesByMaterial(const TriangleMesh& mesh,
                                                          const std::vector<std::uint32_t>& remap) {
  std::vector<std::vector<std::uint32_t>> by_material(
      std::max<std::size_t>(1, mesh.materials.size()));
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const std::uint32_t m = mesh.triangle_materials.empty() ? 0 : mesh.triangle_materials[t];
    auto& indices = by_material[std::min<std::size_t>(m, by_material.size() - 1)];
    const auto& tri = mesh.triangles[t];
    const std::uint32_t a = remap[tri[0]], b = remap[tri[1]], c = remap[tri[2]];
    // Welding closes slivers (a UV sphere's pole): they cover nothing, and their repeated
    // vertex makes meshoptimizer lock the vertices around them.
    if (a == b || b == c || c == a) continue;
    indices.insert(indices.end(), {a, b, c});
  }
  return by_material;
}

// Whether a simplification stalled more than 5% above its target.
bool Stalled(std::size_t index_count, std::size_t target_indices) {
  return index_count > target_indices + target_indices / 20;
}

// meshopt_simplify towards target_triangles within relative_error (of the mesh extent): borders
// locked, then, where that stalled above the target (a mesh of small open pieces, leaves, is all
// border), again with the borders free to slide along themselves, starting from the first
// result. Returns the kept indices; error gets the larger pass's error, relative.
std::vector<std::uint32_t> SimplifyPasses(const std::vector<std::uint32_t>& indices,
                                          const std::vector<Vec3f>& positions,
                                          std::size_t target_triangles, bool lock_border,
                                          float relative_error, float* error) {
  const std::size_t target_indices = 3 * target_triangles;
  *error = 0;
  std::vector<std::uint32_t> out = indices;
  for (const unsigned options : {lock_border ? unsigned{meshopt_SimplifyLockBorder} : 0u, 0u}) {
    if (out.size() <= target_indices) break;  // meshoptimizer asserts a target above its input
    std::vector<std::uint32_t> simpler(out.size());
    float pass_error = 0;
    simpler.resize(meshopt_simplify(simpler.data(), out.data(), out.size(), &positions[0].x,
                                    positions.size(), sizeof(Vec3f), target_indices, relative_error,
                                    options, &pass_error));
    *error = std::max(*error, pass_error);
    out = std::move(simpler);
    if (!Stalled(out.size(), target_indices) || options == 0) break;
  }
  return out;
}

// SimplifyPasses to target_triangles at any error; where that stalls too, meshopt_simplifySloppy
// from its result, so that it moves only what the stricter passes could not reach, and the
// counts stay fine-grained in the target instead of jumping to sloppy's grid. Returns the kept
// indices; error is relative (to the mesh extent).
std::vector<std::uint32_t> SimplifyIndices(const std::vector<std::uint32_t>& indices,
                                           const std::vector<Vec3f>& positions,
                                           std::size_t target_triangles, bool lock_border,
                                           float* error, bool* sloppy) {
  const std::size_t target_indices = 3 * target_triangles;
  *sloppy = false;
  std::vector<std::uint32_t> out =
      SimplifyPasses(indices, positions, target_triangles, lock_border, 1.0f, error);
  if (!Stalled(out.size(), target_indices)) return out;
  std::vector<std::uint32_t> coarser(out.size());
  float sloppy_error = 0;
  const std::size_t m =
      meshopt_simplifySloppy(coarser.data(), out.data(), out.size(), &positions[0].x,
                             positions.size(), sizeof(Vec3f), target_indices, 1.0f, &sloppy_error);
  if (m == 0) return out;  // sloppy may take a mesh of small pieces to nothing
  coarser.resize(m);
  *error = std::max(*error, sloppy_error);
  *sloppy = true;
  return coarser;
}

// Faces meeting at a vertex at more than this angle shade apart (a box's edge); within it, as one
// smooth surface (a blob's facets).
constexpr float kCreaseCos = 0.5f;  // 60 degrees

// Normals from the mesh's own triangles: each corner's is the area-weighted sum over the faces
// around its vertex within the crease angle of its own face, and a vertex whose corners differ
// is split, one copy per normal (UVs are per corner already).
void CreaseNormals(TriangleMesh& mesh) {
  const std::size_t vertex_count = mesh.positions.size();
  std::vector<Vec3f> face(mesh.triangles.size());  // twice the area, along the normal
  std::vector<std::uint32_t> first(vertex_count + 1, 0);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& [a, b, c] = mesh.triangles[t];
    face[t] = Cross(mesh.positions[b] - mesh.positions[a], mesh.positions[c] - mesh.positions[a]);
    for (const std::uint32_t v : mesh.triangles[t]) ++first[v + 1];
  }
  for (std::size_t v = 0; v < vertex_count; ++v) first[v + 1] += first[v];
  std::vector<std::uint32_t> around(first.back()), fill(first.begin(), first.end() - 1);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (const std::uint32_t v : mesh.triangles[t])
      around[fill[v]++] = static_cast<std::uint32_t>(t);
  const auto unit = [](Vec3f n) {
    const float length = Length(n);
    return length > 0 ? n / length : Vec3f{0, 0, 0};
  };
  std::vector<Vec3f> positions, normals;
  std::vector<std::vector<std::uint32_t>> copies(vertex_count);  // each vertex's split copies
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Vec3f own = unit(face[t]);
    for (std::uint32_t& v : mesh.triangles[t]) {
      Vec3f sum{0, 0, 0};
      for (std::uint32_t k = first[v]; k < first[v + 1]; ++k)
        if (Dot(unit(face[around[k]]), own) >= kCreaseCos) sum += face[around[k]];
      const Vec3f n = unit(sum);
      std::uint32_t copy = UINT32_MAX;
      for (const std::uint32_t c : copies[v])
        if (Dot(normals[c], n) > 0.9999f) copy = c;
      if (copy == UINT32_MAX) {
        copy = static_cast<std::uint32_t>(positions.size());
        positions.push_back(mesh.positions[v]);
        normals.push_back(n);
        copies[v].push_back(copy);
      }
      v = copy;
    }
  }
  mesh.positions = std::move(positions);
  mesh.normals = std::move(normals);
}

}  // namespace

TriangleMesh SimplifyMesh(const TriangleMesh& mesh, const SimplifyOptions& options,
                          SimplifyReport* report) {
  SimplifyReport local;
  SimplifyReport& r = report ? *report : local;
  r = {};
  r.triangles_in = mesh.triangles.size();
  TriangleMesh out;
  out.materials = mesh.materials;
  if (mesh.triangles.empty()) return out;

  std::size_t welded_count = 0;
  const std::vector<std::uint32_t> remap = WeldByPosition(mesh, &welded_count);
  std::vector<Vec3f> welded(welded_count);
  meshopt_remapVertexBuffer(welded.data(), mesh.positions.data(), mesh.positions.size(),
                            sizeof(Vec3f), remap.data());
  const float scale = meshopt_simplifyScale(&welded[0].x, welded.size(), sizeof(Vec3f));

  // Each material gets its share of the target, at least one triangle.
  const std::vector<std::vector<std::uint32_t>> by_material = IndicesByMaterial(mesh, remap);
  std::vector<std::uint32_t> kept_first_vertex(welded_count, UINT32_MAX);  // welded -> original
  for (std::size_t v = 0; v < remap.size(); ++v)
    if (kept_first_vertex[remap[v]] == UINT32_MAX)
      kept_first_vertex[remap[v]] = static_cast<std::uint32_t>(v);
  std::vector<std::uint32_t> welded_to_out(welded_count, UINT32_MAX);
  for (std::size_t m = 0; m < by_material.size(); ++m) {
    const auto& indices = by_material[m];
    if (indices.empty()) continue;
    const double share =
        static_cast<double>(indices.size() / 3) / static_cast<double>(mesh.triangles.size());
    const auto target = std::max<std::size_t>(
        1, static_cast<std::size_t>(
               std::llround(share * static_cast<double>(options.target_triangles))));
    float error = 0;
    bool sloppy = false;
    const std::vector<std::uint32_t> kept =
        target * 3 >= indices.size() ? indices
        : options.target_error > 0
            ? SimplifyPasses(indices, welded, target, options.lock_border,
                             options.target_error / std::max(scale, 1e-30f), &error)
            : SimplifyIndices(indices, welded, target, options.lock_border, &error, &sloppy);
    r.relative_error = std::max(r.relative_error, error);
    r.sloppy_materials += sloppy;
    for (std::size_t i = 0; i + 2 < kept.size(); i += 3) {
      std::array<std::uint32_t, 3> tri;
      for (int c = 0; c < 3; ++c) {
        const std::uint32_t w = kept[i + static_cast<std::size_t>(c)];
        if (welded_to_out[w] == UINT32_MAX) {
          welded_to_out[w] = static_cast<std::uint32_t>(out.positions.size());
          const std::uint32_t original = kept_first_vertex[w];
          out.positions.push_back(mesh.positions[original]);
          if (!mesh.normals.empty()) out.normals.push_back(mesh.normals[original]);
        }
        tri[static_cast<std::size_t>(c)] = welded_to_out[w];
      }
      out.triangles.push_back(tri);
      out.triangle_materials.push_back(static_cast<std::uint32_t>(m));
    }
  }
  // UVs, one per corner as TriangleMesh keeps them: the first corner's of each kept vertex.
  if (!mesh.corner_uvs.empty()) {
    std::vector<Vec2f> vertex_uv(out.positions.size());
    std::vector<char> has_uv(welded_count, 0);
    std::vector<Vec2f> welded_uv(welded_count);
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
      for (int c = 0; c < 3; ++c) {
        const std::uint32_t w = remap[mesh.triangles[t][static_cast<std::size_t>(c)]];
        if (!has_uv[w])
          welded_uv[w] = mesh.corner_uvs[3 * t + static_cast<std::size_t>(c)], has_uv[w] = 1;
      }
    for (std::size_t w = 0; w < welded_count; ++w)
      if (welded_to_out[w] != UINT32_MAX) vertex_uv[welded_to_out[w]] = welded_uv[w];
    for (const auto& tri : out.triangles)
      for (const std::uint32_t v : tri) out.corner_uvs.push_back(vertex_uv[v]);
  }
  if (options.own_normals) CreaseNormals(out);
  r.triangles_out = out.triangles.size();
  r.error = r.relative_error * scale;
  return out;
}

}  // namespace svolod::baker
