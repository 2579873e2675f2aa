// The low-poly LOD a user would pick instead of an SVO, and the baseline svolod is measured
// against: meshoptimizer's edge-collapse simplification (quadric error metrics, Garland and
// Heckbert 1997) of the tessellated, displaced surface, the one the renderer and the baker see.
#pragma once

#include <cstddef>
#include <cstdint>

#include "svolod/baker/mesh.h"

namespace svolod::baker {

struct SimplifyOptions {
  std::size_t target_triangles = 0;  // at least 1 per material that has triangles
  // Borders stay where they are: open edges, and the edges between materials, so that the faces
  // of each material still meet. Where that stalls a material above its target (a material of
  // small open pieces is all border), its borders slide along themselves for the rest, and a
  // border it shares with another material may then open: as sloppy simplification's did.
  bool lock_border = true;
  // With a positive bound (object units): simplify no further than meshoptimizer's error estimate
  // allows, down to target_triangles at most (0: as far as the bound allows), with no sloppy
  // fallback, whose error is not bounded. The hybrid LOD (scene/lowpoly_group.h) asks for the
  // fewest triangles within an error.
  float target_error = 0;
  // The result's normals from its own triangles (area-weighted, smooth across faces within 60
  // degrees and split at sharper edges) instead of the kept vertices' from the original surface:
  // a fine surface's normal at a vertex that now joins large flat triangles shades them as the
  // bump it was on, a dark or bright blotch the geometry does not have.
  bool own_normals = false;
};

struct SimplifyReport {
  std::size_t triangles_in = 0, triangles_out = 0;
  // meshoptimizer's result error: the largest over the materials and their passes (each
  // measured from the pass's input, so a lower bound of the distance from the original),
  // relative to the mesh's extent (meshopt_simplifyScale), and the same in object units.
  float relative_error = 0;
  float error = 0;
  // Materials where meshopt_simplify stalled above the target, borders free included
  // (topology), and meshopt_simplifySloppy took them the rest of the way.
  std::size_t sloppy_materials = 0;
};

// Welds the vertices by position, simplifies each material's triangles to its share of the
// target, and keeps each face's material. Simplification only removes vertices, so the kept
// ones keep their normals; UVs are per vertex of the weld (the first corner's), so UV seams
// inside a material are not kept.
TriangleMesh SimplifyMesh(const TriangleMesh& mesh, const SimplifyOptions& options,
                          SimplifyReport* report = nullptr);

}  // namespace svolod::baker
