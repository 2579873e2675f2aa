// The diagnostic view of the middle rows of the paper's Figures 6 and 8: every SVO in its own
// colour, every low-poly of the hybrid selection in its own colour hatched with dark diagonal
// stripes, triangle geometry in grey, shaded by the cosine to the eye so that shapes read. It
// shows which groups the LOD selection made, as which kind, and what stayed triangles.
#pragma once

#include "svolod/runtime/path_tracer.h"
#include "svolod/runtime/render_scene.h"

namespace svolod::runtime {

// A fixed, well-separated palette (golden-angle hues); index i of AddSvo's order.
Vec3f GroupColour(int index);

// Primary rays only, `spp` jittered samples per pixel, footprint LOD on.
Image RenderGroupView(const RenderScene& scene, const Camera& camera, int width, int height,
                      int spp = 4);

}  // namespace svolod::runtime
