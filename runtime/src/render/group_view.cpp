#include "svolod/runtime/group_view.h"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace svolod::runtime {

namespace {
constexpr int kStripePixels = 3;  // the low-poly hatching's stripe width
}  // namespace

Vec3f GroupColour(int index) {
  // Hues 137.5 degrees apart never repeat and stay apart for neighbours; value and saturation
  // kept high so no group reads as the grey of the triangles.
  const float hue = std::fmod(static_cast<float>(index) * 137.508f + 20.0f, 360.0f) / 60.0f;
  const float s = 0.75f, v = 0.95f;
  const float c = v * s, x = c * (1 - std::abs(std::fmod(hue, 2.0f) - 1));
  Vec3f rgb;
  switch (static_cast<int>(hue)) {
    case 0:
      rgb = {c, x, 0};
      break;
    case 1:
      rgb = {x, c, 0};
      break;
    case 2:
      rgb = {0, c, x};
      break;
    case 3:
      rgb = {0, x, c};
      break;
    case 4:
      rgb = {x, 0, c};
      break;
    default:
      rgb = {c, 0, x};
      break;
  }
  const float m = v - c;
  return rgb + Vec3f{m, m, m};
}

Image RenderGroupView(const RenderScene& scene, const Camera& camera, int width, int height,
                      int spp) {
  Image image;
  image.width = width;
  image.height = height;
  image.rgb.assign(static_cast<std::size_t>(width) * height * 3, 0.0f);
  const PinholeRays pinhole(camera, width, height);
  const int n = std::max(1, static_cast<int>(std::lround(std::sqrt(static_cast<float>(spp)))));
  oneapi::tbb::parallel_for(0, height, [&](int py) {
    for (int px = 0; px < width; ++px) {
      Vec3f sum{0, 0, 0};
      for (int s = 0; s < n * n; ++s) {  // a stratified grid: deterministic, no noise to read
        const float jx = (static_cast<float>(s % n) + 0.5f) / static_cast<float>(n);
        const float jy = (static_cast<float>(s / n) + 0.5f) / static_cast<float>(n);
        const SceneRay ray =
            pinhole.Through(static_cast<float>(px) + jx, static_cast<float>(py) + jy);
        const auto hit = scene.Intersect(ray);
        if (!hit) {
          sum += Vec3f{0.08f, 0.08f, 0.1f};
          continue;
        }
        const float shade = 0.25f + 0.75f * std::abs(Dot(hit->n_geom, ray.direction));
        Vec3f colour{0.55f, 0.55f, 0.55f};
        if (hit->svo) {
          colour = GroupColour(hit->svo_index);
        } else if (hit->lowpoly_index >= 0) {
          const bool stripe = ((px + py) / kStripePixels) % 2 != 0;
          colour = GroupColour(hit->lowpoly_index) * (stripe ? 0.3f : 1.0f);
        }
        sum += colour * shade;
      }
      float* out = &image.rgb[3 * (static_cast<std::size_t>(py) * width + px)];
      const float inv = 1.0f / static_cast<float>(n * n);
      out[0] = sum.x * inv, out[1] = sum.y * inv, out[2] = sum.z * inv;
    }
  });
  return image;
}

}  // namespace svolod::runtime
