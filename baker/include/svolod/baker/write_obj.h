// A TriangleMesh as Wavefront OBJ text with its materials as MTL, for the low-poly LOD (svolod
// lowpoly): what the importers read back (import_openmesh.cpp, mtl.cpp), so that the result
// renders and bakes like any other mesh.
#pragma once

#include <string>

#include "svolod/baker/mesh.h"

namespace svolod::baker {

// v, vn (when the mesh has normals), vt (when it has UVs), then the faces grouped by material,
// one usemtl each, after "mtllib mtl_file".
std::string ObjText(const TriangleMesh& mesh, const std::string& mtl_file);

// newmtl per material: Kd, Ks, Pr, Pm, Ps, Pc, Pcr, aniso, d, Ke and the texture maps MTL can
// name (map_Kd, map_Pr, map_Pm, norm, map_Ke, map_d), as absolute paths. Not in MTL, so not
// written: subsurface, specular and sheen tints, glTF's packed metallic-roughness texture, and
// displacement (the mesh is the displaced surface already).
std::string MtlText(const std::vector<Material>& materials);

}  // namespace svolod::baker
