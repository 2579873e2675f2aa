#include "svolod/runtime/path_tracer.h"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>

#include "pcg32.h"
#include "svolod/runtime/disney_brdf.h"
#include "svolod/runtime/normal_distribution.h"

namespace svolod::runtime {

namespace {

float PowerHeuristic(float a, float b) {
  return a * a / (a * a + b * b);
}

Vec3f UniformSphere(Vec2f u) {
  const float z = 1 - 2 * u.x, r = std::sqrt(std::max(0.0f, 1 - z * z));
  const float phi = 2 * kPi * u.y;
  return {r * std::cos(phi), r * std::sin(phi), z};
}

// Shirley and Chiu's concentric square-to-disk map (1997; pbrt-v4's SampleUniformDiskConcentric,
// PBR 4th ed. Section A.5.1): uniform on the unit disk with little distortion of strata.
Vec2f SampleUniformDiskConcentric(Vec2f u) {
  const float x = 2 * u.x - 1, y = 2 * u.y - 1;
  if (x == 0 && y == 0) return {0, 0};
  float r, theta;
  if (std::abs(x) > std::abs(y)) {
    r = x;
    theta = 0.25f * kPi * (y / x);
  } else {
    r = y;
    theta = 0.5f * kPi - 0.25f * kPi * (x / y);
  }
  return {r * std::cos(theta), r * std::sin(theta)};
}

// The rotation of the map about +Y, right-handed: world = R(angle) map.
Vec3f RotateY(Vec3f d, float cos_a, float sin_a) {
  return {cos_a * d.x + sin_a * d.z, d.y, -sin_a * d.x + cos_a * d.z};
}

// Draws n_shade at an SVO hit (SampleHitNormal), with three uniforms for the Gauss and two for
// the others.
Vec3f SampleSvoNormal(const SceneHit& h, Pcg32& rng) {
  const Vec2f u = rng.Uniform2();
  return SampleHitNormal(
      h, {u.x, u.y, h.distribution == format::Distribution::kGauss ? rng.Uniform() : 0.0f});
}

// What the viewer sees of a voxel's normal distribution is its visible part: normals facing wo,
// weighted by their cosine with it (the visible normal distribution of microfacet theory,
// Heitz 2014). Drawing from the whole distribution and ending the path when the normal faces
// away (wo.z <= 0) darkens every SVO seen at an angle, the more the wider its distribution.
// Rejection sampling: a draw m (mirrored to the front, as the surface is two-sided) is kept
// with probability max(0, wo . m) <= 1; after two rejections (grazing views) the mean normal,
// which keeps the cost of a hit near one draw (more tries cost rays on every SVO hit).
Vec3f SampleVisibleSvoNormal(const SceneHit& h, Vec3f wo, Vec3f n_front, Pcg32& rng) {
  constexpr int kTries = 2;
  for (int i = 0; i < kTries; ++i) {
    Vec3f m = SampleSvoNormal(h, rng);
    if (Dot(m, n_front) < 0) m = -m;
    const float c = Dot(m, wo);
    if (c > 0 && rng.Uniform() < c) return m;
  }
  return n_front;
}

}  // namespace

Environment Environment::Constant(Vec3f constant_radiance) {
  return Environment(constant_radiance);
}

Environment Environment::FromFile(const std::filesystem::path& path, float map_intensity,
                                  float map_rotation_degrees) {
  Environment e;
  e.map = EnvironmentMap::Load(path);
  e.intensity = map_intensity;
  e.rotation_degrees = map_rotation_degrees;
  return e;
}

bool Environment::IsBlack() const {
  if (!map) return !(MaxComponent(radiance) > 0);
  return map->LooksBlack() || !(intensity > 0);
}

Vec3f Environment::Le(Vec3f direction) const {
  if (!map) return radiance;
  const float a = rotation_degrees * kPi / 180;
  return map->Lookup(RotateY(direction, std::cos(a), -std::sin(a))) * intensity;
}

EnvironmentSample Environment::Sample(Vec2f u) const {
  if (!map) return {UniformSphere(u), 1 / (4 * kPi)};
  EnvironmentSample s = map->Sample(u);
  const float a = rotation_degrees * kPi / 180;
  s.direction = RotateY(s.direction, std::cos(a), std::sin(a));  // a rotation keeps the density
  return s;
}

float Environment::Pdf(Vec3f direction) const {
  if (!map) return 1 / (4 * kPi);
  const float a = rotation_degrees * kPi / 180;
  return map->Pdf(RotateY(direction, std::cos(a), -std::sin(a)));
}

float SpawnOffset(const SceneHit& hit, bool flipped, float epsilon) {
  if (!hit.svo) return epsilon;
  return (flipped ? 0.0f : std::max(0.0f, hit.exit_offset)) + 0.01f * hit.node_size + epsilon;
}

SceneRay SpawnRay(const SceneHit& hit, Vec3f n_facing, bool flipped, float epsilon) {
  SceneRay r;
  r.origin = hit.p + n_facing * SpawnOffset(hit, flipped, epsilon);
  r.leaves_surface = hit.svo;
  return r;
}

PinholeRays::PinholeRays(const Camera& camera, int image_width, int image_height)
    : eye(camera.eye),
      forward(Normalize(camera.target - camera.eye)),
      right(Normalize(Cross(forward, camera.up))),
      up(Cross(right, forward)),
      tan_half(std::tan(0.5f * camera.vertical_fov_degrees * kPi / 180)),
      aspect(static_cast<float>(image_width) / static_cast<float>(image_height)),
      pixel_spread(2 * tan_half / static_cast<float>(image_height)),
      width(image_width),
      height(image_height) {}

SceneRay PinholeRays::Through(float x, float y) const {
  const float sx = (2 * x / static_cast<float>(width) - 1) * tan_half * aspect;
  const float sy = (1 - 2 * y / static_cast<float>(height)) * tan_half;
  SceneRay ray;
  ray.origin = eye;
  ray.direction = Normalize(forward + right * sx + up * sy);
  ray.spread = pixel_spread;
  return ray;
}

namespace {

// The unidirectional path tracer of RenderImage, the per-render constants beside its phases: the
// camera ray, the emission a path finds, next-event estimation of each light, and the BRDF's
// bounce. Each pixel sample has its own random sequence (its seed is the pixel's and the
// sample's), so the image is the same for any thread count; within a path the numbers are drawn
// in one fixed order (jitter, lens, then per vertex: the SVO normal, the environment, the
// emitter, the BRDF, roulette).
class PathIntegrator {
 public:
  PathIntegrator(const RenderScene& scene, const Camera& camera, const Environment& environment,
                 const Sun& sun, const RenderSettings& settings)
      : scene_(scene),
        camera_(camera),
        environment_(environment),
        sun_(sun),
        settings_(settings),
        pinhole_(camera, settings.width, settings.height),
        epsilon_(1e-5f * std::max(Length(scene.bounds_max() - scene.bounds_min()), 1e-3f)),
        sun_dir_(Dot(sun.irradiance, sun.irradiance) > 0 ? Normalize(sun.towards_sun)
                                                         : Vec3f{0, 0, 0}),
        has_env_(!environment.IsBlack()),
        sample_env_(has_env_ && settings.light_sampling),
        sample_emitters_(scene.emitter_count() > 0 && settings.light_sampling),
        lens_radius_(std::max(0.0f, camera.aperture_radius)),
        focus_distance_(camera.focus_distance > 0 ? camera.focus_distance
                                                  : Length(camera.target - camera.eye)) {}

