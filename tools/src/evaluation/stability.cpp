#include "svolod/tools/stability.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <memory>
#include <random>
#include <set>
#include <span>

#include "svolod/baker/bake.h"
#include "svolod/baker/error.h"
#include "svolod/baker/normal_fit.h"
#include "svolod/baker/tessellate.h"
#include "svolod/baker/texture_cache.h"
#include "svolod/baker/write_obj.h"
#include "svolod/format/atomic_file.h"
#include "svolod/runtime/normal_distribution.h"
#include "svolod/runtime/normal_divergence.h"
#include "svolod/runtime/svo_object.h"
#include "svolod/scene/prepare.h"
#include "svolod/scene/scene.h"
#include "svolod/tools/shapes.h"

namespace svolod::tools {

double StabilityCase::Figure(std::string_view name) const {
  for (const StabilityFigure& f : figures)
    if (f.name == name) return f.value;
  return std::numeric_limits<double>::quiet_NaN();
}

namespace {

using baker::TriangleMesh;
using runtime::RenderScene;

constexpr double kPi = 3.14159265358979323846;

std::unique_ptr<RenderScene> TriangleScene(const TriangleMesh& mesh) {
  auto scene = std::make_unique<RenderScene>();
  const scene::RuntimeMesh rm = scene::ToRuntimeMesh(mesh);
  scene->AddTriangles(rm.positions, rm.normals, mesh.triangles, mesh.triangle_materials,
                      rm.materials, Transform::Identity(), rm.corner_uvs, rm.textures);
  scene->Commit();
  return scene;
}

std::unique_ptr<RenderScene> SvoScene(const std::filesystem::path& svo) {
  auto scene = std::make_unique<RenderScene>();
  scene->AddSvo(runtime::SvoObject::Open(svo), Transform::Identity());
  scene->Commit();
  return scene;
}

// How an SVO of the suite is baked: the slab of two contour planes (the default), one plane per
// node, or whole voxels.
struct Variant {
  const char* name = "slabs";
  bool contours = true, single_plane = false;
  format::Distribution distribution = format::Distribution::kVmf;
};
constexpr Variant kSlabs{}, kPlaneOnly{"plane_only", true, true},
    kNoContours{"no_contours", false, false};

// Bakes `mesh` at 2^depth in a root cube around its bounds, into dir/name.svo.
std::filesystem::path Bake(const TriangleMesh& mesh, std::uint32_t depth,
                           const std::filesystem::path& dir, const std::string& name,
                           const Variant& variant = {}) {
  std::filesystem::create_directories(dir);
  const Box3f b = baker::ComputeBounds(mesh.positions);
  float lo = std::min({b.min[0], b.min[1], b.min[2]});
  float hi = std::max({b.max[0], b.max[1], b.max[2]});
  const float pad = 0.01f * (hi - lo);
  lo -= pad, hi += pad;
  return BakeTriangleMesh(mesh, depth, lo, hi - lo, dir / (name + ".svo"),
                          baker::SamplingMode::kFirstHit, variant.contours, variant.single_plane,
                          variant.distribution);
}

runtime::Camera LookAt(Vec3f eye, Vec3f target, float fov) {
  runtime::Camera c;
  c.eye = eye, c.target = target, c.vertical_fov_degrees = fov;
  return c;
}

// Which of n x n stratified rays per pixel of a w x h image hit the scene.
std::vector<std::uint8_t> Coverage(const RenderScene& scene, const runtime::Camera& camera, int w,
                                   int h, int n) {
  const runtime::PinholeRays pinhole(camera, w, h);
  std::vector<std::uint8_t> hits;
  for (int y = 0; y < h * n; ++y)
    for (int x = 0; x < w * n; ++x)
      hits.push_back(
          scene
              .Intersect(pinhole.Through((static_cast<float>(x) + 0.5f) / static_cast<float>(n),
                                         (static_cast<float>(y) + 0.5f) / static_cast<float>(n)))
              .has_value());
  return hits;
}

bool AllFinite(const runtime::Image& image) {
  return std::all_of(image.rgb.begin(), image.rgb.end(), [](float v) { return std::isfinite(v); });
}

double MeanValue(const runtime::Image& image) {
  double sum = 0;
  for (const float v : image.rgb) sum += v;
  return image.rgb.empty() ? 0 : sum / static_cast<double>(image.rgb.size());
}

// A height field y = height(x, z) over [-1, 1]^2 on an n x n grid, with analytic normals.
TriangleMesh HeightField(int n, double (*height)(double, double), Vec3f (*normal)(double, double)) {
  TriangleMesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = -1 + 2.0 * i / n, z = -1 + 2.0 * j / n;
      const Vec3f nn = normal(x, z);
      m.positions.push_back(
          {static_cast<float>(x), static_cast<float>(height(x, z)), static_cast<float>(z)});
      m.normals.push_back({nn.x, nn.y, nn.z});
    }
  const auto at = [n](int i, int j) { return static_cast<std::uint32_t>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {  // counter-clockwise seen from +y
      m.triangles.push_back({at(i, j), at(i, j + 1), at(i + 1, j + 1)});
      m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i + 1, j)});
    }
  m.materials.resize(1);
  return m;
}

