// The meshes a bake works on: the imported cage (polygons, face-varying UVs, creases, materials)
// and the triangle mesh that tessellation makes of it. Plain arrays, as in meshoptimizer.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "svolod/baker/material.h"
#include "svolod/math/vecmath.h"

namespace svolod::baker {

// A sharp edge or vertex for subdivision (OpenSubdiv's "t crease" / "t corner" OBJ tags).
struct Crease {
  std::uint32_t v0 = 0, v1 = 0;
  float sharpness = 0;
};
struct Corner {
  std::uint32_t v = 0;
  float sharpness = 0;
};

// An imported polygon mesh: the subdivision cage.
struct PolyMesh {
  std::string source;                        // file it came from, for messages
  std::vector<Vec3f> positions;              // one per vertex
  std::vector<std::uint32_t> face_sizes;     // vertices per face (3 or more)
  std::vector<std::uint32_t> face_vertices;  // indices into positions, concatenated per face
  // Face-varying UVs: a value table and one index per face corner (empty: no UVs).
  std::vector<Vec2f> uvs;
  std::vector<std::uint32_t> face_uvs;
  std::vector<std::uint32_t> face_materials;  // one per face into materials (empty: all 0)
  std::vector<Material> materials;            // at least one
  std::vector<Crease> creases;
  std::vector<Corner> corners;
  // What the importer repaired or skipped, one line each ("path: what"), for the bake's log.
  std::vector<std::string> warnings;
  std::size_t face_count() const { return face_sizes.size(); }
  bool all_triangles() const;
};

// The tessellated, displaced mesh that sampling casts rays at.
struct TriangleMesh {
  std::vector<Vec3f> positions;
  std::vector<Vec3f> normals;  // shading normal n_shade per vertex (empty: use n_geom)
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<Vec2f> corner_uvs;                  // 3 per triangle, face-varying (empty: no UVs)
  std::vector<std::uint32_t> triangle_materials;  // one per triangle (empty: all 0)
  std::vector<Material> materials;                // at least one
};

Box3f ComputeBounds(const std::vector<Vec3f>& positions);

}  // namespace svolod::baker
