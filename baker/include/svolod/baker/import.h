// Reading the bake's input: polygon meshes (OBJ, PLY, OFF, STL, Draco, glTF 2.0) into a PolyMesh
// cage, and material files that override or complete the materials the mesh file carries.
// Every function throws InputError("<path>: <problem>", one line) on input it cannot use.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "svolod/baker/material.h"
#include "svolod/baker/mesh.h"

namespace svolod::baker {

// Reads a mesh, choosing the reader by the file extension (case-insensitive):
//
//   .obj .ply .off .stl  OpenMesh (polygons kept as they are: quads and n-gons are the subdivision
//                        cage, so nothing is triangulated). OBJ files are also scanned for what
//                        OpenMesh ignores: OpenSubdiv's `t crease N/1/0 v0 v1 ... s` and
//                        `t corner N/1/0 v ... s` tags (0-based vertex indices, as in OpenSubdiv's
//                        regression shapes; N/2 edges resp. N corners, one sharpness or one each),
//                        `usemtl` per face and `mtllib` (see "MTL" below). Faces OpenMesh cannot
//                        stitch (a third face on an edge) are kept with vertices of their own, as
//                        OpenMesh does; faces with fewer than 3 distinct vertices are dropped.
//   .drc                 Draco bitstream (any version Draco 1.5 decodes, legacy v1.1 included):
//                        POSITION and TEX_COORD. A point cloud is refused: svolod bakes surfaces.
//   .gltf .glb           glTF 2.0 via tinygltf: every TRIANGLES primitive of the default scene
//                        (scene 0 when none is marked), node transforms (TRS or matrix) applied,
//                        flattened into one mesh; KHR_draco_mesh_compression primitives are decoded
//                        with Draco. glTF splits vertices wherever any attribute differs; positions
//                        that are bitwise equal within one primitive are merged again so the cage
//                        is connected (UVs stay face-varying). Triangles with a repeated vertex
//                        (after that merge) are dropped here and for .drc, with a note.
//
// UVs follow OBJ: v points up, (0, 0) is the image's bottom-left. glTF's v points down, so glTF
// (and Draco-in-glTF) UVs are stored as (u, 1 - v). Texture paths are resolved against the asset's
// directory; images embedded in a glTF (buffer views, data URIs) are skipped with a note on
// stderr, since TextureCache reads files.
//
// MTL (Wavefront, with the "PBR extension" of Exocortex / tinyobjloader) to Disney (Burley 2012):
//   Kd -> base_color              Ks -> specular = mean(Ks) (0.5 is the usual dielectric, F0 4%)
//   Pr -> roughness               without Pr, Ns via Blinn-Phong <-> microfacet (Walter et al.
//                                 2007): alpha = sqrt(2 / (Ns + 2)), and Disney's alpha = r^2 gives
//                                 roughness = sqrt(alpha)
//   Pm -> metallic   Ps -> sheen   Pc -> clearcoat   Pcr -> clearcoat_gloss = 1 - Pcr
//   aniso -> anisotropic           Ke -> emission (radiance), map_Ke -> textures.emission
//   d -> alpha, Tr -> alpha = 1 - Tr: d < 1 draws the surface stochastically (AlphaMode kBlend)
//   map_d -> textures.alpha (its alpha channel, else its first), a cut-out mask at 0.5 (kMask)
//   map_Kd -> textures.base_color  map_Pr -> textures.roughness  map_Pm -> textures.metallic
//   norm / map_Kn -> textures.normal
//   disp, else map_Bump / bump -> textures.displacement (height), `-bm s` -> displacement.scale
// Values are clamped to [0, 1] (Ke to >= 0); other keys (Ka, Ni, illum, ...) are ignored. A
// material named by `usemtl` but missing from the MTL files becomes a default material of that
// name, so a material file (LoadMaterialFile) can still supply it.
//
// glTF metallic-roughness to Disney: baseColorFactor (linear RGB) -> base_color, metallicFactor ->
// metallic, roughnessFactor -> roughness, specular 0.5 (glTF's fixed F0 of 4%);
// baseColorTexture -> textures.base_color, metallicRoughnessTexture -> textures.metallic_roughness
// (G = roughness, B = metallic), normalTexture -> textures.normal; emissiveFactor times
// KHR_materials_emissive_strength -> emission, emissiveTexture -> textures.emission;
// alphaMode MASK (alphaCutoff) and BLEND -> alpha_mode, baseColorFactor's alpha -> alpha, the
// baseColorTexture's alpha channel -> textures.alpha. doubleSided is not needed: svolod shades
// and intersects both sides of every surface (a single-sided sheet seen from behind is not
// culled, and a single-sided wall does not let light through).
PolyMesh ImportMesh(const std::filesystem::path& path);

// A glTF 2.0 file as a scene rather than one mesh: every glTF mesh as its own cage in its own
// object space (the conversions of ImportMesh, materials per mesh), and the node hierarchy that
// instances them, so that a scene loader keeps instances and the logical hierarchy.
struct GltfNode {
  std::string name;
  std::array<double, 16> matrix{};  // local transform, column-major as glTF stores it
  int mesh = -1;                    // into GltfScene::meshes
  int camera = -1;                  // into GltfScene::cameras
  std::vector<int> children;
};
struct GltfCamera {
  std::string name;
  bool perspective = true;
  double yfov = 0.8;        // radians
  double aspect_ratio = 0;  // 0: not given
};
struct GltfScene {
  std::vector<PolyMesh> meshes;
  std::vector<GltfNode> nodes;
  std::vector<int> roots;  // the default scene's nodes (scene 0 when none is marked)
  std::vector<GltfCamera> cameras;
  std::vector<std::string> warnings;
};
GltfScene ImportGltfScene(const std::filesystem::path& path);

// Reads a JSON material file:
//   {"materials": [{"name": "skin", "base_color": [r, g, b], "metallic": m, "subsurface": s,
//     "specular": s, "specular_tint": t, "roughness": r, "anisotropic": a, "sheen": s,
//     "sheen_tint": t, "clearcoat": c, "clearcoat_gloss": g,
//     "textures": {"base_color": "a.png", "roughness": "...", "metallic": "...",
//                  "metallic_roughness": "...", "normal": "...", "displacement": "..."},
//     "displacement": {"scale": s, "bias": b}}]}
// Every key is optional except "materials"; missing ones keep the defaults of material.h (name
// "default"). Unknown keys are an error naming the key, so a typo never passes silently; so are
// parameters outside [0, 1], non-finite displacement values and two materials of one name.
// Texture paths are relative to the JSON file's directory.
std::vector<Material> LoadMaterialFile(const std::filesystem::path& json_path);

// One entry of a material file's "materials" array, given as JSON text (scene files embed the
// same objects): the same keys and checks; texture paths are relative to `file`'s directory and
// errors name `file` and `where` (e.g. "materials[3]").
Material ParseMaterialJson(const std::string& json_object, const std::filesystem::path& file,
                           const std::string& where);

// Replaces the mesh's materials by the file's entries of the same name (the whole material:
// parameters, textures and displacement). A file of exactly one material whose name matches no
// material of the mesh applies it to every face (the mesh then has that one material), which is
// how a material is given to a PLY or STL scan. Any other entry that matches no material of the
// mesh is an InputError naming the entry and mesh.source, since it would silently do nothing.
void ApplyMaterials(PolyMesh& mesh, const std::vector<Material>& materials);

}  // namespace svolod::baker
