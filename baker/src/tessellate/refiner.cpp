// BuildRefiner: PolyMesh -> Far::TopologyDescriptor -> Far::TopologyRefiner (base level only).
#include "refiner.h"

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>
#include <opensubdiv/far/topologyDescriptor.h>

#include <algorithm>
#include <limits>
#include <string>

#include "svolod/baker/error.h"

namespace svolod::baker::tessellate_detail {

namespace {

std::uint64_t EdgeKey(std::uint32_t a, std::uint32_t b) {
  const std::uint64_t lo = std::min(a, b), hi = std::max(a, b);
  return lo << 32 | hi;
}

std::vector<int> ToInt(const std::vector<std::uint32_t>& v) {
  // ValidateCage has checked that every value fits in an int.
  std::vector<int> out(v.size());
  std::transform(v.begin(), v.end(), out.begin(),
                 [](std::uint32_t x) { return static_cast<int>(x); });
  return out;
}

}  // namespace

// A bucket sort by each edge's lower vertex instead of one sort of every half-edge's key: a
// bucket is a vertex's few higher neighbours, sorted and deduplicated on its own, in parallel.
// A global parallel sort of the 16.6M half-edges of a 5.5M-triangle scan was most of its
// level-0 tessellation. The offsets are 32-bit: the corners and indices are checked here, since
// the median edge length is also asked of cages ValidateCage has not seen.
UniqueEdges FindUniqueEdges(const PolyMesh& cage) {
  const std::size_t nv = cage.positions.size();
  auto for_each_edge = [&](auto&& edge) {
    std::size_t start = 0;
    for (std::uint32_t n : cage.face_sizes) {
      for (std::uint32_t i = 0; i < n; ++i) {
        const std::uint32_t a = cage.face_vertices[start + i];
        const std::uint32_t b = cage.face_vertices[start + (i + 1) % n];
        edge(std::min(a, b), std::max(a, b));
      }
      start += n;
    }
  };
  if (cage.face_vertices.size() >= std::numeric_limits<std::uint32_t>::max())
    throw InputError(cage.source + ": " + std::to_string(cage.face_vertices.size()) +
                     " face corners, more than 2^32");
  std::uint64_t corners = 0;
  for (const std::uint32_t n : cage.face_sizes) corners += n;
  if (corners != cage.face_vertices.size())
    throw InputError(cage.source + ": the face sizes add up to " + std::to_string(corners) +
                     " corners, not the " + std::to_string(cage.face_vertices.size()) + " given");
  UniqueEdges e;
  e.first.assign(nv + 1, 0);
  for_each_edge([&](std::uint32_t lo, std::uint32_t hi) {
    if (hi >= nv)
      throw InputError(cage.source + ": a face refers to vertex " + std::to_string(hi) + " of " +
                       std::to_string(nv));
    ++e.first[lo + 1];
  });
  for (std::size_t v = 0; v < nv; ++v) e.first[v + 1] += e.first[v];
  e.higher.resize(e.first[nv]);
  {
    std::vector<std::uint32_t> next(e.first.begin(), e.first.end() - 1);
    for_each_edge([&](std::uint32_t lo, std::uint32_t hi) { e.higher[next[lo]++] = hi; });
  }
  std::vector<std::uint32_t> unique(nv, 0);
  oneapi::tbb::parallel_for(oneapi::tbb::blocked_range<std::size_t>(0, nv), [&](const auto& range) {
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      const auto begin = e.higher.begin() + e.first[v];
      const auto end = e.higher.begin() + e.first[v + 1];
      std::sort(begin, end);
      unique[v] = static_cast<std::uint32_t>(std::unique(begin, end) - begin);
    }
  });
  // Each bucket's unique ends moved down over the duplicates before it, in vertex order.
  std::uint32_t kept = 0;
  for (std::size_t v = 0; v < nv; ++v) {
    const std::uint32_t from = e.first[v];
    e.first[v] = kept;
    std::copy_n(e.higher.begin() + from, unique[v], e.higher.begin() + kept);
    kept += unique[v];
  }
  e.first[nv] = kept;
  e.higher.resize(kept);
  return e;
}

