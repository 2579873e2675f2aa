// Which triangles belong together: the connected components of a triangle mesh, and whether each
// is closed (every edge shared by an even number of its triangles). Coverage (sample.h's
// FirstHits) needs it: rays show what a voxel's content hides, but only the topology tells the
// front of a solid, behind which the inside goes on, from a leaf in front of another leaf.
#pragma once

#include <cstdint>
#include <vector>

#include "svolod/baker/mesh.h"

namespace svolod::baker {

// A triangle's component: an id (the low 30 bits, shared by the triangles of one component) and
// kOpenComponentBit where that component has an edge of its own alone (a boundary).
inline constexpr std::uint32_t kComponentIdMask = (1u << 30) - 1;
inline constexpr std::uint32_t kOpenComponentBit = 1u << 30;

// Per triangle. Vertices within 1e-6 of the largest coordinate's magnitude along each axis are one
// vertex (a mesh split at its UV or normal seams is still closed, and so is one whose seam's
// copies differ by rounding); degenerate edges do not count. Closedness is tested with a hash of
// every edge XORed per component, so an open component passes for closed only if its boundary
// edges' 64-bit hashes cancel, with probability about 2^-64. Meshes of 2^30 vertices or more
// share ids between components.
std::vector<std::uint32_t> MeshComponents(const TriangleMesh& mesh);

}  // namespace svolod::baker
