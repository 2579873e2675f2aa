// BuildRefiner: PolyMesh -> Far::TopologyDescriptor -> Far::TopologyRefiner (base level only).
#include "refiner.h"

#include <oneapi/tbb/parallel_sort.h>
#include <opensubdiv/far/topologyDescriptor.h>

#include <algorithm>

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

std::vector<std::uint64_t> UniqueEdgeKeys(const PolyMesh& cage) {
  std::vector<std::uint64_t> keys;
  keys.reserve(cage.face_vertices.size());
  std::size_t start = 0;
  for (std::uint32_t n : cage.face_sizes) {
    for (std::uint32_t i = 0; i < n; ++i)
      keys.push_back(
          EdgeKey(cage.face_vertices[start + i], cage.face_vertices[start + (i + 1) % n]));
    start += n;
  }
  oneapi::tbb::parallel_sort(keys.begin(), keys.end());  // 3.3M keys for a 1.1M-triangle scan
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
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