// Grooves along z: 16 periods over [-1, 1], slopes up to 0.6 (31 degrees) across them only.
constexpr double kGrooveK = 16 * kPi, kGrooveA = 0.6 / kGrooveK;
double GrooveHeight(double x, double) {
  return kGrooveA * std::sin(kGrooveK * x);
}
Vec3f GrooveNormal(double x, double) {
  return Normalize(Vec3f{static_cast<float>(-kGrooveA * kGrooveK * std::cos(kGrooveK * x)), 1, 0});
}

// The tangent-plane histogram of Figure 4: the gnomonic coordinates (n.x, n.y) / n.z of normals
// around +z in [-1, 1]^2, kSide^2 cells and one for everything outside.
struct TangentHistogram {
  static constexpr int kSide = 32;
  std::vector<std::uint32_t> counts = std::vector<std::uint32_t>(kSide * kSide + 1, 0);
  void Add(Vec3f n) {
    const double u = n.x / n.z, v = n.y / n.z;
    if (!(n.z > 0) || std::abs(u) >= 1 || std::abs(v) >= 1) {
      ++counts.back();
      return;
    }
    const int i = static_cast<int>((u + 1) / 2 * kSide), j = static_cast<int>((v + 1) / 2 * kSide);
    ++counts[static_cast<std::size_t>(j * kSide + i)];
  }
  // Drawn into `image` at column x0, cell by cell `scale` pixels, brightest cell white.
  void Draw(runtime::Image& image, int x0, int scale) const {
    const double peak = *std::max_element(counts.begin(), counts.end() - 1);
    for (int j = 0; j < kSide * scale; ++j)
      for (int i = 0; i < kSide * scale; ++i) {
        const double c = counts[static_cast<std::size_t>((j / scale) * kSide + i / scale)];
        const auto v = static_cast<float>(peak > 0 ? std::sqrt(c / peak) : 0);
        float* px = &image.rgb[3 * (static_cast<std::size_t>(kSide * scale - 1 - j) * image.width +
                                    static_cast<std::size_t>(x0 + i))];
        px[0] = px[1] = px[2] = v;
      }
  }
};

}  // namespace