  // The radiance of one sample of pixel (px, py); ray_count counts the rays it casts.
  Vec3f Trace(int px, int py, int sample, std::uint64_t& ray_count) const {
    Pcg32 rng(settings_.seed * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(sample),
              static_cast<std::uint64_t>(py) * static_cast<std::uint64_t>(settings_.width) +
                  static_cast<std::uint64_t>(px));
    SceneRay ray = CameraRay(px, py, rng);
    Vec3f radiance{0, 0, 0}, throughput{1, 1, 1};
    float previous_pdf = 0;  // 0: the previous vertex was the camera (no MIS)
    for (int bounce = 0; bounce <= settings_.max_bounces; ++bounce) {
      ++ray_count;
      const auto hit = scene_.Intersect(ray);
      if (!hit) {
        AddEnvironmentFound(ray, previous_pdf, throughput, radiance);
        break;
      }
      AddEmissionFound(*hit, ray, previous_pdf, throughput, radiance);
      const std::optional<Vertex> v = ShadingVertex(*hit, ray, rng);
      if (!v) break;
      AddDirectLight(*v, rng, throughput, radiance, ray_count);
      if (bounce == settings_.max_bounces) break;
      if (!Bounce(*v, bounce, rng, ray, throughput, previous_pdf)) break;
    }
    return radiance;
  }

