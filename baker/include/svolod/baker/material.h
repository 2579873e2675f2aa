// The Disney BRDF parameters (Burley 2012) a bake filters (the paper's Section 5.2), and the
// materials that carry them: constants, optionally modulated by textures.
#pragma once

#include <cstdint>
#include <string>

#include "svolod/format/disney_params.h"

namespace svolod::baker {

// All eleven Disney parameters (format/disney_params.h, one definition for every stage).
using format::DisneyParams;

// Texture references of a material; empty paths mean "none". Paths are absolute or relative to
// the working directory (importers resolve them against the asset's directory).
struct MaterialTextures {
  std::string base_color;  // RGB, multiplies base_color (sRGB-encoded files are linearized)
  std::string roughness;   // scalar (first channel), replaces roughness
  std::string metallic;    // scalar (first channel), replaces metallic
  // glTF packs both in one texture: green = roughness, blue = metallic.
  std::string metallic_roughness;
  std::string normal;        // tangent-space normal map
  std::string displacement;  // scalar height, see Displacement
  std::string emission;      // RGB, multiplies Material::emission (sRGB-encoded files linearized)
  // Coverage, multiplies Material::alpha: the file's alpha channel (a file without one is
  // opaque), or with alpha_from_first_channel its first channel when it has no alpha channel
  // (MTL map_d masks are often greyscale). glTF takes baseColorTexture's alpha.
  std::string alpha;
  bool alpha_from_first_channel = false;
};

// How much of a surface is there (glTF alphaMode, MTL d and map_d), beyond the Disney BRDF:
// where a ray finds no coverage it passes through, for the bake's sampling rays and the path
// tracer's alike.
enum class AlphaMode : std::uint8_t {
  kOpaque,  // every ray hits (alpha is ignored)
  kMask,    // a ray hits where alpha >= alpha_cutoff: cut-out cards such as leaves
  kBlend,   // stochastic transparency: a ray hits with probability alpha
};

// Displacement along n_shade (the limit normal; at level 0 the area-weighted one): offset =
// scale * height(uv) + bias (object units).
struct Displacement {
  float scale = 1;
  float bias = 0;
};

struct Material {
  std::string name = "default";
  DisneyParams params;
  MaterialTextures textures;
  Displacement displacement;
  AlphaMode alpha_mode = AlphaMode::kOpaque;
  float alpha = 1;  // coverage in [0, 1] (glTF baseColorFactor's alpha, MTL d)
  float alpha_cutoff = 0.5f;
  // Radiance emitted, linear RGB, the same both ways (glTF emissiveFactor times
  // KHR_materials_emissive_strength). Never baked: a scene keeps emissive geometry as triangles
  // and makes it lights.
  float emission[3] = {0, 0, 0};
};

// True when rays may pass through some of the material's surface.
inline bool HasCoverage(const Material& m) {
  return m.alpha_mode != AlphaMode::kOpaque;
}

}  // namespace svolod::baker