StabilityCase AnisotropicVoxel(runtime::Image* figure4) {
  // Grooved normals: slopes spread along x (a sinusoid's), barely along y.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uniform(0, 1);
  constexpr int kNormals = 40000;
  std::vector<Vec3f> input;
  baker::NormalMoments moments;
  for (int i = 0; i < kNormals; ++i) {
    const double slope = 0.6 * std::cos(2 * kPi * uniform(rng));
    const Vec3f n = Normalize(
        Vec3f{static_cast<float>(-slope), static_cast<float>(0.04 * (uniform(rng) - 0.5)), 1});
    input.push_back(n);
    moments.Add(Vec3f{n.x, n.y, n.z});
  }
  const Vec3f mu = {0, 0, 1};
  const Vec3f mean = {0, 0, 1};
  const float kappa = baker::VmfKappaAround(moments, mu);
  const baker::EllipseFit ellipse = baker::FitEllipse(moments, mu);
  const std::array<float, 6> cov = baker::GaussCovarianceAround(moments, mu);
  TangentHistogram h_input, h_vmf, h_ellipse, h_gauss;
  for (const Vec3f& n : input) h_input.Add(n);
  const auto u = [&]() { return static_cast<float>(uniform(rng)); };
  for (int i = 0; i < kNormals; ++i) {
    h_vmf.Add(runtime::SampleVmf(mean, kappa, {u(), u()}));
    h_ellipse.Add(runtime::SampleEllipse(mean, ellipse.alpha, ellipse.sigma_major,
                                         ellipse.sigma_minor, {u(), u()}));
    h_gauss.Add(runtime::SampleGauss(mean, cov.data(), {u(), u(), u()}));
  }
  StabilityCase c;
  c.failure_mode = "vMF on anisotropic normals (one voxel, Figure 4)";
  c.criterion = "ellipse and Gauss JSD against the input at most half the vMF's";
  const double vmf = runtime::JensenShannonDivergence(h_vmf.counts, h_input.counts);
  const double el = runtime::JensenShannonDivergence(h_ellipse.counts, h_input.counts);
  const double ga = runtime::JensenShannonDivergence(h_gauss.counts, h_input.counts);
  c.figures = {{"jsd_vmf", vmf}, {"jsd_ellipse", el}, {"jsd_gauss", ga}};
  c.passed = el <= 0.5 * vmf && ga <= 0.5 * vmf;
  if (figure4) {
    constexpr int kScale = 4, kPanel = TangentHistogram::kSide * kScale;
    figure4->width = 4 * kPanel + 3 * 8, figure4->height = kPanel;
    figure4->rgb.assign(3 * static_cast<std::size_t>(figure4->width) * kPanel, 0.15f);
    int x = 0;
    for (const TangentHistogram* h : {&h_input, &h_vmf, &h_ellipse, &h_gauss}) {
      h->Draw(*figure4, x, kScale);
      x += kPanel + 8;
    }
  }
  return c;
}

StabilityCase GroovedSurface(const std::filesystem::path& dir) {
  const TriangleMesh grooves = HeightField(256, GrooveHeight, GrooveNormal);
  const auto reference = TriangleScene(grooves);
  const runtime::Camera camera = LookAt({0.4f, 2.2f, 1.6f}, {0, 0, 0}, 40);
  StabilityCase c;
  c.failure_mode = "vMF on anisotropic normals (grooves, in an image)";
  c.criterion = "ellipse and Gauss have a lower mean normal JSD than vMF";
  for (const auto& [name, d] : {std::pair{"vmf", format::Distribution::kVmf},
                                std::pair{"ellipse", format::Distribution::kEllipse},
                                std::pair{"gauss", format::Distribution::kGauss}}) {
    Variant v;
    v.distribution = d;
    // 16^3: two groove periods per voxel, so the grooves are the voxels' normal distributions.
    const auto svo = SvoScene(Bake(grooves, 4, dir, std::string("grooves_") + name, v));
    const runtime::NormalDivergence jsd =
        runtime::MeasureNormalDivergence(*svo, *reference, camera, 40, 40, 256);
    c.figures.push_back({std::string("jsd_") + name, jsd.mean_jsd});
    if (d == format::Distribution::kVmf) c.figures.push_back({"jsd_floor", jsd.mean_jsd_floor});
  }
  c.passed =
      c.Figure("jsd_ellipse") < c.Figure("jsd_vmf") && c.Figure("jsd_gauss") < c.Figure("jsd_vmf");
  return c;
}

