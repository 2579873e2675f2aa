// Internal to tessellate/: the OpenSubdiv Far refiner of a validated cage, and cage edges.
#pragma once

#include <opensubdiv/far/topologyRefiner.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "svolod/baker/mesh.h"
#include "svolod/baker/tessellate.h"

namespace svolod::baker::tessellate_detail {

namespace Far = OpenSubdiv::Far;

// The cage's unique undirected edges, grouped by their lower vertex: vertex v's edges end at
// higher[first[v]] to higher[first[v + 1] - 1], ascending.
struct UniqueEdges {
  std::vector<std::uint32_t> first;   // one per vertex, and one past the last
  std::vector<std::uint32_t> higher;  // one per edge
};
UniqueEdges FindUniqueEdges(const PolyMesh& cage);

// The same edges as (min << 32 | max) keys, sorted ascending.
std::vector<std::uint64_t> UniqueEdgeKeys(const PolyMesh& cage);

struct Refiner {
  std::unique_ptr<Far::TopologyRefiner> refiner;
  bool loop = false;                // Loop (all triangles) rather than Catmull-Clark
  bool uvs = false;                 // face-varying channel 0 holds the UVs
  std::size_t dropped_creases = 0;  // creases naming two vertices that share no edge
};

// Builds the base level of a cage that passed ValidateCage (it must have: OpenSubdiv reads
// indices unchecked). Creases that are not edges of the cage are dropped and counted, so that
// OpenSubdiv does not print about them. Throws InputError if OpenSubdiv rejects the topology.
Refiner BuildRefiner(const PolyMesh& cage);

// OpenSubdiv's verdict on a base level: non-manifold edges, and non-manifold vertices that
// faces use (OpenSubdiv also flags unused vertices, which are harmless).
NonManifoldCount CountNonManifold(const Far::TopologyLevel& base);

}  // namespace svolod::baker::tessellate_detail
