// Render benchmarks (issue: runtime): rays per second through Embree triangles against the same
// model baked at vres 256, with and without footprint LOD, for camera rays alone (bounces 0) and
// for full paths (8 bounces; camera rays are most of the rays there, since the model covers a
// part of the frame); and the memory of each. Three models: the bunny (69k triangles, where
// Embree's BVH is small and fast), a displaced Big Guy (2.97M, the production case) and the
// smooth monster frog subdivision surface (2.65M). Side by side in one process, so ratios are
// comparable. "rays" isolates intersection: one thread casting rays made as the path tracer
// makes them (bounce, shadow, camera rays that hit or miss, second bounces) into each scene.
// Run: build/bin/bench_render [--benchmark_filter=rays/model:1]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <random>
#include <vector>

#include "svolod/baker/bake.h"
#include "svolod/baker/import.h"
#include "svolod/baker/tessellate.h"
#include "svolod/baker/texture_cache.h"
#include "svolod/format/atomic_file.h"
#include "svolod/runtime/image_error.h"
#include "svolod/runtime/path_tracer.h"

namespace {

namespace fs = std::filesystem;
using namespace svolod;

const fs::path kData = SVOLOD_SHARED_DATA;

// A model as triangles (Embree, with its BVH) and baked at vres 256, made once per process: the
// Stanford bunny (69k triangles) and Big Guy's cage at level 5 displaced by a height map (2.97M
// triangles, the "model of 2 million triangles or more").
struct Scenes {
  std::unique_ptr<runtime::RenderScene> triangles, svo;
  runtime::Camera camera;
  std::size_t triangle_count = 0;
};

struct ModelSpec {
  fs::path cage;
  int level;
  fs::path displace_map;
  float displace_scale, displace_bias;
};

std::unique_ptr<Scenes> MakeScenes(const ModelSpec& spec) {
  if (!fs::exists(spec.cage) || (!spec.displace_map.empty() && !fs::exists(spec.displace_map)))
    return nullptr;
  baker::PolyMesh cage = baker::ImportMesh(spec.cage);
  if (!spec.displace_map.empty())
    for (baker::Material& m : cage.materials) {
      m.textures.displacement = spec.displace_map.string();
      m.displacement = {spec.displace_scale, spec.displace_bias};
    }
  baker::TextureCache textures;
  const baker::TriangleMesh mesh =
      baker::Tessellate(cage, {spec.level, 0, 6, false}, &textures, nullptr);
  auto s = std::make_unique<Scenes>();
  s->triangle_count = mesh.triangles.size();
  std::vector<Vec3f> positions;
  for (const auto& p : mesh.positions) positions.push_back({p[0], p[1], p[2]});
  const runtime::DisneyMaterial material;
  s->triangles = std::make_unique<runtime::RenderScene>();
  s->triangles->AddTriangles(positions, {}, mesh.triangles, {}, {&material, 1},
                             Transform::Identity());
  s->triangles->Commit();
  baker::MeshBakeOptions bake;
  bake.vres = 256;
  baker::BakeSummary summary;
  const std::vector<std::byte> bytes =
      baker::BakeTriangleMesh(mesh, textures, bake, spec.cage.string(), summary,
                              [](const baker::BakeSummary&) { return std::string("{}"); });
  const fs::path file =
      fs::temp_directory_path() / ("svolod-bench-render-" + std::to_string(getpid()) + ".svo");
  format::WriteFileAtomically(file, bytes);
  s->svo = std::make_unique<runtime::RenderScene>();
  s->svo->AddSvo(runtime::SvoObject::Open(file), Transform::Identity());
  s->svo->Commit();
  fs::remove(file);  // the mapping keeps the data alive
  s->camera = runtime::FrameBounds(s->triangles->bounds_min(), s->triangles->bounds_max());
  return s;
}

// state.range(0) of every benchmark below: 0 the bunny, 1 the displaced Big Guy, 2 the monster
// frog's cage at level 5, undisplaced (a second production-size model, of another kind).
const Scenes* GetScenes(std::int64_t model) {
  static std::unique_ptr<Scenes> scenes[3];
  static bool made[3] = {false, false, false};
  if (!made[model]) {
    made[model] = true;
    const ModelSpec specs[3] = {
        {kData / "scanned/bunny/bun_zipper.ply", 0, {}, 1, 0},
        {kData / "subd/bigguy/bigguy.obj", 5,
         kData / "textures/polyhaven_square_floor/displacement.png", 0.3f, -0.15f},
        {kData / "subd/monsterfrog/monsterfrog.obj", 5, {}, 1, 0}};
    scenes[model] = MakeScenes(specs[model]);
  }
  return scenes[model].get();
}

const char* kModelFiles =
    "scanned/bunny, subd/bigguy, subd/monsterfrog and textures/polyhaven_square_floor";

// The scene a benchmark measures: model range(0), triangles (range(1) == 0) or the SVO; null,
// with the benchmark skipped, when the model's data is missing.
const runtime::RenderScene* SceneOrSkip(benchmark::State& state, const Scenes** scenes) {
  *scenes = GetScenes(state.range(0));
  if (!*scenes) {
    state.SkipWithError((std::string("missing ") + kModelFiles).c_str());
    return nullptr;
  }
  return state.range(1) == 0 ? (*scenes)->triangles.get() : (*scenes)->svo.get();
}

const runtime::Environment kSky{{0.6f, 0.6f, 0.6f}};
const runtime::Sun kSun{{0.3f, 1, 0.5f}, {2, 2, 2}};

runtime::RenderSettings BenchSettings(int bounces) {
  runtime::RenderSettings settings;
  settings.width = 320;
  settings.height = 240;
  settings.spp = 16;
  settings.max_bounces = bounces;
  return settings;
}

// What a render's speed costs in accuracy, per model and bounce count: the reference is the
// triangles at 256 spp (another seed), and the noise floor is the RMSE against it of the
// triangles at the benchmark's own settings. A row's lod_error is its RMSE with that floor taken
// out in quadrature.
struct Reference {
  runtime::Image image;
  double noise_floor = 0;
};
const Reference& GetReference(const Scenes& scenes, std::int64_t model, int bounces) {
  static std::map<std::pair<std::int64_t, int>, Reference> references;
  auto [it, inserted] = references.try_emplace({model, bounces});
  if (inserted) {
    runtime::RenderSettings settings = BenchSettings(bounces);
    settings.spp = 256;
    settings.seed = 1;
    it->second.image =
        runtime::RenderImage(*scenes.triangles, scenes.camera, kSky, kSun, settings, nullptr);
    const runtime::Image noisy = runtime::RenderImage(*scenes.triangles, scenes.camera, kSky, kSun,
                                                      BenchSettings(bounces), nullptr);
    it->second.noise_floor = runtime::CompareImages(noisy, it->second.image).rmse_srgb;
  }
  return it->second;
}

// range(0): model; range(1): 0 triangles, 1 SVO with footprint LOD, 2 SVO without; range(2):
// bounces.
void BM_Render(benchmark::State& state) {
  const Scenes* scenes = nullptr;
  const runtime::RenderScene* measured = SceneOrSkip(state, &scenes);
  if (!measured) return;
  const runtime::RenderScene& scene = *measured;
  runtime::RenderSettings settings = BenchSettings(static_cast<int>(state.range(2)));
  settings.footprint_lod = state.range(1) != 2;
  const Reference& reference = GetReference(*scenes, state.range(0), settings.max_bounces);
  runtime::RenderStats stats;
  runtime::Image image;
  for (auto _ : state)
    image = runtime::RenderImage(scene, scenes->camera, kSky, kSun, settings, &stats);
  const runtime::SceneMemory m = scene.memory();
  state.counters["Mrays_per_s"] = static_cast<double>(stats.rays) / stats.render_s / 1e6;
  state.counters["memory_MiB"] =
      static_cast<double>(m.triangle_bytes + m.svo_bytes + m.material_bytes) / (1024.0 * 1024.0);
  state.counters["triangles"] = static_cast<double>(scenes->triangle_count);
  const double rmse = runtime::CompareImages(image, reference.image).rmse_srgb;
  state.counters["rmse"] = rmse;
  state.counters["lod_error"] =
      std::sqrt(std::max(0.0, rmse * rmse - reference.noise_floor * reference.noise_floor));
}

BENCHMARK(BM_Render)
    ->Name("render")
    ->ArgNames({"model", "svo", "bounces"})
    ->ArgsProduct({{0, 1, 2}, {0, 1, 2}, {0, 8}})
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

// A diffuse ray leaving `hit` of `incoming` as the renderer spawns one (runtime::SpawnRay about
// the facing n_geom), cosine-weighted about it (n + a uniform unit vector), the cone's width the
// footprint at the hit.
runtime::SceneRay Scatter(const runtime::SceneHit& hit, const runtime::SceneRay& incoming,
                          Vec3f jitter, float spread, float epsilon) {
  Vec3f n = hit.n_geom;
  const bool flipped = Dot(n, incoming.direction) > 0;
  if (flipped) n = -n;
  runtime::SceneRay r = runtime::SpawnRay(hit, n, flipped, epsilon);
  r.direction = Normalize(n + jitter);
  r.width = incoming.width + hit.t * incoming.spread;
  r.spread = spread;
  return r;
}

// Diffuse secondary rays as the path tracer makes them, made once per scene: camera rays through
// the pixels of a 640x480 view of the model, tile by tile (16x16, the renderer's order and so its
// coherence), that hit the scene measured; from each hit, offset by the renderer's rule
// (runtime::SpawnRay), one cosine-weighted direction about n_geom. The cone is the
// renderer's: the pixel's footprint at the hit, widened by kDiffuseBounceSpread for a diffuse
// bounce or kShadowRaySpread for a shadow ray (runtime/path_tracer.h). Both scenes get the same
// camera rays and direction samples. kCamera: those camera rays themselves; kSecondBounce: the
// bounce rays that hit again, scattered once more (cones widened again), which start where paths
// go on: more of them inside concavities; kCameraMiss: the camera rays that miss the model (most
// of a render of one model; those through its box cost the SVO a descent near the silhouette).
enum RayKind { kBounce = 0, kShadow = 1, kCamera = 2, kSecondBounce = 3, kCameraMiss = 4 };
std::vector<runtime::SceneRay> BenchRays(const Scenes& scenes, const runtime::RenderScene& scene,
                                         RayKind kind) {
  constexpr int kWidth = 640, kHeight = 480, kTile = 16;
  const runtime::Camera& camera = scenes.camera;
  const Vec3f forward = Normalize(camera.target - camera.eye);
  const Vec3f right = Normalize(Cross(forward, camera.up));
  const Vec3f up = Cross(right, forward);
  const float tan_half = std::tan(0.5f * camera.vertical_fov_degrees * 3.14159265f / 180);
  const float pixel_spread = 2 * tan_half / kHeight;
  const float epsilon =
      1e-5f * Length(scenes.triangles->bounds_max() - scenes.triangles->bounds_min());
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0, 1);
  std::normal_distribution<float> g;
  auto unit = [&] {
    Vec3f d;
    do d = {g(rng), g(rng), g(rng)};
    while (Length(d) < 1e-3f);
    return Normalize(d);
  };
  std::vector<runtime::SceneRay> out;
  for (int ty = 0; ty < kHeight; ty += kTile)
    for (int tx = 0; tx < kWidth; tx += kTile)
      for (int y = ty; y < ty + kTile; ++y)
        for (int x = tx; x < tx + kTile; ++x) {
          runtime::SceneRay primary;
          primary.origin = camera.eye;
          const float sx = (2 * (static_cast<float>(x) + u(rng)) / kWidth - 1) * tan_half *
                           (static_cast<float>(kWidth) / kHeight);
          const float sy = (1 - 2 * (static_cast<float>(y) + u(rng)) / kHeight) * tan_half;
          primary.direction = Normalize(forward + right * sx + up * sy);
          primary.spread = pixel_spread;
          const Vec3f jitter = unit(), jitter2 = unit();
          const auto hit = scene.Intersect(primary);
          if (kind == kCameraMiss) {
            if (!hit) out.push_back(primary);
            continue;
          }
          if (!hit) continue;
          if (kind == kCamera) {
            out.push_back(primary);
            continue;
          }
          runtime::SceneRay r =
              Scatter(*hit, primary, jitter,
                      kind == kShadow ? runtime::kShadowRaySpread
                                      : primary.spread + runtime::kDiffuseBounceSpread,
                      epsilon);
          if (kind == kSecondBounce) {
            const auto next = scene.Intersect(r);
            if (!next) continue;
            r = Scatter(*next, r, jitter2, r.spread + runtime::kDiffuseBounceSpread, epsilon);
          }
          out.push_back(r);
        }
  return out;
}

