#include "svolod/baker/material_eval.h"

#include <algorithm>

#include "svolod/baker/texture_cache.h"

namespace svolod::baker {

DisneyParams EvaluateMaterial(const Material& material, const Vec2f& uv, float footprint,
                              TextureCache* textures) {
  DisneyParams p = material.params;
  const MaterialTextures& t = material.textures;
  if (textures) {
    if (!t.base_color.empty()) {
      float rgb[3];
      textures->Lookup(t.base_color, uv[0], uv[1], footprint, 3, rgb, /*srgb_to_linear=*/true);
      for (int c = 0; c < 3; ++c) p.base_color[c] *= rgb[c];
    }
    if (!t.metallic_roughness.empty()) {  // glTF: G = roughness, B = metallic (factors multiply)
      float rgb[3];
      textures->Lookup(t.metallic_roughness, uv[0], uv[1], footprint, 3, rgb);
      p.roughness *= rgb[1];
      p.metallic *= rgb[2];
    }
    if (!t.roughness.empty())
      textures->Lookup(t.roughness, uv[0], uv[1], footprint, 1, &p.roughness);
    if (!t.metallic.empty()) textures->Lookup(t.metallic, uv[0], uv[1], footprint, 1, &p.metallic);
  }
  for (const format::DisneyScalar& s : format::kDisneyScalars) {
    float& v = format::Scalar(p, s);
    v = std::clamp(v, 0.0f, 1.0f);
  }
  return p;
}

}  // namespace svolod::baker
