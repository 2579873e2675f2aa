// A material's Disney parameters at one surface point: constants modulated by filtered texture
// lookups (the paper's Section 5.2 averages these per voxel).
#pragma once

#include "svolod/baker/material.h"
#include "svolod/baker/mesh.h"

namespace svolod::baker {

class TextureCache;

// footprint: the UV-space width the lookup filters over. textures may be null when the material
// has none. Results are clamped to the parameters' ranges ([0, 1]).
DisneyParams EvaluateMaterial(const Material& material, const Vec2f& uv, float footprint,
                              TextureCache* textures);

}  // namespace svolod::baker