// range(0): model; range(1): scene as above; range(2): 0 bounce rays (nearest hit), 1 shadow rays
// (any hit), 2 the camera rays that hit the model (nearest hit; their cones are a pixel's), 3
// second bounces (nearest hit), 4 the camera rays that miss.
void BM_Rays(benchmark::State& state) {
  const Scenes* scenes = nullptr;
  const runtime::RenderScene* measured = SceneOrSkip(state, &scenes);
  if (!measured) return;
  const runtime::RenderScene& scene = *measured;
  const auto kind = static_cast<RayKind>(state.range(2));
  std::vector<runtime::SceneRay> rays = BenchRays(*scenes, scene, kind);
  // Without LOD: the same rays as with it (made from the LOD scene's hits), cones zeroed.
  if (state.range(1) == 2)
    for (auto& r : rays) r.width = r.spread = 0;
  std::size_t hits = 0;
  for (auto _ : state)
    for (const auto& r : rays)
      hits += kind == kShadow ? scene.Occluded(r) : scene.Intersect(r).has_value();
  benchmark::DoNotOptimize(hits);
  state.counters["Mrays_per_s"] = benchmark::Counter(
      static_cast<double>(rays.size()) * static_cast<double>(state.iterations()) / 1e6,
      benchmark::Counter::kIsRate);
  state.counters["hit_fraction"] =
      static_cast<double>(hits) / static_cast<double>(rays.size() * state.iterations());
}

BENCHMARK(BM_Rays)
    ->Name("rays")
    ->ArgNames({"model", "svo", "kind"})
    ->ArgsProduct({{0, 1, 2}, {0, 1, 2}, {kBounce, kShadow, kCamera, kSecondBounce, kCameraMiss}})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(0.5);

}  // namespace

BENCHMARK_MAIN();
