#include "svolod/baker/write_obj.h"

#include <cstdio>
#include <filesystem>

namespace svolod::baker {
namespace {

void Append(std::string& out, const char* format, auto... values) {
  char line[256];
  const int n = std::snprintf(line, sizeof line, format, values...);
  if (n > 0) out.append(line, static_cast<std::size_t>(std::min<int>(n, sizeof line - 1)));
}

// Absolute: the importers resolve a map's path against the MTL's own folder, which is not the
// folder the source's paths were relative to.
void AppendMap(std::string& out, const char* key, const std::string& file) {
  if (!file.empty())
    out +=
        std::string(key) + " " + std::filesystem::absolute(file).lexically_normal().string() + "\n";
}

}  // namespace

std::string ObjText(const TriangleMesh& mesh, const std::string& mtl_file) {
  std::string out = "# svolod lowpoly: " + std::to_string(mesh.triangles.size()) + " triangles\n";
  out += "mtllib " + mtl_file + "\n";
  for (const Vec3f& p : mesh.positions) Append(out, "v %.9g %.9g %.9g\n", p[0], p[1], p[2]);
  const bool normals = mesh.normals.size() == mesh.positions.size();
  if (normals)
    for (const Vec3f& n : mesh.normals) Append(out, "vn %.6g %.6g %.6g\n", n[0], n[1], n[2]);
  const bool uvs = mesh.corner_uvs.size() == 3 * mesh.triangles.size();
  if (uvs)
    for (const Vec2f& uv : mesh.corner_uvs) Append(out, "vt %.9g %.9g\n", uv[0], uv[1]);
  for (std::size_t m = 0; m < std::max<std::size_t>(1, mesh.materials.size()); ++m) {
    bool named = false;
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
      const std::uint32_t material =
          mesh.triangle_materials.empty() ? 0 : mesh.triangle_materials[t];
      if (material != m) continue;
      if (!named) {
        out += "usemtl " + (m < mesh.materials.size() ? mesh.materials[m].name : "default") + "\n";
        named = true;
      }
      out += "f";
      for (int c = 0; c < 3; ++c) {
        const std::size_t v = mesh.triangles[t][static_cast<std::size_t>(c)] + 1;
        const std::size_t corner = 3 * t + static_cast<std::size_t>(c) + 1;
        if (uvs && normals)
          Append(out, " %zu/%zu/%zu", v, corner, v);
        else if (uvs)
          Append(out, " %zu/%zu", v, corner);
        else if (normals)
          Append(out, " %zu//%zu", v, v);
        else
          Append(out, " %zu", v);
      }
      out += "\n";
    }
  }
  return out;
}

std::string MtlText(const std::vector<Material>& materials) {
  std::string out = "# svolod lowpoly materials\n";
  for (const Material& m : materials) {
    const DisneyParams& p = m.params;
    out += "newmtl " + m.name + "\n";
    Append(out, "Kd %.6g %.6g %.6g\n", p.base_color[0], p.base_color[1], p.base_color[2]);
    Append(out, "Ks %.6g %.6g %.6g\n", p.specular, p.specular, p.specular);
    Append(out, "Pr %.6g\nPm %.6g\nPs %.6g\nPc %.6g\nPcr %.6g\naniso %.6g\n", p.roughness,
           p.metallic, p.sheen, p.clearcoat, 1.0f - p.clearcoat_gloss, p.anisotropic);
    if (m.alpha_mode != AlphaMode::kOpaque) Append(out, "d %.6g\n", m.alpha);
    if (m.emission[0] > 0 || m.emission[1] > 0 || m.emission[2] > 0)
      Append(out, "Ke %.6g %.6g %.6g\n", m.emission[0], m.emission[1], m.emission[2]);
    AppendMap(out, "map_Kd", m.textures.base_color);
    AppendMap(out, "map_Pr", m.textures.roughness);
    AppendMap(out, "map_Pm", m.textures.metallic);
    AppendMap(out, "norm", m.textures.normal);
    AppendMap(out, "map_Ke", m.textures.emission);
    AppendMap(out, "map_d", m.textures.alpha);
  }
  return out;
}

}  // namespace svolod::baker