StabilityCase ThinSheets(const std::filesystem::path& dir) {
  // Twelve leaves, two triangles each, of no thickness, at random tilts in a unit cube.
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1, 1);
  TriangleMesh leaves;
  for (int i = 0; i < 12; ++i) {
    const Vec3f c = {0.7f * u(rng), 0.7f * u(rng), 0.7f * u(rng)};
    const Vec3f a = Normalize(Vec3f{u(rng), u(rng), u(rng)}) * 0.3f;
    const Vec3f b = Normalize(Cross(a, Vec3f{u(rng), u(rng), u(rng)})) * 0.12f;
    const auto base = static_cast<std::uint32_t>(leaves.positions.size());
    for (const Vec3f& p : {c - a - b, c + a - b, c + a + b, c - a + b})
      leaves.positions.push_back({p.x, p.y, p.z});
    leaves.triangles.push_back({base, base + 1, base + 2});
    leaves.triangles.push_back({base, base + 2, base + 3});
  }
  leaves.materials.resize(1);
  const auto triangles = TriangleScene(leaves);
  const auto svo = SvoScene(Bake(leaves, 5, dir, "leaves"));
  const runtime::Camera camera = LookAt({0.5f, 0.8f, 4.2f}, {0, 0, 0}, 35);
  constexpr int kSide = 64 * 3;  // 3 x 3 rays a pixel
  const std::vector<std::uint8_t> t = Coverage(*triangles, camera, 64, 64, 3);
  const std::vector<std::uint8_t> s = Coverage(*svo, camera, 64, 64, 3);
  // A leaf's voxels at its rim are partly covered and let rays through at random (COVERAGE), on
  // both sides of the rim: holes count where the leaf lies more than a voxel (about 1.5 pixels
  // here, 5 rays) from its rim in the image, where a hole is the bake's fault.
  constexpr int kVoxelRays = 5;
  auto interior = [&](int x, int y) {
    for (int dy = -kVoxelRays; dy <= kVoxelRays; ++dy)
      for (int dx = -kVoxelRays; dx <= kVoxelRays; ++dx) {
        const int xx = x + dx, yy = y + dy;
        if (xx < 0 || yy < 0 || xx >= kSide || yy >= kSide || !t[yy * kSide + xx]) return false;
      }
    return true;
  };
  double covered_t = 0, covered_s = 0, inside = 0, holes = 0;
  for (int y = 0; y < kSide; ++y)
    for (int x = 0; x < kSide; ++x) {
      const std::size_t i = static_cast<std::size_t>(y * kSide + x);
      covered_t += t[i], covered_s += s[i];
      if (!interior(x, y)) continue;
      ++inside;
      holes += !s[i];
    }
  StabilityCase c;
  c.failure_mode = "thin sheets and foliage (thinner than a voxel)";
  c.criterion =
      "at most 2% of the leaves' inner pixels lost (holes); covered pixels 0.8x to 3x the "
      "triangles'";
  c.figures = {{"covered_triangles", covered_t / static_cast<double>(t.size())},
               {"covered_svo", covered_s / static_cast<double>(t.size())},
               {"bloat", covered_s / std::max(1.0, covered_t)},
               {"inner_rays", inside / static_cast<double>(t.size())},
               {"holes", holes / std::max(1.0, inside)}};
  c.passed =
      inside > 0 && c.Figure("holes") <= 0.02 && c.Figure("bloat") >= 0.8 && c.Figure("bloat") <= 3;
  return c;
}

