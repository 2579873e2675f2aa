// Tessellation and displacement: turning the imported cage into the triangle mesh that sampling
// casts rays at (the paper's Section 5 samples p, n_geom and n_shade on it; its ground truth in
// Section 5.3 is "the five times subdivided and displaced T-Rex model").
// Uniform subdivision with OpenSubdiv Far (Catmull-Clark, or Loop for all-triangle cages) to
// the level the voxel resolution needs, positions and shading normals n_shade on the limit
// surface (at level 0 the cage as it is), then displacement along n_shade. Plain functions over
// plain arrays.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "svolod/baker/mesh.h"

namespace svolod::baker {

class TextureCache;

// Checks everything OpenSubdiv would otherwise read out of bounds (an out-of-range index is
// undefined behaviour in Far::TopologyRefinerFactory, shared/notes/dependencies.md), so it runs
// before any refiner is built. Throws InputError("<cage.source>: <problem>") for: no faces, a
// face with fewer than 3 vertices, face_vertices not matching the sum of face_sizes, a vertex
// index out of range, face_uvs present but of the wrong size or out of range, face_materials of
// the wrong size or out of range, no materials, a crease or corner index out of range, a
// negative or non-finite sharpness, a non-finite position or UV, more vertices or face corners
// than OpenSubdiv's int indices address. Empty face_uvs means "no UVs" (uvs is then ignored).
void ValidateCage(const PolyMesh& cage);

// Non-manifold parts of the cage's base level, as OpenSubdiv sees them
// (Far::TopologyLevel::IsEdgeNonManifold / IsVertexNonManifold): edges with three or more faces,
// with two faces of opposite winding or with the same vertex at both ends (a face repeating a
// vertex), bowtie vertices (two fans of faces meeting at one vertex) and the vertices of such
// edges. OpenSubdiv accepts them silently (shared/notes/dependencies.md) and subdivides them with
// ad-hoc sharpening, which a bake should not trust blindly. Vertices no face uses, which
// OpenSubdiv also flags, are not counted: they are harmless and dropped from the output.
struct NonManifoldCount {
  std::size_t edges = 0;
  std::size_t vertices = 0;
  bool any() const { return edges != 0 || vertices != 0; }
};
// Validates the cage (ValidateCage) first, then builds the base level only.
NonManifoldCount CountNonManifold(const PolyMesh& cage);

// The most vertices a face may have to be subdivided (Tessellate): OpenSubdiv's limit evaluation
// of larger ones is slow and, past a few thousand, crashes.
inline constexpr std::uint32_t kMaxSubdivFaceSize = 64;

struct TessellateOptions {
  int level = -1;                  // uniform subdivision level; -1: ChooseSubdivLevel
  float target_edge_length = 0;    // for level -1 (object units), must then be positive
  int max_level = 6;               // cap for both (each level quadruples the triangles); <= 15
  bool allow_nonmanifold = false;  // non-manifold cage: output it untessellated, not an error
};

struct TessellateReport {
  int level = 0;               // the level used (0 when untessellated)
  std::size_t triangles = 0;   // of the output mesh
  bool untessellated = false;  // the cage was output as it is (non-manifold, allowed)
  std::string warning;         // empty, or "; "-separated notes for the log
  const char* scheme = "";     // "catmull-clark", "loop" or "none" (the cage as it is)
};

// "Model no more than the bake needs": the level L at which the cage's median edge length,
// halved L times, is still at least target_edge_length, i.e. L = floor(log2(median / target))
// clamped to [0, max_level]; never finer than the target. The median of the unique edges, not
// the mean: a few long edges (a ground plane, a stretched cap) would pull the mean up and
// subdivide everything finer than the voxels resolve. The bake passes half a voxel,
// 0.5 * (largest bounding-box extent) / vres (the paper's Eq. 1-2 pick vres). Validates the
// cage; throws InputError for a non-positive or non-finite target.
int ChooseSubdivLevel(const PolyMesh& cage, float target_edge_length, int max_level);

// ChooseSubdivLevel's two steps, for a scene that chooses levels for thousands of instances of
// one cage: the lower median of the unique edge lengths (it sorts every edge; 0 for a cage with
// none), and the level for it and a positive, finite target.
double MedianEdgeLength(const PolyMesh& cage);
int SubdivLevelForEdge(double median_edge_length, float target_edge_length, int max_level);

// The triangles Tessellate makes of a manifold cage at `level` (Catmull-Clark, or Loop for an
// all-triangle cage), without tessellating: for statistics such as the triangles an SVO
// replaces, and for refusing sizes before the work.
std::uint64_t TessellatedTriangleCount(const PolyMesh& cage, int level);

// What TessellatedTriangleCount reads of a cage, for a scene that keeps these and not the cage.
struct CageFaceCounts {
  std::uint64_t faces = 0, corners = 0;  // face_sizes.size(), face_vertices.size()
  bool all_triangles = false;
};
CageFaceCounts CountCageFaces(const PolyMesh& cage);
std::uint64_t TessellatedTriangleCount(const CageFaceCounts& counts, int level);

// Subdivides the cage uniformly and displaces it:
// - Catmull-Clark, or Loop when every face is a triangle; boundaries VTX_BOUNDARY_EDGE_ONLY (the
//   default gives open meshes no surface); the cage's creases and corners as sharpness; UVs as
//   a face-varying channel with FVAR_LINEAR_NONE (smooth everywhere, boundaries like the
//   positions), so that a chart whose UVs are an affine map of the positions stays one (UV
//   seams are face-varying boundaries and stay continuous within each chart).
// - Positions, UVs and n_shade = normalize(cross(du, dv)) on the limit surface, evaluated per
//   base face (Bfr::Surface) on the grid of `level` uniform refinements (2^level segments per
//   edge) and triangulated by Bfr::Tessellation; points on shared vertices and edges are shared,
//   so the mesh is as connected as the cage. In parallel, with memory in proportion to the
//   output. n_shade is turned to agree with the triangles' winding (counter-clockwise seen from
//   the front) and replaced by the area-weighted triangle normal where the tangents degenerate.
// - Level 0, asked for or chosen, is the triangles as given: cage positions and UVs,
//   fan-triangulated, with area-weighted normals; no refiner is built, faces of any size and
//   non-manifold parts are kept as they are, report->scheme is "none".
// - Faces whose material has textures.displacement move along n_shade by
//   scale * height(uv) + bias (Material::displacement); a vertex takes its UV, material and
//   footprint from the first triangle (lowest index) that uses it; n_shade is then recomputed,
//   area-weighted, from the displaced triangles around every vertex of a displaced triangle.
//   Displacement textures need UVs (InputError otherwise); with textures == nullptr they are
//   skipped with a warning.
// - Quads split along the diagonal from their first vertex ((0,1,2), (0,2,3)), n-gons as fans
//   from their first vertex; winding kept. corner_uvs when the cage has UVs,
//   triangle_materials from the base face, materials copied. Unused vertices are dropped.
// - Above level 0, a face of more than kMaxSubdivFaceSize vertices throws InputError, and a
//   non-manifold cage throws InputError naming the counts unless allow_nonmanifold: then the
//   cage is output fan-triangulated with area-weighted normals (still displaced),
//   report->untessellated and report->warning set.
// Deterministic: the same cage and options give identical arrays whatever the thread count.
// report may be null.
TriangleMesh Tessellate(const PolyMesh& cage, const TessellateOptions& options,
                        TextureCache* textures, TessellateReport* report);

}  // namespace svolod::baker
