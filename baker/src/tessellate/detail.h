// Internal to tessellate/: the stages Tessellate chains, each in its own file.
#pragma once

#include <string>
#include <vector>

#include "refiner.h"
#include "svolod/baker/mesh.h"

namespace svolod::baker {
class TextureCache;
}

namespace svolod::baker::tessellate_detail {

// normals.cpp: per-vertex sums of the triangles' cross products (area-weighted normals),
// normalized; zero where they cancel or no triangle uses the vertex. Serial, in triangle order,
// so the sums are the same on every run.
std::vector<Vec3f> AreaWeightedNormals(const std::vector<Vec3f>& positions,
                                       const std::vector<std::array<std::uint32_t, 3>>& triangles);

// limit_surface.cpp: the limit surface of every base face of r on a uniform grid of 2^level
// segments per edge (Bfr), triangulated, with limit positions, UVs and normals n_shade; points
// on base vertices and edges are shared. Level 1 and up (level 0 is TriangulateCage).
// triangle_materials follow the base faces when the cage has face_materials.
TriangleMesh RefineToLimit(const PolyMesh& cage, Refiner& r, int level);

// limit_surface.cpp: the cage itself, fan-triangulated, with area-weighted normals (level 0, and
// cages OpenSubdiv should not subdivide).
TriangleMesh TriangulateCage(const PolyMesh& cage);

// displace.cpp: moves the vertices of displacement-textured triangles along mesh.normals and
// recomputes their n_shade from the displaced triangles (see tessellate.h). mesh.materials must
// be set. Appends notes to *warning.
void Displace(const std::string& source, TriangleMesh& mesh, TextureCache* textures,
              std::string* warning);

// tessellate.cpp helper, exposed for reuse: appends "; "-separated notes.
void AppendWarning(std::string* warning, const std::string& note);

}  // namespace svolod::baker::tessellate_detail