StabilityCase ClosedSurfaces(const std::filesystem::path& dir) {
  StabilityCase c;
  c.failure_mode = "closed surfaces: two contour planes against one plane and none";
  c.criterion =
      "slabs: no line through the sphere passes, and the box leaks at most 0.2 of the sky, less "
      "than with one plane per node";
  const TriangleMesh sphere = UvSphere(0.8f, 48, 96);
  const TriangleMesh box = Box({-0.9f, -0.5f, -0.7f}, {0.9f, 0.5f, 0.7f});
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1, 1);
  for (const Variant& v : {kSlabs, kPlaneOnly, kNoContours}) {
    // Holes: lines from outside through the sphere's inner half, every one of which the
    // triangles stop.
    const auto svo = SvoScene(Bake(sphere, 5, dir, std::string("sphere_") + v.name, v));
    constexpr int kLines = 20000;
    int passed = 0;
    for (int i = 0; i < kLines; ++i) {
      const Vec3f from = Normalize(Vec3f{u(rng), u(rng), u(rng)}) * 3.0f;
      const Vec3f to = Vec3f{u(rng), u(rng), u(rng)} * 0.25f;
      runtime::SceneRay ray;
      ray.origin = from;
      ray.direction = Normalize(to - from);
      passed += !svo->Occluded(ray);
    }
    c.figures.push_back({std::string("holes_") + v.name, static_cast<double>(passed) / kLines});
    // Leaks: the camera inside a closed box, the sun and a white sky outside.
    const auto closed = SvoScene(Bake(box, 6, dir, std::string("box_") + v.name, v));
    runtime::RenderSettings s;
    s.width = 32, s.height = 24, s.spp = 8;
    const runtime::Image inside =
        runtime::RenderImage(*closed, LookAt({0.1f, 0, 0}, {0.8f, -0.5f, 0.6f}, 90),
                             runtime::Environment{{1, 1, 1}}, {{0.3f, 1, 0.5f}, {20, 20, 20}}, s);
    c.figures.push_back({std::string("leak_") + v.name, MeanValue(inside)});
  }
  c.passed = c.Figure("holes_slabs") == 0 && c.Figure("leak_slabs") <= 0.2 &&
             c.Figure("leak_slabs") < c.Figure("leak_plane_only");
  return c;
}

StabilityCase Cavity() {
  // A closed box holding a smaller closed box: no axis-aligned ray from outside reaches the
  // inner one.
  TriangleMesh mesh = Box({-1, -1, -1}, {1, 1, 1});
  Append(mesh, Box({-0.5f, -0.5f, -0.5f}, {0.5f, 0.5f, 0.5f}));
  constexpr std::uint32_t kVres = 32;
  const auto voxels = [&](baker::SamplingMode mode) {
    baker::SampleOptions o;
    o.vres = kVres;
    o.root_min = {-1.02f, -1.02f, -1.02f};
    o.root_size = 2.04f;
    o.mode = mode;
    std::set<std::array<int, 3>> cells;
    for (const baker::SurfaceSample& s : baker::SampleSixAxes(mesh, o, nullptr).samples) {
      std::array<int, 3> cell;
      for (int a = 0; a < 3; ++a)
        cell[a] = std::min<int>(kVres - 1,
                                static_cast<int>((s.p[a] - o.root_min[a]) / o.root_size * kVres));
      // Only the samples on the inner box count (within 0.75 of the centre on every axis).
      if (std::max({std::abs(s.p[0]), std::abs(s.p[1]), std::abs(s.p[2])}) < 0.75f)
        cells.insert(cell);
    }
    return cells.size();
  };
  const double first = static_cast<double>(voxels(baker::SamplingMode::kFirstHit));
  const double all = static_cast<double>(voxels(baker::SamplingMode::kAllHits));
  // The inner box's surface voxels, from a dense grid of points on its faces.
  std::set<std::array<int, 3>> truth;
  for (int axis = 0; axis < 3; ++axis)
    for (const float side : {-0.5f, 0.5f})
      for (int i = 0; i <= 400; ++i)
        for (int j = 0; j <= 400; ++j) {
          float p[3];
          p[axis] = side;
          p[(axis + 1) % 3] = -0.5f + static_cast<float>(i) / 400;
          p[(axis + 2) % 3] = -0.5f + static_cast<float>(j) / 400;
          std::array<int, 3> cell;
          for (int a = 0; a < 3; ++a) cell[a] = static_cast<int>((p[a] + 1.02f) / 2.04f * kVres);
          truth.insert(cell);
        }
  const auto expected = static_cast<double>(truth.size());
  StabilityCase c;
  c.failure_mode = "a cavity no axis sees";
  c.criterion = "first-hit sampling loses the inner walls, all-hits finds at least 95% of them";
  c.figures = {{"inner_voxels_first_hit", first / expected},
               {"inner_voxels_all_hits", all / expected}};
  c.passed = first == 0 && all >= 0.95 * expected;
  return c;
}

