// A unidirectional path tracer over a RenderScene: pinhole or thin-lens camera rays with cones,
// the Disney BRDF built from each hit's (filtered) parameters with a normal drawn from the
// voxel's distribution at SVO hits (the paper's Section 5.3), next-event estimation of a sun, the
// environment (constant, or an importance-sampled HDR map) and emissive triangles, the last two
// with multiple importance sampling against the BRDF's own sampling (Veach 1997, the power
// heuristic with beta = 2), up to 8 bounces with Russian roulette.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <vector>

#include "svolod/runtime/camera.h"
#include "svolod/runtime/environment_map.h"
#include "svolod/runtime/math.h"
#include "svolod/runtime/render_scene.h"

namespace svolod::runtime {

// The pinhole rays of a camera through an image: the primary rays of the path tracer, the group
// view and the normal divergence, which therefore see the same pixels at the same footprint.
struct PinholeRays {
  PinholeRays(const Camera& camera, int width, int height);
  // The ray from the eye through image position (x, y), in pixels from the top left (a pixel's
  // centre is its index + 0.5), with the cone spread of one pixel's angle (Igehy's isotropic ray
  // differential).
  SceneRay Through(float x, float y) const;

  Vec3f eye, forward, right, up;
  float tan_half = 0, aspect = 1;
  float pixel_spread = 0;
  int width = 0, height = 0;
};

// The light from infinitely far away: a constant radiance, or a lat-long HDR map
// (environment_map.h for the mapping) times `intensity`, turned by `rotation_degrees` about +Y
// (right-handed: at 90 degrees what the map shows towards -Z is seen towards -X, and +Z towards
// +X). Copies share the map.
struct Environment {
  Vec3f radiance{1, 1, 1};  // without a map; ignored with one
  std::shared_ptr<const EnvironmentMap> map;
  float intensity = 1;
  float rotation_degrees = 0;

  Environment() = default;
  explicit Environment(Vec3f constant_radiance) : radiance(constant_radiance) {}
  static Environment Constant(Vec3f constant_radiance);
  // EnvironmentMap::Load's errors (std::runtime_error naming the file) pass through.
  static Environment FromFile(const std::filesystem::path& path, float map_intensity = 1,
                              float map_rotation_degrees = 0);

  bool IsBlack() const;  // no light at all: next-event estimation skips it
  // The radiance arriving along -direction, i.e. seen looking towards `direction` (unit).
  Vec3f Le(Vec3f direction) const;
  // Light sampling: the map's importance sampling, or the uniform sphere (pdf 1 / (4 pi)) for
  // the constant environment; u in [0, 1)^2. pdf 0: no sample.
  EnvironmentSample Sample(Vec2f u) const;
  float Pdf(Vec3f direction) const;  // the density of Sample, per steradian
};

// A distant sun: irradiance `irradiance` from direction `towards_sun` (no light when zero).
struct Sun {
  Vec3f towards_sun{0.3f, 1.0f, 0.4f};
  Vec3f irradiance{0, 0, 0};
};

struct RenderSettings {
  int width = 640, height = 480;
  int spp = 16;
  int max_bounces = 8;  // indirect bounces, as in the paper
  int roulette_start = 3;
  std::uint64_t seed = 0;
  bool footprint_lod = true;  // ray cones stop SVO traversal at the level they resolve
  // false: no next-event estimation of the environment and the emissive triangles, only the
  // BRDF's sampling finds them (unweighted). For tests of the MIS combination; the sun, a delta
  // light that BRDF sampling cannot hit, is always sampled.
  bool light_sampling = true;
};

struct RenderStats {
  std::uint64_t rays = 0;  // camera, bounce and shadow rays
  double render_s = 0;
};

struct Image {
  int width = 0, height = 0;
  std::vector<float> rgb;  // linear, row-major from the top
};

// How far along the facing n_geom a ray leaving `hit` starts (flipped: the ray came from the
// back of n_geom). Triangles: epsilon, a scene-relative offset. SVO hits: past their own slab
// (exit_offset, when hit from the front) plus a hundredth of the node, so that the next ray
// cannot re-enter the slab it leaves.
float SpawnOffset(const SceneHit& hit, bool flipped, float epsilon);

// The start of a ray leaving `hit` on the side of n_facing (n_geom turned towards the incoming
// ray; flipped: it was turned): the origin offset along n_facing by SpawnOffset, and
// leaves_surface set for an SVO hit. The caller sets the direction, tmax and the cone.
SceneRay SpawnRay(const SceneHit& hit, Vec3f n_facing, bool flipped, float epsilon);

// Ray cones (footprint LOD): what a scattering event adds to the spread, in radians. A diffuse
// bounce widens the cone by kDiffuseBounceSpread (glossy lobes by that times roughness^2); a
// shadow ray to a light gets kShadowRaySpread. A heuristic in the spirit of ray differentials for
// BSDF sampling (Igehy 1999; Amanatides 1984).
inline constexpr float kDiffuseBounceSpread = 0.5f;
inline constexpr float kShadowRaySpread = 0.05f;

// progress: fraction of tiles done, called serialized from worker threads.
Image RenderImage(const RenderScene& scene, const Camera& camera, const Environment& environment,
                  const Sun& sun, const RenderSettings& settings, RenderStats* stats = nullptr,
                  const std::function<void(double)>& progress = {});

}  // namespace svolod::runtime
