// RefineToLimit: positions, UVs and n_shade on the limit surface, per base face with Bfr.
// TriangulateCage: the cage as it is.
#include <meshoptimizer.h>
#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/enumerable_thread_specific.h>
#include <oneapi/tbb/parallel_for.h>
#include <opensubdiv/bfr/refinerSurfaceFactory.h>
#include <opensubdiv/bfr/surface.h>
#include <opensubdiv/bfr/tessellation.h>

#include <cmath>
#include <limits>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>

#include "detail.h"
#include "svolod/baker/error.h"

namespace svolod::baker::tessellate_detail {

namespace Bfr = OpenSubdiv::Bfr;

namespace {

// Fan-triangulates face f with vertex indices fv (and UV indices fuv when given) into out.
template <class Indices>
void EmitFan(const Indices& fv, const Indices* fuv, const std::vector<Vec2f>& uv_values,
             TriangleMesh& out) {
  const int n = static_cast<int>(fv.size());
  for (int i = 1; i + 1 < n; ++i) {
    out.triangles.push_back({static_cast<std::uint32_t>(fv[0]), static_cast<std::uint32_t>(fv[i]),
                             static_cast<std::uint32_t>(fv[i + 1])});
    if (fuv)
      for (int c : {0, i, i + 1})
        out.corner_uvs.push_back(uv_values[static_cast<std::size_t>((*fuv)[c])]);
  }
}

// n_shade = normalize(cross(du, dv)) at every vertex. Far's and Bfr's tangents agree with
// counter-clockwise faces for interior, boundary, crease and corner vertices alike (checked on
// the test cages), but comparing with the area-weighted normal of the triangles around the vertex
// is cheap and guards both the sign and tangents that degenerate (then that normal is used).
std::vector<Vec3f> LimitNormals(const TriangleMesh& mesh, const std::vector<Vec3f>& du,
                                const std::vector<Vec3f>& dv) {
  const std::vector<Vec3f> polygon = AreaWeightedNormals(mesh.positions, mesh.triangles);
  std::vector<Vec3f> normals(mesh.positions.size());
  oneapi::tbb::parallel_for(oneapi::tbb::blocked_range<std::size_t>(0, normals.size()),
                            [&](const oneapi::tbb::blocked_range<std::size_t>& range) {
                              for (std::size_t i = range.begin(); i != range.end(); ++i) {
                                const Vec3f& a = du[i];
                                const Vec3f& b = dv[i];
                                Vec3f n = Cross(a, b);
                                const float len = Length(n);
                                const float scale = Length(a) * Length(b);
                                if (!(len > 1e-6f * scale) || !std::isfinite(len)) {
                                  n = Length(polygon[i]) > 0 ? polygon[i] : Vec3f{0, 0, 1};
                                } else {
                                  const float sign = Dot(n, polygon[i]) < 0 ? -1.0f : 1.0f;
                                  for (int k = 0; k < 3; ++k) n[k] *= sign / len;
                                }
                                normals[i] = n;
                              }
                            });
  return normals;
}

}  // namespace

// Level L > 0: each base face's limit surface (Bfr), evaluated on a uniform grid of 2^L segments
// per edge, which is the vertex set of L uniform refinements. Faces run in parallel with memory
// that scales with the output: Far's uniform refinement kept every level's full topology, several
// times the output's size, and ran on one thread.
// Points on base vertices and edges are shared between the faces around them (as in OpenSubdiv's
// Bfr tutorial 2.2): a base vertex keeps its index, the 2^L - 1 points of base edge e get
// indices V + e (2^L - 1) + j counted from the edge's lower-numbered vertex, and interior points
// follow, face by face. Each shared point is evaluated by the lowest-numbered face around it, so
// the arrays are the same whatever the thread count.
TriangleMesh RefineToLimit(const PolyMesh& cage, Refiner& r, int level) {
  using Factory = Bfr::RefinerSurfaceFactory<>;
  using Surface = Bfr::Surface<float>;
  const Far::TopologyRefiner& refiner = *r.refiner;
  const Far::TopologyLevel& base = refiner.GetLevel(0);
  const int rate = 1 << level;
  const auto edge_points = static_cast<std::uint64_t>(rate - 1);
  const int nf = base.GetNumFaces();
  const auto nv = static_cast<std::uint64_t>(base.GetNumVertices());
  const auto ne = static_cast<std::uint64_t>(base.GetNumEdges());
  Factory::Options factory_options;
  if (r.uvs) factory_options.SetDefaultFVarID(0);
  const Bfr::Tessellation::Options tess_options;  // triangles

  // Pass 1 (serial, cheap): which faces have a limit surface, where each face's interior points
  // and triangles go, and the face that evaluates each shared point.
  const Factory probe(refiner, factory_options);
  std::vector<std::uint64_t> interior_begin(static_cast<std::size_t>(nf) + 1, 0);
  std::vector<std::uint64_t> triangle_begin(static_cast<std::size_t>(nf) + 1, 0);
  std::vector<int> vertex_owner(nv, -1), edge_owner(ne, -1);
  std::vector<std::array<std::uint64_t, 2>> counts_by_size;  // (interior points, triangles)
  for (int f = 0; f < nf; ++f) {
    const auto uf = static_cast<std::size_t>(f);
    interior_begin[uf + 1] = interior_begin[uf];
    triangle_begin[uf + 1] = triangle_begin[uf];
    if (!probe.FaceHasLimitSurface(f)) continue;
    const Far::ConstIndexArray fv = base.GetFaceVertices(f);
    const Far::ConstIndexArray fe = base.GetFaceEdges(f);
    const auto size = static_cast<std::size_t>(fv.size());
    if (counts_by_size.size() <= size) counts_by_size.resize(size + 1, {0, 0});
    if (counts_by_size[size][1] == 0) {
      const Bfr::Tessellation t(Bfr::Parameterization(refiner.GetSchemeType(), fv.size()), rate,
                                tess_options);
      counts_by_size[size] = {static_cast<std::uint64_t>(t.GetNumInteriorCoords()),
                              static_cast<std::uint64_t>(t.GetNumFacets())};
    }
    interior_begin[uf + 1] += counts_by_size[size][0];
    triangle_begin[uf + 1] += counts_by_size[size][1];
    for (int i = 0; i < fv.size(); ++i) {
      if (vertex_owner[static_cast<std::size_t>(fv[i])] < 0)
        vertex_owner[static_cast<std::size_t>(fv[i])] = f;
      if (edge_owner[static_cast<std::size_t>(fe[i])] < 0)
        edge_owner[static_cast<std::size_t>(fe[i])] = f;
    }
  }
  const std::uint64_t interior_base = nv + ne * edge_points;
  const std::uint64_t points = interior_base + interior_begin.back();
  if (points > std::numeric_limits<std::uint32_t>::max())
    throw InputError(cage.source + ": subdivision level " + std::to_string(level) + " would make " +
                     std::to_string(points) + " vertices, too many");

  TriangleMesh out;
  out.positions.assign(points, Vec3f{0, 0, 0});
  std::vector<Vec3f> du(points, Vec3f{0, 0, 0}), dv(points, Vec3f{0, 0, 0});
  out.triangles.resize(triangle_begin.back());
  if (r.uvs) out.corner_uvs.resize(3 * out.triangles.size());
  if (!cage.face_materials.empty()) out.triangle_materials.resize(out.triangles.size());

  // Pass 2 (parallel over faces): evaluate, share, emit.
  struct Scratch {
    std::unique_ptr<Factory> factory;
    Surface position, uv;
    std::vector<float> coords, patch, uv_patch, uvs;
    std::vector<int> facets;
    std::vector<std::uint32_t> ids;
  };
  oneapi::tbb::enumerable_thread_specific<Scratch> scratch;
  const float* mesh_points = cage.positions.empty() ? nullptr : &cage.positions[0].x;
  const float* mesh_uvs = cage.uvs.empty() ? nullptr : &cage.uvs[0].x;
  oneapi::tbb::parallel_for(
      oneapi::tbb::blocked_range<int>(0, nf, 64),
      [&](const oneapi::tbb::blocked_range<int>& range) {
        Scratch& s = scratch.local();
        if (!s.factory) s.factory = std::make_unique<Factory>(refiner, factory_options);
        for (int f = range.begin(); f != range.end(); ++f) {
          const auto uf = static_cast<std::size_t>(f);
          if (triangle_begin[uf + 1] == triangle_begin[uf]) continue;  // no limit surface
          const bool ok = r.uvs ? s.factory->InitSurfaces(f, &s.position, &s.uv)
                                : s.factory->InitVertexSurface(f, &s.position);
          if (!ok || !s.position.IsValid())
            throw std::runtime_error(cage.source + ": OpenSubdiv found no limit surface for face " +
                                     std::to_string(f));
          const Bfr::Tessellation t(s.position.GetParameterization(), rate, tess_options);
          const int n = t.GetNumCoords();
          const int nb = t.GetNumBoundaryCoords();
          s.coords.resize(2 * static_cast<std::size_t>(n));
          t.GetCoords(s.coords.data());
          s.patch.resize(3 * static_cast<std::size_t>(s.position.GetNumPatchPoints()));
          s.position.PreparePatchPoints(mesh_points, 3, s.patch.data(), 3);
          auto evaluate = [&](int c, std::uint64_t id) {
            s.position.Evaluate(&s.coords[2 * static_cast<std::size_t>(c)], s.patch.data(), 3,
                                &out.positions[id].x, &du[id].x, &dv[id].x);
          };
          // The boundary comes first, corner i then the points of edge i towards corner i + 1.
          const Far::ConstIndexArray fv = base.GetFaceVertices(f);
          const Far::ConstIndexArray fe = base.GetFaceEdges(f);
          s.ids.resize(static_cast<std::size_t>(nb));
          int b = 0;
          for (int i = 0; i < fv.size(); ++i) {
            const auto v = static_cast<std::size_t>(fv[i]);
            s.ids[static_cast<std::size_t>(b)] = static_cast<std::uint32_t>(v);
            if (vertex_owner[v] == f) evaluate(b, v);
            ++b;
            const auto e = static_cast<std::uint64_t>(fe[i]);
            const bool ascending = fv[i] < fv[(i + 1) % fv.size()];
            for (std::uint64_t k = 0; k < edge_points; ++k, ++b) {
              const std::uint64_t id = nv + e * edge_points + (ascending ? k : edge_points - 1 - k);
              s.ids[static_cast<std::size_t>(b)] = static_cast<std::uint32_t>(id);
              if (edge_owner[e] == f) evaluate(b, id);
            }
          }
          const std::uint64_t interior = interior_base + interior_begin[uf];
          for (int c = nb; c < n; ++c) evaluate(c, interior + static_cast<std::uint64_t>(c - nb));

          s.facets.resize(3 * static_cast<std::size_t>(t.GetNumFacets()));
          t.GetFacets(s.facets.data());
          if (r.uvs) {
            s.uv_patch.resize(2 * static_cast<std::size_t>(s.uv.GetNumPatchPoints()));
            s.uv.PreparePatchPoints(mesh_uvs, 2, s.uv_patch.data(), 2);
            s.uvs.resize(2 * static_cast<std::size_t>(n));
            for (int c = 0; c < n; ++c)
              s.uv.Evaluate(&s.coords[2 * static_cast<std::size_t>(c)], s.uv_patch.data(), 2,
                            &s.uvs[2 * static_cast<std::size_t>(c)]);
          }
          const std::uint64_t first = triangle_begin[uf];
          for (std::size_t k = 0; 3 * k < s.facets.size(); ++k) {
            auto& tri = out.triangles[first + k];
            for (int corner = 0; corner < 3; ++corner) {
              const int c = s.facets[3 * k + static_cast<std::size_t>(corner)];
              tri[static_cast<std::size_t>(corner)] =
                  c < nb
                      ? s.ids[static_cast<std::size_t>(c)]
                      : static_cast<std::uint32_t>(interior + static_cast<std::uint64_t>(c - nb));
              if (r.uvs)
                out.corner_uvs[3 * (first + k) + static_cast<std::size_t>(corner)] = {
                    s.uvs[2 * static_cast<std::size_t>(c)],
                    s.uvs[2 * static_cast<std::size_t>(c) + 1]};
            }
            if (!cage.face_materials.empty())
              out.triangle_materials[first + k] = cage.face_materials[uf];
          }
        }
      });
  out.normals = LimitNormals(out, du, dv);
  if (out.triangles.empty()) return out;  // every face a hole
  // Vertices in the order triangles first use them (meshoptimizer's vertex fetch order): the
  // shared-point numbering above puts a triangle's corners in three distant ranges, and the
  // sampler's hit shading, which reads them, ran slower for it (bench_bake rays_vs_raw).
  std::vector<unsigned int> remap(out.positions.size());
  const std::size_t used = meshopt_optimizeVertexFetchRemap(
      remap.data(), out.triangles.front().data(), 3 * out.triangles.size(), out.positions.size());
  std::vector<Vec3f> reordered(used);
  meshopt_remapVertexBuffer(reordered.data(), out.positions.data(), out.positions.size(),
                            sizeof(Vec3f), remap.data());
  out.positions.swap(reordered);
  reordered.assign(used, Vec3f{});
  meshopt_remapVertexBuffer(reordered.data(), out.normals.data(), out.normals.size(), sizeof(Vec3f),
                            remap.data());
  out.normals.swap(reordered);
  meshopt_remapIndexBuffer(out.triangles.front().data(), out.triangles.front().data(),
                           3 * out.triangles.size(), remap.data());
  return out;
}

TriangleMesh TriangulateCage(const PolyMesh& cage) {
  TriangleMesh out;
  out.positions = cage.positions;
  const bool has_uvs = !cage.face_uvs.empty();
  // Sized exactly up front: at level 0 a dense scan's mesh is all the bake holds, and growing
  // its arrays by doubling held up to three times their size while they were copied.
  const std::size_t triangles = cage.face_vertices.size() - 2 * std::size_t{cage.face_count()};
  out.triangles.reserve(triangles);
  if (has_uvs) out.corner_uvs.reserve(3 * triangles);
  if (!cage.face_materials.empty()) out.triangle_materials.reserve(triangles);
  const std::span<const std::uint32_t> vertices(cage.face_vertices), uvs(cage.face_uvs);
  std::size_t start = 0;
  for (std::size_t f = 0; f < cage.face_count(); ++f) {
    const std::size_t n = cage.face_sizes[f];
    const auto fuv = has_uvs ? uvs.subspan(start, n) : std::span<const std::uint32_t>();
    const std::size_t before = out.triangles.size();
    EmitFan(vertices.subspan(start, n), has_uvs ? &fuv : nullptr, cage.uvs, out);
    if (!cage.face_materials.empty())
      out.triangle_materials.insert(out.triangle_materials.end(), out.triangles.size() - before,
                                    cage.face_materials[f]);
    start += n;
  }
  out.normals = AreaWeightedNormals(out.positions, out.triangles);
  for (Vec3f& n : out.normals)
    if (n[0] == 0 && n[1] == 0 && n[2] == 0) n = {0, 0, 1};
  return out;
}

}  // namespace svolod::baker::tessellate_detail