namespace {

// A UV sphere of `radius` centred at `c`.
TriangleMesh SphereAt(float radius, int rings, int segments, Vec3f c) {
  TriangleMesh m = UvSphere(radius, rings, segments);
  for (auto& p : m.positions)
    for (int a = 0; a < 3; ++a) p[a] += c[a];
  return m;
}

// `mesh` with `other` appended.
TriangleMesh With(TriangleMesh mesh, const TriangleMesh& other) {
  Append(mesh, other);
  return mesh;
}

// A sphere resting on a ground slab: bounce and shadow rays from either hit the other.
TriangleMesh SphereOnGround() {
  return With(Box({-1.5f, -0.1f, -1.5f}, {1.5f, 0, 1.5f}), SphereAt(0.5f, 32, 64, {0, 0.5f, 0}));
}

}  // namespace

StabilityCase OverOcclusion(const std::filesystem::path& dir) {
  const TriangleMesh mesh = SphereOnGround();
  const auto triangles = TriangleScene(mesh);
  const auto svo = SvoScene(Bake(mesh, 6, dir, "sphere_on_ground"));
  const runtime::Camera camera = LookAt({0, 2, 3}, {0, 0.3f, 0}, 45);
  const Vec3f sun = Normalize(Vec3f{0.6f, 0.5f, 0.3f});
  const auto fractions = [&](const RenderScene& scene, double* bounce, double* shadow) {
    const runtime::PinholeRays pinhole(camera, 64, 48);
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(0, 1);
    const float epsilon = 1e-5f * 4;
    int hits = 0, bounce_hits = 0, shadow_hits = 0;
    for (int y = 0; y < 48; ++y)
      for (int x = 0; x < 64; ++x) {
        const runtime::SceneRay camera_ray =
            pinhole.Through(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f);
        const auto hit = scene.Intersect(camera_ray);
        if (!hit) continue;
        const Vec3f d = camera_ray.direction;
        const bool flipped = Dot(hit->n_geom, d) > 0;
        const Vec3f n = flipped ? -hit->n_geom : hit->n_geom;
        // A cosine-weighted bounce direction around n.
        const float r = std::sqrt(u(rng)), phi = static_cast<float>(2 * kPi) * u(rng);
        const runtime::Frame frame = runtime::Frame::FromNormal(n);
        runtime::SceneRay ray = runtime::SpawnRay(*hit, n, flipped, epsilon);
        ray.direction = frame.ToWorld(
            {r * std::cos(phi), r * std::sin(phi), std::sqrt(std::max(0.0f, 1 - r * r))});
        ++hits;
        bounce_hits += scene.Occluded(ray);
        if (Dot(n, sun) > 0) {
          ray.direction = sun;
          shadow_hits += scene.Occluded(ray);
        }
      }
    *bounce = static_cast<double>(bounce_hits) / std::max(1, hits);
    *shadow = static_cast<double>(shadow_hits) / std::max(1, hits);
  };
  double bounce_t = 0, shadow_t = 0, bounce_s = 0, shadow_s = 0;
  fractions(*triangles, &bounce_t, &shadow_t);
  fractions(*svo, &bounce_s, &shadow_s);
  StabilityCase c;
  c.failure_mode = "over-occlusion by thick slabs";
  c.criterion = "bounce and shadow rays hit the SVO at most 0.05 more often than the triangles";
  c.figures = {{"bounce_hit_triangles", bounce_t},
               {"bounce_hit_svo", bounce_s},
               {"shadow_hit_triangles", shadow_t},
               {"shadow_hit_svo", shadow_s}};
  c.passed = bounce_s <= bounce_t + 0.05 && shadow_s <= shadow_t + 0.05;
  return c;
}