 private:
  // A path vertex as shading sees it: two-sided, so the normals face the incoming ray.
  struct Vertex {
    const SceneHit& hit;
    Vec3f n_geom;
    Frame frame;
    Vec3f wo;               // towards the previous vertex, in the shading frame
    SceneRay leaving;       // a ray leaving the surface (SpawnRay), without a direction yet
    float footprint;        // the cone's width here
    float incoming_spread;  // the cone's spread on arrival
  };

  // The primary ray through a jittered point of the pixel; with a lens, from a point on the lens
  // towards where the pinhole ray meets the plane of focus (PBR 4th ed. Section 5.2.3): every
  // lens point sees that point of the plane in the same pixel, so the plane is sharp.
  SceneRay CameraRay(int px, int py, Pcg32& rng) const {
    const Vec2f jitter = rng.Uniform2();
    SceneRay ray =
        pinhole_.Through(static_cast<float>(px) + jitter.x, static_cast<float>(py) + jitter.y);
    if (lens_radius_ > 0) {
      const Vec2f lens = SampleUniformDiskConcentric(rng.Uniform2());
      const Vec3f focus =
          camera_.eye + ray.direction * (focus_distance_ / Dot(ray.direction, pinhole_.forward));
      ray.origin = camera_.eye + (pinhole_.right * lens.x + pinhole_.up * lens.y) * lens_radius_;
      ray.direction = Normalize(focus - ray.origin);
    }
    if (!settings_.footprint_lod) ray.spread = 0;
    return ray;
  }

  // The light the path carries from the environment a ray escapes to (throughput times its
  // radiance, in that order), weighted against the light sampling that could have drawn its
  // direction. Each Add* adds its terms to radiance as the products they are, so that the sums
  // round the same whatever the phases.
  void AddEnvironmentFound(const SceneRay& ray, float previous_pdf, Vec3f throughput,
                           Vec3f& radiance) const {
    if (!has_env_) return;
    const float w = previous_pdf > 0 && sample_env_
                        ? PowerHeuristic(previous_pdf, environment_.Pdf(ray.direction))
                        : 1;
    radiance += throughput * environment_.Le(ray.direction) * w;
  }

  // An emitter found by the camera (no MIS) or by BRDF sampling: weighted against the emitter
  // sampling, whose density converts from area to solid angle by t^2 / |cos| at the emitter
  // (dw = |cos| dA / t^2).
  void AddEmissionFound(const SceneHit& hit, const SceneRay& ray, float previous_pdf,
                        Vec3f throughput, Vec3f& radiance) const {
    const Vec3f le = hit.material.emission;
    if (!(MaxComponent(le) > 0)) return;
    float w = 1;
    const float pdf_area = sample_emitters_ ? scene_.EmitterPdfArea(hit) : 0;
    const float cos_light = std::abs(Dot(hit.n_geom, ray.direction));
    if (previous_pdf > 0 && pdf_area > 0 && cos_light > 0)
      w = PowerHeuristic(previous_pdf, pdf_area * hit.t * hit.t / cos_light);
    radiance += throughput * le * w;
  }