std::vector<std::uint64_t> UniqueEdgeKeys(const PolyMesh& cage) {
  const UniqueEdges e = FindUniqueEdges(cage);
  std::vector<std::uint64_t> keys;
  keys.reserve(e.higher.size());
  for (std::size_t v = 0; v + 1 < e.first.size(); ++v)
    for (std::uint32_t k = e.first[v]; k < e.first[v + 1]; ++k)
      keys.push_back(std::uint64_t{v} << 32 | e.higher[k]);
  return keys;
}

Refiner BuildRefiner(const PolyMesh& cage) {
  Refiner out;
  out.loop = cage.all_triangles();
  out.uvs = !cage.face_uvs.empty();

  const std::vector<int> face_sizes = ToInt(cage.face_sizes);
  const std::vector<int> face_vertices = ToInt(cage.face_vertices);

  std::vector<int> crease_pairs;
  std::vector<float> crease_weights;
  if (!cage.creases.empty()) {
    const std::vector<std::uint64_t> edges = UniqueEdgeKeys(cage);
    for (const Crease& c : cage.creases) {
      if (c.v0 == c.v1 || !std::binary_search(edges.begin(), edges.end(), EdgeKey(c.v0, c.v1))) {
        ++out.dropped_creases;
        continue;
      }
      crease_pairs.push_back(static_cast<int>(c.v0));
      crease_pairs.push_back(static_cast<int>(c.v1));
      crease_weights.push_back(c.sharpness);
    }
  }
  std::vector<int> corner_vertices;
  std::vector<float> corner_weights;
  for (const Corner& c : cage.corners) {
    corner_vertices.push_back(static_cast<int>(c.v));
    corner_weights.push_back(c.sharpness);
  }
  const std::vector<int> face_uvs = ToInt(cage.face_uvs);

  Far::TopologyDescriptor desc;
  desc.numVertices = static_cast<int>(cage.positions.size());
  desc.numFaces = static_cast<int>(cage.face_count());
  desc.numVertsPerFace = face_sizes.data();
  desc.vertIndicesPerFace = face_vertices.data();
  desc.numCreases = static_cast<int>(crease_weights.size());
  desc.creaseVertexIndexPairs = crease_pairs.data();
  desc.creaseWeights = crease_weights.data();
  desc.numCorners = static_cast<int>(corner_weights.size());
  desc.cornerVertexIndices = corner_vertices.data();
  desc.cornerWeights = corner_weights.data();
  desc.isLeftHanded = false;  // counter-clockwise faces face the viewer
  Far::TopologyDescriptor::FVarChannel uv_channel;
  if (out.uvs) {
    uv_channel.numValues = static_cast<int>(cage.uvs.size());
    uv_channel.valueIndices = face_uvs.data();
    desc.numFVarChannels = 1;
    desc.fvarChannels = &uv_channel;
  }

  OpenSubdiv::Sdc::Options sdc;
  // The default (VTX_BOUNDARY_NONE) gives open meshes no limit surface at their boundary
  // (shared/notes/dependencies.md).
  sdc.SetVtxBoundaryInterpolation(OpenSubdiv::Sdc::Options::VTX_BOUNDARY_EDGE_ONLY);
  // UVs smooth like the positions, boundaries included: an affine UV chart stays affine.
  sdc.SetFVarLinearInterpolation(OpenSubdiv::Sdc::Options::FVAR_LINEAR_NONE);
  using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
  const Factory::Options options(
      out.loop ? OpenSubdiv::Sdc::SCHEME_LOOP : OpenSubdiv::Sdc::SCHEME_CATMARK, sdc);
  out.refiner.reset(Factory::Create(desc, options));
  if (!out.refiner)
    throw InputError(cage.source + ": OpenSubdiv rejected the subdivision topology");
  return out;
}

}  // namespace svolod::baker::tessellate_detail