StabilityCase Fireflies(const std::filesystem::path& dir) {
  TriangleMesh mesh = SphereOnGround();
  for (baker::Material& m : mesh.materials) m.params.roughness = 0.15f, m.params.metallic = 0.5f;
  const auto triangles = TriangleScene(mesh);
  const auto svo = SvoScene(Bake(mesh, 6, dir, "glossy_sphere_on_ground"));
  const runtime::Camera camera = LookAt({0, 2, 3}, {0, 0.3f, 0}, 45);
  const auto brightest = [&](const RenderScene& scene, bool* finite) {
    runtime::RenderSettings s;
    s.width = 32, s.height = 24, s.spp = 2;
    double peak = 0;
    for (std::uint64_t seed = 0; seed < 16; ++seed) {
      s.seed = seed;
      const runtime::Image image =
          runtime::RenderImage(scene, camera, runtime::Environment{{0.5f, 0.6f, 0.8f}},
                               {{0.6f, 0.5f, 0.3f}, {3, 3, 3}}, s);
      *finite = *finite && AllFinite(image);
      for (const float v : image.rgb) peak = std::max(peak, static_cast<double>(v));
    }
    return peak;
  };
  bool finite = true;
  const double peak_t = brightest(*triangles, &finite);
  const double peak_s = brightest(*svo, &finite);
  StabilityCase c;
  c.failure_mode = "fireflies";
  c.criterion =
      "no NaN or infinite pixel over 16 seeds; the SVO's brightest at most 2x the "
      "triangles'";
  c.figures = {
      {"finite", finite ? 1.0 : 0.0}, {"brightest_triangles", peak_t}, {"brightest_svo", peak_s}};
  c.passed = finite && peak_s <= 2 * peak_t;
  return c;
}

namespace {

// Renders `scene` small under a black sky and a sun; true when every pixel is finite and
// something was lit, else throws saying which. A sky would light the background alone; the sun
// needs a surface facing it, and the mean normal of a closed object in one voxel (a far group at
// a huge lambda) is the average of all its sides: the sun lights it from some directions only,
// so two opposite suns.
bool RendersFinite(const RenderScene& scene, const runtime::Camera& camera) {
  runtime::RenderSettings s;
  s.width = 24, s.height = 24, s.spp = 2;
  runtime::Image image;
  for (const float sign : {1.0f, -1.0f}) {
    const runtime::Image lit =
        runtime::RenderImage(scene, camera, runtime::Environment{{0, 0, 0}},
                             {{0.3f * sign, 1 * sign, 0.5f * sign}, {1, 1, 1}}, s);
    if (image.rgb.empty())
      image = lit;
    else
      for (std::size_t i = 0; i < image.rgb.size(); ++i) image.rgb[i] += lit.rgb[i];
  }
  if (!AllFinite(image)) throw std::runtime_error("NaN or infinite pixels");
  if (!(MeanValue(image) > 0)) throw std::runtime_error("a black image");
  return true;
}

void WriteObj(const TriangleMesh& mesh, const std::filesystem::path& obj) {
  const std::filesystem::path mtl = std::filesystem::path(obj).replace_extension(".mtl");
  format::WriteFileAtomically(obj, baker::ObjText(mesh, mtl.filename().string()));
  format::WriteFileAtomically(mtl, baker::MtlText(mesh.materials));
}

// A scene of `objects` placed by their OBJ files, prepared at `lambda` for a camera looking at
// the origin from +z; whether it renders finite pixels.
bool SceneRendersFinite(const std::filesystem::path& dir, const std::string& name,
                        const std::vector<std::pair<std::string, TriangleMesh>>& objects,
                        double lambda) {
  std::string meshes, nodes;
  for (const auto& [object, mesh] : objects) {
    WriteObj(mesh, dir / (object + ".obj"));
    meshes += std::string(meshes.empty() ? "" : ",") + "{\"name\":\"" + object + "\",\"path\":\"" +
              object + ".obj\"}";
    nodes += std::string(nodes.empty() ? "" : ",") + "{\"name\":\"" + object + "\",\"mesh\":\"" +
             object + "\"}";
  }
  const std::filesystem::path path = dir / (name + ".json");
  format::WriteFileAtomically(
      path, "{\"svolod_scene\":1,\"meshes\":[" + meshes + "],\"nodes\":[" + nodes + "]}");
  scene::PrepareOptions o;
  o.lod.lambda = lambda;
  o.camera = LookAt({0, 0.5f, 6}, {0, 0, 0}, 40);
  o.width = o.height = 24;
  o.cache_dir = dir / "cache";
  const scene::PreparedScene p = scene::PrepareScene(scene::LoadScene(path), o);
  return RendersFinite(*p.render, o.camera);
}

}  // namespace