  // The shading frame at a hit (at SVO hits a normal drawn from the voxel's distribution), or
  // none when the shading normal faces away from the viewer: no response.
  std::optional<Vertex> ShadingVertex(const SceneHit& hit, const SceneRay& ray, Pcg32& rng) const {
    Vec3f n_geom = hit.n_geom;
    const bool flipped = Dot(n_geom, ray.direction) > 0;
    if (flipped) n_geom = -n_geom;
    Vec3f n_shade =
        hit.svo ? SampleVisibleSvoNormal(hit, -ray.direction, n_geom, rng) : hit.n_shade;
    if (Dot(n_shade, n_geom) < 0) n_shade = -n_shade;
    const Frame frame = Frame::FromNormal(n_shade);
    const Vec3f wo = frame.ToLocal(-ray.direction);
    if (wo.z <= 0) return std::nullopt;
    return Vertex{hit,
                  n_geom,
                  frame,
                  wo,
                  SpawnRay(hit, n_geom, flipped, epsilon_),
                  ray.width + hit.t * ray.spread,
                  ray.spread};
  }

  bool Shadowed(const Vertex& v, Vec3f wi, float tmax, std::uint64_t& ray_count) const {
    SceneRay s = v.leaving;
    s.direction = wi;
    s.tmax = tmax;
    s.width = v.footprint;
    s.spread = settings_.footprint_lod ? kShadowRaySpread : 0;
    ++ray_count;
    return scene_.Occluded(s);
  }

  // Next-event estimation: the sun (a delta light), the environment (its own sampling, MIS with
  // the BRDF's) and a point on the emissive triangles (MIS likewise).
  void AddDirectLight(const Vertex& v, Pcg32& rng, Vec3f throughput, Vec3f& radiance,
                      std::uint64_t& ray_count) const {
    const DisneyMaterial& m = v.hit.material;
    if (Dot(sun_dir_, v.n_geom) > 0) {
      const Vec3f wi = v.frame.ToLocal(sun_dir_);
      if (wi.z > 0) {
        const Vec3f f = DisneyEval(m, v.wo, wi);
        if (MaxComponent(f) > 0 && !Shadowed(v, sun_dir_, 1e30f, ray_count))
          radiance += throughput * f * sun_.irradiance * wi.z;
      }
    }
    if (sample_env_) {
      const EnvironmentSample ls = environment_.Sample(rng.Uniform2());
      const Vec3f wi_world = ls.direction;
      const Vec3f wi = v.frame.ToLocal(wi_world);
      if (ls.pdf > 0 && wi.z > 0 && Dot(wi_world, v.n_geom) > 0) {
        const Vec3f f = DisneyEval(m, v.wo, wi);
        const float light_pdf = ls.pdf;
        const float bsdf_pdf = DisneyPdf(m, v.wo, wi);
        if (MaxComponent(f) > 0 && !Shadowed(v, wi_world, 1e30f, ray_count))
          radiance += throughput * f * environment_.Le(wi_world) *
                      (wi.z * PowerHeuristic(light_pdf, bsdf_pdf) / light_pdf);
      }
    }
    if (sample_emitters_) {
      const float u_choice = rng.Uniform();
      const auto ls = scene_.SampleEmitter(u_choice, rng.Uniform2());
      const Vec3f to_light = ls ? ls->p - v.leaving.origin : Vec3f{0, 0, 0};
      const float distance = Length(to_light);
      if (ls && distance > 0) {
        const Vec3f wi_world = to_light / distance;
        const Vec3f wi = v.frame.ToLocal(wi_world);
        const float cos_light = std::abs(Dot(ls->n, wi_world));
        if (wi.z > 0 && cos_light > 0 && Dot(wi_world, v.n_geom) > 0) {
          const Vec3f f = DisneyEval(m, v.wo, wi);
          // The area density as a solid-angle density at the shading point.
          const float light_pdf = ls->pdf_area * distance * distance / cos_light;
          const float bsdf_pdf = DisneyPdf(m, v.wo, wi);
          // The shadow ray stops short of the emitter so that it does not hit the emitter.
          const float tmax = distance - std::max(epsilon_, 1e-4f * distance);
          if (MaxComponent(f) > 0 && tmax > 0 && !Shadowed(v, wi_world, tmax, ray_count))
            radiance += throughput * f * ls->emission *
                        (wi.z * PowerHeuristic(light_pdf, bsdf_pdf) / light_pdf);
        }
      }
    }
  }