StabilityCase Extremes(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  StabilityCase c;
  c.failure_mode = "extremes";
  c.criterion = "each bakes, or stays triangles, and renders finite pixels";
  const auto run = [&](const char* name, const auto& body) {
    bool ok = false;
    try {
      ok = body();
    } catch (const std::exception& e) {
      c.detail += std::string(c.detail.empty() ? "" : "; ") + name + ": " + e.what();
    }
    c.figures.push_back({name, ok ? 1.0 : 0.0});
  };
  // A sphere of a hundredth of the voxel next to a box: one voxel holds all of it.
  run("sub_voxel_object", [&] {
    const TriangleMesh mesh =
        With(Box({-1, -1, -1}, {1, 1, 1}), SphereAt(0.001f, 8, 16, {1.05f, 0, 0}));
    return RendersFinite(*SvoScene(Bake(mesh, 4, dir, "sub_voxel")),
                         LookAt({2, 1, 5}, {0, 0, 0}, 40));
  });
  // A kilometre box and a millimetre sphere in one bake.
  run("scale_range_1e6", [&] {
    const TriangleMesh mesh =
        With(Box({-500, -500, -500}, {500, 500, 500}), SphereAt(0.001f, 8, 16, {501, 0, 0}));
    return RendersFinite(*SvoScene(Bake(mesh, 8, dir, "scale_range")),
                         LookAt({1000, 600, 2500}, {0, 0, 0}, 40));
  });
  // lambda 10^6: everything one coarse group.
  run("lambda_1e6", [&] {
    return SceneRendersFinite(
        dir, "huge_lambda",
        {{"near", UvSphere(0.5f, 16, 32)}, {"far", SphereAt(0.5f, 16, 32, {1.5f, 0, 0})}}, 1e6);
  });
  // Three quads sharing one edge: tessellation keeps the cage as it is, the bake takes it.
  run("non_manifold_cage", [&] {
    baker::PolyMesh cage;
    cage.positions = {{0, 0, 0},  {0, 1, 0},  {1, 0, 0}, {1, 1, 0},
                      {-1, 0, 0}, {-1, 1, 0}, {0, 0, 1}, {0, 1, 1}};
    cage.face_sizes = {4, 4, 4};
    cage.face_vertices = {0, 2, 3, 1, 0, 1, 5, 4, 0, 6, 7, 1};
    cage.materials.resize(1);
    baker::TessellateOptions t;
    t.level = 2;
    t.allow_nonmanifold = true;
    const TriangleMesh mesh = baker::Tessellate(cage, t, nullptr, nullptr);
    return RendersFinite(*SvoScene(Bake(mesh, 4, dir, "non_manifold")),
                         LookAt({1.5f, 2, 3}, {0, 0.5f, 0.3f}, 50));
  });
  // A group whose geometry has no area (every triangle degenerate): no ray hits it, so it
  // cannot be baked and stays triangles; the other object renders.
  run("empty_group", [&] {
    TriangleMesh flat;
    flat.positions = {{2, 0, 0}, {2, 0, 0}, {2, 0, 0}};
    flat.triangles = {{0, 1, 2}};
    flat.materials.resize(1);
    return SceneRendersFinite(dir, "empty_group",
                              {{"ball", UvSphere(0.5f, 16, 32)}, {"flat", flat}}, 1e6);
  });
  c.passed = std::all_of(c.figures.begin(), c.figures.end(),
                         [](const StabilityFigure& f) { return f.value == 1; });
  return c;
}

std::vector<StabilityCase> RunStabilitySuite(const std::filesystem::path& dir,
                                             runtime::Image* figure4) {
  return {AnisotropicVoxel(figure4),
          GroovedSurface(dir / "grooves"),
          ThinSheets(dir / "sheets"),
          ClosedSurfaces(dir / "closed"),
          Cavity(),
          OverOcclusion(dir / "occlusion"),
          Fireflies(dir / "fireflies"),
          Extremes(dir / "extremes")};
}

}  // namespace svolod::tools