  // The BRDF's sample for the next segment, with Russian roulette from roulette_start; false
  // ends the path. The bounce ray's cone starts at the footprint here and widens with the lobe:
  // glossy lobes by their roughness, diffuse ones widely.
  bool Bounce(const Vertex& v, int bounce, Pcg32& rng, SceneRay& ray, Vec3f& throughput,
              float& previous_pdf) const {
    const DisneyMaterial& m = v.hit.material;
    const auto s = SampleDisney(m, v.wo, rng.Uniform(), rng.Uniform2());
    if (!s || !(s->pdf > 0)) return false;
    const Vec3f wi_world = v.frame.ToWorld(s->wi);
    if (Dot(wi_world, v.n_geom) <= 0) return false;  // below the geometric surface
    throughput *= s->f * (s->wi.z / s->pdf);
    previous_pdf = s->pdf;
    if (bounce >= settings_.roulette_start) {
      const float q = std::max(0.05f, 1 - MaxComponent(throughput));
      if (rng.Uniform() < q) return false;
      throughput *= 1 / (1 - q);
    }
    ray = v.leaving;
    ray.direction = wi_world;
    ray.width = settings_.footprint_lod ? v.footprint : 0;
    ray.spread = settings_.footprint_lod
                     ? v.incoming_spread +
                           kDiffuseBounceSpread *
                               (s->lobe == DisneyLobe::kDiffuse ? 1.0f : m.roughness * m.roughness)
                     : 0;
    return true;
  }

  const RenderScene& scene_;
  const Camera& camera_;
  const Environment& environment_;
  const Sun& sun_;
  const RenderSettings& settings_;
  const PinholeRays pinhole_;
  const float epsilon_;
  const Vec3f sun_dir_;
  const bool has_env_, sample_env_, sample_emitters_;
  const float lens_radius_, focus_distance_;
};

}  // namespace

Image RenderImage(const RenderScene& scene, const Camera& camera, const Environment& environment,
                  const Sun& sun, const RenderSettings& settings, RenderStats* stats,
                  const std::function<void(double)>& progress) {
  const auto start = std::chrono::steady_clock::now();
  Image image;
  image.width = settings.width;
  image.height = settings.height;
  image.rgb.assign(static_cast<std::size_t>(settings.width) * settings.height * 3, 0.0f);
  const PathIntegrator integrator(scene, camera, environment, sun, settings);

  constexpr int kTile = 16;
  const int tiles_x = (settings.width + kTile - 1) / kTile;
  const int tiles_y = (settings.height + kTile - 1) / kTile;
  std::atomic<std::uint64_t> rays{0};
  std::atomic<int> tiles_done{0};
  std::mutex progress_mutex;
  oneapi::tbb::parallel_for(0, tiles_x * tiles_y, [&](int tile) {
    const int x0 = (tile % tiles_x) * kTile, y0 = (tile / tiles_x) * kTile;
    std::uint64_t ray_count = 0;
    for (int y = y0; y < std::min(y0 + kTile, settings.height); ++y)
      for (int x = x0; x < std::min(x0 + kTile, settings.width); ++x) {
        Vec3f sum{0, 0, 0};
        for (int s = 0; s < settings.spp; ++s) {
          const Vec3f l = integrator.Trace(x, y, s, ray_count);
          if (std::isfinite(l.x) && std::isfinite(l.y) && std::isfinite(l.z)) sum += l;
        }
        float* out = &image.rgb[3 * (static_cast<std::size_t>(y) * settings.width + x)];
        const float inv = 1.0f / static_cast<float>(settings.spp);
        out[0] = sum.x * inv, out[1] = sum.y * inv, out[2] = sum.z * inv;
      }
    rays += ray_count;
    const int done = ++tiles_done;
    if (progress) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      progress(static_cast<double>(done) / (tiles_x * tiles_y));
    }
  });
  if (stats) {
    stats->rays = rays.load();
    stats->render_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return image;
}

}  // namespace svolod::runtime
