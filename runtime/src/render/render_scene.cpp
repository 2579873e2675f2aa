#include "svolod/runtime/render_scene.h"

#include "alias_table.h"
#include "svolod/format/split_mix.h"
#include "svolod/runtime/normal_distribution.h"
#include "texture_lookup.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

namespace svolod::runtime {

namespace {

// What a geometry ID of the top scene is, and so which table its index points into.
enum class GeometryKind : std::uint8_t {
  kTriangles,         // triangle_geometries
  kSvoInstance,       // svos
  kTriangleInstance,  // triangle_instances
};

// The intersect context carries the ray cone into the user-geometry callbacks (Embree's way of
// passing per-ray data: a context struct that starts with RTCIntersectContext), and the SVO hit
// back out of them: the callback writes it where it commits a hit, so the last one written is
// the closest SVO hit, which is the ray's hit when Embree's geomID names an SVO. RenderScene
// traces single rays (rtcIntersect1), so the callbacks see one ray at a time.
struct ConeContext {
  RTCIntersectContext context;
  float width, spread;
  bool leaves_surface;
  RayHit svo_hit;

  explicit ConeContext(const SceneRay& ray)
      : width(ray.width), spread(ray.spread), leaves_surface(ray.leaves_surface) {
    rtcInitIntersectContext(&context);
  }
};

struct SvoInstance {
  std::shared_ptr<const SvoObject> svo;
  Transform to_world;
  float scale = 1;        // world units per object unit (for sizes; uniform part)
  bool identity = false;  // in world space already (a scene's LOD groups): no transform
  RTCScene scene = nullptr;
};

// A material's TextureLookup ids (-1: none), DisneyTextures' files.
struct MaterialTextureIds {
  int base_color = -1, roughness = -1, metallic = -1, metallic_roughness = -1, emission = -1,
      alpha = -1;
  bool alpha_from_first_channel = false;
  bool any() const {
    return base_color >= 0 || roughness >= 0 || metallic >= 0 || metallic_roughness >= 0 ||
           emission >= 0 || alpha >= 0;
  }
};

struct TriangleGeometry {
  std::vector<Vec3f> normals;  // world space, may be empty
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<std::uint32_t> triangle_materials;
  std::vector<DisneyMaterial> materials;
  std::vector<int> emitter;  // per triangle: index into the light list or -1; empty: no emitters
  // Textured geometries only (else empty): 3 UVs per triangle, per triangle the UV width of a
  // unit world width (sqrt(uv area / world area)), per material its texture ids.
  std::vector<Vec2f> corner_uvs;
  std::vector<float> uv_per_world;
  std::vector<MaterialTextureIds> material_textures;
  int lowpoly_index = -1;

  std::size_t MaterialOf(std::uint32_t triangle) const {
    const std::uint32_t m = triangle_materials.empty() ? 0 : triangle_materials[triangle];
    return m < materials.size() ? m : 0;
  }
  // The UV at Embree's barycentrics (p = (1 - u - v) p0 + u p1 + v p2); textured only.
  Vec2f Uv(std::uint32_t triangle, float u, float v) const {
    const Vec2f* c = &corner_uvs[3 * static_cast<std::size_t>(triangle)];
    const float w = 1 - u - v;
    return {w * c[0].x + u * c[1].x + v * c[2].x, w * c[0].y + u * c[1].y + v * c[2].y};
  }
  // Coverage (DisneyMaterial::alpha_mode) at a point of a triangle; xi in [0, 1) draws BLEND.
  // The alpha texture is read at its finest level, so a cut-out keeps its edges at any distance.
  bool Covers(const TextureLookup& textures, std::uint32_t triangle, float u, float v,
              float xi) const {
    const std::size_t m = MaterialOf(triangle);
    const DisneyMaterial& material = materials[m];
    if (material.alpha_mode == AlphaMode::kOpaque) return true;
    float alpha = material.alpha;
    if (!corner_uvs.empty() && material_textures[m].alpha >= 0) {
      const Vec2f uv = Uv(triangle, u, v);
      alpha *= textures.LookupAlpha(material_textures[m].alpha, uv.x, uv.y, 0,
                                    material_textures[m].alpha_from_first_channel);
    }
    return material.alpha_mode == AlphaMode::kMask ? alpha >= material.alpha_cutoff : xi < alpha;
  }
};

// A mesh that several instances share (AddTriangleMesh): its geometry in object space (its
// uv_per_world per object unit), one Embree scene, and its vertices (Embree's buffer) for bounds.
struct SharedMesh {
  TriangleGeometry geometry;
  RTCScene scene = nullptr;
  const float* vertices = nullptr;
  std::size_t vertex_count = 0;
};

struct TriangleInstance {
  int mesh = 0;
  Transform to_world;
};

// An emissive triangle of the light list, in world space.
struct Emitter {
  Vec3f p0, p1, p2;
  Vec3f n;  // unit geometric normal
  Vec3f emission;
  float area = 0;
  // A textured emitter: emission times its texture at the UV of the point, and the radiance its
  // power is taken from, the emission times the texture's mean over the triangle.
  int texture = -1;
  Vec2f uv0, uv1, uv2;
  Vec3f mean_emission;
};

// What the coverage filter of a triangle geometry reads: the scene's geometry tables (stable
// once committed, unlike their elements' addresses while geometries are added) and the textures.
struct CoverageTarget {
  const std::vector<TriangleGeometry>* plain;
  const std::vector<SharedMesh>* shared;
  bool is_shared;
  std::size_t index;
  const TextureLookup* textures;
  const TriangleGeometry& geometry() const {
    return is_shared ? (*shared)[index].geometry : (*plain)[index];
  }
};

// Embree's intersect and occluded filter for geometries with coverage: a candidate hit where
// the surface is not there is rejected, and the ray goes on to the next.
void CoverageFilter(const RTCFilterFunctionNArguments* args) {
  const auto* target = static_cast<const CoverageTarget*>(args->geometryUserPtr);
  const TriangleGeometry& g = target->geometry();
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const unsigned prim = RTCHitN_primID(args->hit, args->N, i);
    RTCRayN* r = args->ray;
    const unsigned n = args->N;
    const float ray[6] = {RTCRayN_org_x(r, n, i), RTCRayN_org_y(r, n, i), RTCRayN_org_z(r, n, i),
                          RTCRayN_dir_x(r, n, i), RTCRayN_dir_y(r, n, i), RTCRayN_dir_z(r, n, i)};
    const float xi = format::CoverageDraw(prim, ray);
    if (!g.Covers(*target->textures, prim, RTCHitN_u(args->hit, args->N, i),
                  RTCHitN_v(args->hit, args->N, i), xi))
      args->valid[i] = 0;
  }
}

// What Embree keeps of an SVO hit: which geometry and instance, and n_geom (object space). The
// rest stays in the context (ConeContext::svo_hit).
void StoreSvoHit(RTCHitN* hit, unsigned n, unsigned i, const RayHit& h, unsigned geom_id,
                 unsigned inst_id) {
  RTCHitN_Ng_x(hit, n, i) = h.n_geom[0];
  RTCHitN_Ng_y(hit, n, i) = h.n_geom[1];
  RTCHitN_Ng_z(hit, n, i) = h.n_geom[2];
  RTCHitN_u(hit, n, i) = 0;
  RTCHitN_v(hit, n, i) = 0;
  RTCHitN_primID(hit, n, i) = 0;
  RTCHitN_geomID(hit, n, i) = geom_id;
  RTCHitN_instID(hit, n, i, 0) = inst_id;
}

Ray ObjectRay(RTCRayN* ray, unsigned n, unsigned i, const ConeContext* cone) {
  Ray r;
  r.origin = {RTCRayN_org_x(ray, n, i), RTCRayN_org_y(ray, n, i), RTCRayN_org_z(ray, n, i)};
  r.direction = {RTCRayN_dir_x(ray, n, i), RTCRayN_dir_y(ray, n, i), RTCRayN_dir_z(ray, n, i)};
  // Instancing hands over the direction transformed but not renormalized: t stays the world t,
  // so the cone's width + t * spread stays valid; only the footprint's object size changes.
  const float len = std::sqrt(r.direction[0] * r.direction[0] + r.direction[1] * r.direction[1] +
                              r.direction[2] * r.direction[2]);
  r.tmin = RTCRayN_tnear(ray, n, i);
  r.tmax = RTCRayN_tfar(ray, n, i);
  if (cone) {
    r.width = cone->width * len;
    r.spread = cone->spread * len;
    r.leaves_surface = cone->leaves_surface;
  }
  return r;
}

// One user primitive per subtree of the SVO (SvoObject::subtree_count).
void SvoBounds(const RTCBoundsFunctionArguments* args) {
  const auto* svo = static_cast<const SvoObject*>(args->geometryUserPtr);
  const Bounds b = svo->subtree_bounds(args->primID);
  args->bounds_o->lower_x = b.min[0], args->bounds_o->lower_y = b.min[1];
  args->bounds_o->lower_z = b.min[2];
  args->bounds_o->upper_x = b.max[0], args->bounds_o->upper_y = b.max[1];
  args->bounds_o->upper_z = b.max[2];
}

void SvoIntersect(const RTCIntersectFunctionNArguments* args) {
  const auto* svo = static_cast<const SvoObject*>(args->geometryUserPtr);
  auto* cone = reinterpret_cast<ConeContext*>(args->context);
  RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, args->N);
  RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, args->N);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const auto h = svo->IntersectSubtree(args->primID, ObjectRay(ray, args->N, i, cone));
    if (!h) continue;
    RTCRayN_tfar(ray, args->N, i) = h->t;
    StoreSvoHit(hit, args->N, i, *h, args->geomID, args->context->instID[0]);
    cone->svo_hit = *h;
  }
}

void SvoOccluded(const RTCOccludedFunctionNArguments* args) {
  const auto* svo = static_cast<const SvoObject*>(args->geometryUserPtr);
  const auto* cone = reinterpret_cast<const ConeContext*>(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    if (svo->OccludedSubtree(args->primID, ObjectRay(args->ray, args->N, i, cone)))
      RTCRayN_tfar(args->ray, args->N, i) = -std::numeric_limits<float>::infinity();
  }
}

bool MemoryMonitor(void* user, ssize_t bytes, bool /*post*/) {
  static_cast<std::atomic<std::int64_t>*>(user)->fetch_add(bytes);
  return true;
}

}  // namespace

struct RenderScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::atomic<std::int64_t> embree_bytes{0};
  std::vector<TriangleGeometry> triangle_geometries;  // indexed by geomID of the top scene
  std::vector<GeometryKind> geometry_kind;
  std::vector<int> geometry_index;  // into triangle_geometries, svos or triangle_instances
  std::vector<SvoInstance> svos;
  std::vector<SharedMesh> shared_meshes;
  std::vector<TriangleInstance> triangle_instances;
  std::vector<Emitter> emitters;
  TextureLookup textures;
  std::vector<std::unique_ptr<CoverageTarget>> coverage_targets;
  // The light list's discrete distribution (built by Commit): an alias table over emitters and
  // each emitter's density per area, P(i) / area_i.
  AliasTable emitter_table;
  std::vector<float> emitter_pdf_area;
  std::uint64_t triangle_bytes = 0, material_bytes = 0, triangles = 0;
  Vec3f lo{1e30f, 1e30f, 1e30f}, hi{-1e30f, -1e30f, -1e30f};

  void Grow(Vec3f p) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  // The coverage filter's target for the next plain (or shared) geometry, or null when none of
  // its materials lets rays through.
  const CoverageTarget* NextCoverage(std::span<const DisneyMaterial> materials, bool is_shared) {
    if (std::none_of(materials.begin(), materials.end(),
                     [](const DisneyMaterial& m) { return m.alpha_mode != AlphaMode::kOpaque; }))
      return nullptr;
    coverage_targets.push_back(std::make_unique<CoverageTarget>(
        CoverageTarget{&triangle_geometries, &shared_meshes, is_shared,
                       is_shared ? shared_meshes.size() : triangle_geometries.size(), &textures}));
    return coverage_targets.back().get();
  }
  void Register(unsigned id, GeometryKind kind, int index) {
    if (geometry_kind.size() <= id) geometry_kind.resize(id + 1), geometry_index.resize(id + 1);
    geometry_kind[id] = kind;
    geometry_index[id] = index;
  }
  // The per-triangle tables of a geometry, normals and areas through to_world; the light list
  // too when with_emitters (needs world-space positions).
  TriangleGeometry MakeGeometry(std::span<const Vec3f> positions, std::span<const Vec3f> normals,
                                std::span<const std::array<std::uint32_t, 3>> triangles,
                                std::span<const std::uint32_t> triangle_materials,
                                std::span<const DisneyMaterial> materials,
                                const Transform& to_world, std::span<const Vec2f> corner_uvs,
                                std::span<const DisneyTextures> texture_files, bool with_emitters);
};

RenderScene::RenderScene() : impl_(std::make_unique<Impl>()) {
  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device) throw std::runtime_error("cannot create an Embree device");
  rtcSetDeviceMemoryMonitorFunction(impl_->device, MemoryMonitor, &impl_->embree_bytes);
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
}

RenderScene::~RenderScene() {
  for (SvoInstance& s : impl_->svos)
    if (s.scene) rtcReleaseScene(s.scene);
  for (SharedMesh& m : impl_->shared_meshes) rtcReleaseScene(m.scene);
  rtcReleaseScene(impl_->scene);
  rtcReleaseDevice(impl_->device);
}

TriangleGeometry RenderScene::Impl::MakeGeometry(
    std::span<const Vec3f> positions, std::span<const Vec3f> normals,
    std::span<const std::array<std::uint32_t, 3>> tris,
    std::span<const std::uint32_t> triangle_materials, std::span<const DisneyMaterial> materials,
    const Transform& to_world, std::span<const Vec2f> corner_uvs,
    std::span<const DisneyTextures> texture_files, bool with_emitters) {
  TriangleGeometry t;
  for (const Vec3f& n : normals) t.normals.push_back(to_world.Normal(n));
  t.triangles.assign(tris.begin(), tris.end());
  t.triangle_materials.assign(triangle_materials.begin(), triangle_materials.end());
  t.materials.assign(materials.begin(), materials.end());
  if (t.materials.empty()) t.materials.emplace_back();
  // Textures: only with a UV per corner and at least one readable file.
  if (corner_uvs.size() == 3 * tris.size() && !texture_files.empty()) {
    bool any = false;
    for (std::size_t m = 0; m < t.materials.size(); ++m) {
      MaterialTextureIds ids;
      if (m < texture_files.size()) {
        const DisneyTextures& x = texture_files[m];
        ids = {textures.Register(x.base_color), textures.Register(x.roughness),
               textures.Register(x.metallic),   textures.Register(x.metallic_roughness),
               textures.Register(x.emission),   textures.Register(x.alpha),
               x.alpha_from_first_channel};
      }
      any = any || ids.any();
      t.material_textures.push_back(ids);
    }
    if (any) {
      t.corner_uvs.assign(corner_uvs.begin(), corner_uvs.end());
      t.uv_per_world.resize(tris.size());
      for (std::size_t i = 0; i < tris.size(); ++i) {
        const auto& tri = tris[i];
        const Vec3f p0 = to_world.Point(positions[tri[0]]);
        const float area = Length(
            Cross(to_world.Point(positions[tri[1]]) - p0, to_world.Point(positions[tri[2]]) - p0));
        const Vec2f a = corner_uvs[3 * i], b = corner_uvs[3 * i + 1], c = corner_uvs[3 * i + 2];
        const float uv_area = std::abs((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x));
        t.uv_per_world[i] = area > 0 ? std::sqrt(uv_area / area) : 0;
      }
    } else {
      t.material_textures.clear();
    }
  }
  // Emissive triangles join the light list, in world space.
  for (std::size_t i = 0; with_emitters && i < t.triangles.size(); ++i) {
    const std::size_t mi = t.MaterialOf(static_cast<std::uint32_t>(i));
    const Vec3f emission = t.materials[mi].emission;
    if (!(Luminance(emission) > 0)) continue;
    Emitter e;
    const auto& tri = t.triangles[i];
    e.p0 = to_world.Point(positions[tri[0]]);
    e.p1 = to_world.Point(positions[tri[1]]);
    e.p2 = to_world.Point(positions[tri[2]]);
    const Vec3f c = Cross(e.p1 - e.p0, e.p2 - e.p0);
    e.area = 0.5f * Length(c);
    if (!(e.area > 0)) continue;  // degenerate: no power, and rays cannot hit it
    e.n = Normalize(c);
    e.emission = emission;
    e.mean_emission = emission;
    if (!t.corner_uvs.empty() && t.material_textures[mi].emission >= 0) {
      // The texture's mean over the triangle: one lookup at the UV centroid, filtered over a
      // square of the triangle's UV area.
      e.texture = t.material_textures[mi].emission;
      e.uv0 = t.corner_uvs[3 * i], e.uv1 = t.corner_uvs[3 * i + 1], e.uv2 = t.corner_uvs[3 * i + 2];
      const float uv_area = 0.5f * std::abs((e.uv1.x - e.uv0.x) * (e.uv2.y - e.uv0.y) -
                                            (e.uv1.y - e.uv0.y) * (e.uv2.x - e.uv0.x));
      float mean[3] = {0, 0, 0};
      (void)textures.Lookup(e.texture, (e.uv0.x + e.uv1.x + e.uv2.x) / 3,
                            (e.uv0.y + e.uv1.y + e.uv2.y) / 3, std::sqrt(uv_area), 3, mean,
                            /*srgb_to_linear=*/true);
      e.mean_emission = {emission.x * mean[0], emission.y * mean[1], emission.z * mean[2]};
      if (!(Luminance(e.mean_emission) > 0)) continue;  // dark here: never chosen, MIS weight 1
    }
    if (t.emitter.empty()) t.emitter.assign(t.triangles.size(), -1);
    t.emitter[i] = static_cast<int>(emitters.size());
    emitters.push_back(e);
  }
  triangle_bytes += positions.size() * sizeof(Vec3f) + t.normals.size() * sizeof(Vec3f) +
                    tris.size() * sizeof(tris[0]) + t.corner_uvs.size() * sizeof(Vec2f) +
                    t.uv_per_world.size() * sizeof(float);
  material_bytes += t.triangle_materials.size() * sizeof(std::uint32_t) +
                    t.materials.size() * sizeof(DisneyMaterial) +
                    t.material_textures.size() * sizeof(t.material_textures[0]);
  return t;
}

namespace {

// A committed triangle geometry of positions through to_world, with the coverage filter when
// `coverage` is not null; returns Embree's vertex buffer.
const float* NewTriangleGeometry(RTCDevice device, RTCScene scene, std::span<const Vec3f> positions,
                                 std::span<const std::array<std::uint32_t, 3>> triangles,
                                 const Transform& to_world, const CoverageTarget* coverage,
                                 unsigned* id) {
  RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  if (coverage) {
    rtcSetGeometryUserData(g, const_cast<CoverageTarget*>(coverage));
    rtcSetGeometryIntersectFilterFunction(g, CoverageFilter);
    rtcSetGeometryOccludedFilterFunction(g, CoverageFilter);
  }
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
      g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), positions.size()));
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const Vec3f p = to_world.Point(positions[i]);
    v[3 * i] = p.x, v[3 * i + 1] = p.y, v[3 * i + 2] = p.z;
  }
  auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), triangles.size()));
  std::memcpy(idx, triangles.data(), triangles.size() * sizeof(triangles[0]));
  rtcCommitGeometry(g);
  *id = rtcAttachGeometry(scene, g);
  rtcReleaseGeometry(g);  // the scene keeps it, and its buffers, alive
  return v;
}

}  // namespace

void RenderScene::AddTriangles(std::span<const Vec3f> positions, std::span<const Vec3f> normals,
                               std::span<const std::array<std::uint32_t, 3>> triangles,
                               std::span<const std::uint32_t> triangle_materials,
                               std::span<const DisneyMaterial> materials, const Transform& to_world,
                               std::span<const Vec2f> corner_uvs,
                               std::span<const DisneyTextures> textures, int lowpoly_index) {
  unsigned id = 0;
  const float* v = NewTriangleGeometry(impl_->device, impl_->scene, positions, triangles, to_world,
                                       impl_->NextCoverage(materials, false), &id);
  for (std::size_t i = 0; i < positions.size(); ++i)
    impl_->Grow({v[3 * i], v[3 * i + 1], v[3 * i + 2]});
  TriangleGeometry t =
      impl_->MakeGeometry(positions, normals, triangles, triangle_materials, materials, to_world,
                          corner_uvs, textures, /*with_emitters=*/true);
  t.lowpoly_index = lowpoly_index;
  impl_->triangles += triangles.size();
  impl_->triangle_geometries.push_back(std::move(t));
  impl_->Register(id, GeometryKind::kTriangles,
                  static_cast<int>(impl_->triangle_geometries.size() - 1));
}

int RenderScene::AddTriangleMesh(std::span<const Vec3f> positions, std::span<const Vec3f> normals,
                                 std::span<const std::array<std::uint32_t, 3>> triangles,
                                 std::span<const std::uint32_t> triangle_materials,
                                 std::span<const DisneyMaterial> materials,
                                 std::span<const Vec2f> corner_uvs,
                                 std::span<const DisneyTextures> textures) {
  SharedMesh mesh;
  mesh.scene = rtcNewScene(impl_->device);
  rtcSetSceneFlags(mesh.scene, RTC_SCENE_FLAG_ROBUST);
  unsigned id = 0;
  mesh.vertices =
      NewTriangleGeometry(impl_->device, mesh.scene, positions, triangles, Transform::Identity(),
                          impl_->NextCoverage(materials, true), &id);
  mesh.vertex_count = positions.size();
  rtcCommitScene(mesh.scene);
  mesh.geometry =
      impl_->MakeGeometry(positions, normals, triangles, triangle_materials, materials,
                          Transform::Identity(), corner_uvs, textures, /*with_emitters=*/false);
  impl_->shared_meshes.push_back(std::move(mesh));
  return static_cast<int>(impl_->shared_meshes.size() - 1);
}

namespace {

// An Embree instance of `object` in `top` with a row-major 3x4 transform; returns its geomID.
unsigned AttachInstance(RTCDevice device, RTCScene top, RTCScene object,
                        const Transform& to_world) {
  RTCGeometry instance = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_INSTANCE);
  rtcSetGeometryInstancedScene(instance, object);
  rtcSetGeometryTransform(instance, 0, RTC_FORMAT_FLOAT3X4_ROW_MAJOR, &to_world.m[0][0]);
  rtcCommitGeometry(instance);
  const unsigned id = rtcAttachGeometry(top, instance);
  rtcReleaseGeometry(instance);
  return id;
}

}  // namespace

void RenderScene::AddTriangleInstance(int mesh, const Transform& to_world) {
  if (mesh < 0 || static_cast<std::size_t>(mesh) >= impl_->shared_meshes.size())
    throw std::invalid_argument("AddTriangleInstance: no such mesh");
  const SharedMesh& m = impl_->shared_meshes[static_cast<std::size_t>(mesh)];
  const unsigned id = AttachInstance(impl_->device, impl_->scene, m.scene, to_world);
  for (std::size_t i = 0; i < m.vertex_count; ++i)
    impl_->Grow(to_world.Point({m.vertices[3 * i], m.vertices[3 * i + 1], m.vertices[3 * i + 2]}));
  impl_->triangles += m.geometry.triangles.size();
  impl_->triangle_instances.push_back({mesh, to_world});
  impl_->Register(id, GeometryKind::kTriangleInstance,
                  static_cast<int>(impl_->triangle_instances.size() - 1));
}

void RenderScene::AddSvo(std::shared_ptr<const SvoObject> svo, const Transform& to_world) {
  SvoInstance inst;
  inst.svo = std::move(svo);
  inst.to_world = to_world;
  inst.scale = std::cbrt(std::abs(to_world.Determinant()));
  RTCGeometry user = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_USER);
  rtcSetGeometryUserPrimitiveCount(user, static_cast<unsigned>(inst.svo->subtree_count()));
  rtcSetGeometryUserData(user, const_cast<SvoObject*>(inst.svo.get()));
  rtcSetGeometryBoundsFunction(user, SvoBounds, nullptr);
  rtcSetGeometryIntersectFunction(user, SvoIntersect);
  rtcSetGeometryOccludedFunction(user, SvoOccluded);
  rtcCommitGeometry(user);
  // An SVO already in world space (a scene's LOD groups are baked there) goes into the top
  // scene itself: an instance would cost every ray that reaches it a transform and a descent
  // into a one-primitive BVH before the callback.
  unsigned id = 0;
  const Transform identity = Transform::Identity();
  inst.identity = std::memcmp(&to_world.m, &identity.m, sizeof to_world.m) == 0;
  if (inst.identity) {
    id = rtcAttachGeometry(impl_->scene, user);
    rtcReleaseGeometry(user);
  } else {
    inst.scene = rtcNewScene(impl_->device);
    rtcAttachGeometry(inst.scene, user);
    rtcReleaseGeometry(user);
    rtcCommitScene(inst.scene);
    id = AttachInstance(impl_->device, impl_->scene, inst.scene, to_world);
  }
  const Bounds b = inst.svo->bounds();
  for (int corner = 0; corner < 8; ++corner)
    impl_->Grow(
        to_world.Point({(corner & 1) ? b.max[0] : b.min[0], (corner & 2) ? b.max[1] : b.min[1],
                        (corner & 4) ? b.max[2] : b.min[2]}));
  impl_->svos.push_back(std::move(inst));
  impl_->Register(id, GeometryKind::kSvoInstance, static_cast<int>(impl_->svos.size() - 1));
}

void RenderScene::Commit() {
  // The power light sampler: P(i) = area_i lum_i / sum_j area_j lum_j, so P(i) / area_i =
  // lum_i / sum: the density per area is proportional to the emitted radiance.
  const std::size_t n = impl_->emitters.size();
  std::vector<double> power(n);
  double total = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Emitter& e = impl_->emitters[i];
    power[i] = static_cast<double>(e.area) * Luminance(e.mean_emission);
    total += power[i];
  }
  impl_->emitter_table = AliasTable(power);
  impl_->emitter_pdf_area.assign(n, 0.0f);
  for (std::size_t i = 0; i < n; ++i)
    impl_->emitter_pdf_area[i] =
        static_cast<float>(Luminance(impl_->emitters[i].mean_emission) / total);
  rtcCommitScene(impl_->scene);
  if (const RTCError e = rtcGetDeviceError(impl_->device); e != RTC_ERROR_NONE)
    throw std::runtime_error("Embree failed to build the scene (error " +
                             std::to_string(static_cast<int>(e)) + ")");
}

namespace {

void Fill(RTCRay& r, const SceneRay& ray) {
  r.org_x = ray.origin.x, r.org_y = ray.origin.y, r.org_z = ray.origin.z;
  r.dir_x = ray.direction.x, r.dir_y = ray.direction.y, r.dir_z = ray.direction.z;
  r.tnear = ray.tmin;
  r.tfar = ray.tmax;
  r.time = 0;
  r.mask = ~0u;
  r.id = 0;
  r.flags = 0;
}

}  // namespace

std::optional<SceneHit> RenderScene::Intersect(const SceneRay& ray) const {
  ConeContext cone(ray);
  RTCRayHit rh;
  Fill(rh.ray, ray);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &cone.context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  SceneHit h;
  h.t = rh.ray.tfar;
  h.p = ray.origin + ray.direction * h.t;
  const bool instanced = rh.hit.instID[0] != RTC_INVALID_GEOMETRY_ID;
  const unsigned top_id = instanced ? rh.hit.instID[0] : rh.hit.geomID;
  if (impl_->geometry_kind[top_id] == GeometryKind::kSvoInstance) {
    const SvoInstance& inst = impl_->svos[static_cast<std::size_t>(impl_->geometry_index[top_id])];
    const RayHit& svo_hit = cone.svo_hit;
    const auto shading = inst.svo->ShadingAt(svo_hit);
    h.svo = true;
    h.svo_index = impl_->geometry_index[top_id];
    h.n_geom_object = {rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z};
    h.to_world = inst.identity ? nullptr : &inst.to_world;
    h.n_geom = inst.identity ? h.n_geom_object : inst.to_world.Normal(h.n_geom_object);
    h.n_shade = h.n_geom;
    h.node_size = inst.scale * inst.svo->root_size() / static_cast<float>(1u << svo_hit.level);
    h.exit_offset = inst.scale * svo_hit.exit_offset;
    if (shading) {
      h.material = MaterialFromBrdf(shading->brdf);
      h.distribution = shading->distribution;
      h.normal_params = shading->normal_params;
    }
    return h;
  }
  // Plain triangles live in world space; a shared mesh's instance hit reports Ng in object
  // space, its normals and UV scale are per object unit, and the instance maps them to world.
  const bool shared = impl_->geometry_kind[top_id] == GeometryKind::kTriangleInstance;
  const TriangleInstance* inst =
      shared ? &impl_->triangle_instances[static_cast<std::size_t>(impl_->geometry_index[top_id])]
             : nullptr;
  const TriangleGeometry& g =
      shared ? impl_->shared_meshes[static_cast<std::size_t>(inst->mesh)].geometry
             : impl_->triangle_geometries[static_cast<std::size_t>(impl_->geometry_index[top_id])];
  const Vec3f ng = Normalize(Vec3f{rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z});
  // As the transformed vertices wind (cof(M) n, no flip for det < 0), like AddTriangles.
  const Vec3f ng_world = shared ? inst->to_world.CofactorTimes(ng) : ng;
  h.n_geom = shared ? Normalize(ng_world) : ng;
  h.n_shade = h.n_geom;
  h.lowpoly_index = g.lowpoly_index;
  const auto& tri = g.triangles[rh.hit.primID];
  if (!g.normals.empty()) {
    const float u = rh.hit.u, v = rh.hit.v, w = 1 - u - v;
    // A shared mesh's normals go to world space first, as AddTriangles stores them.
    auto normal = [&](std::uint32_t i) {
      return shared ? inst->to_world.Normal(g.normals[i]) : g.normals[i];
    };
    const Vec3f n = normal(tri[0]) * w + normal(tri[1]) * u + normal(tri[2]) * v;
    if (Dot(n, n) > 0) h.n_shade = Normalize(n);
  }
  const std::size_t material = g.MaterialOf(rh.hit.primID);
  h.material = g.materials[material];
  if (!g.corner_uvs.empty()) {
    const MaterialTextureIds& ids = g.material_textures[material];
    if (ids.any()) {
      // The barycentric UV and the footprint's width in UV units, as the baker filters
      // (sample_six_axes.cpp: sqrt(uv area / area) x width).
      const Vec2f uv = g.Uv(rh.hit.primID, rh.hit.u, rh.hit.v);
      const float s = uv.x, r = uv.y;
      // A shared mesh's UV per object unit, over the square root of the instance's area scale.
      const float area_scale = shared ? Length(ng_world) : 1.0f;
      const float uv_per_world =
          area_scale > 0 ? g.uv_per_world[rh.hit.primID] / std::sqrt(area_scale) : 0.0f;
      const float width = std::max(0.0f, (ray.width + h.t * ray.spread) * uv_per_world);
      DisneyMaterial& m = h.material;
      float rgb[3];
      if (impl_->textures.Lookup(ids.base_color, s, r, width, 3, rgb, /*srgb_to_linear=*/true))
        for (int c = 0; c < 3; ++c) m.base_color[c] *= rgb[c];
      if (impl_->textures.Lookup(ids.metallic_roughness, s, r, width, 3, rgb, false)) {
        m.roughness *= rgb[1];
        m.metallic *= rgb[2];
      }
      (void)impl_->textures.Lookup(ids.roughness, s, r, width, 1, &m.roughness, false);
      (void)impl_->textures.Lookup(ids.metallic, s, r, width, 1, &m.metallic, false);
      // Emission unfiltered, as SampleEmitter draws it: with the cone's blur here and point
      // values there, MIS would weigh two different lights (measured: 1.4% too bright under
      // a half-lit lamp).
      if (impl_->textures.Lookup(ids.emission, s, r, 0, 3, rgb, /*srgb_to_linear=*/true))
        m.emission = {m.emission.x * rgb[0], m.emission.y * rgb[1], m.emission.z * rgb[2]};
      auto unit = [](float x) { return std::clamp(x, 0.0f, 1.0f); };
      for (float& c : m.base_color) c = unit(c);
      m.roughness = unit(m.roughness);
      m.metallic = unit(m.metallic);
    }
  }
  if (!g.emitter.empty()) h.emitter = g.emitter[rh.hit.primID];
  return h;
}

bool RenderScene::Occluded(const SceneRay& ray) const {
  ConeContext cone(ray);
  RTCRay r;
  Fill(r, ray);
  rtcOccluded1(impl_->scene, &cone.context, &r);
  return r.tfar == -std::numeric_limits<float>::infinity();
}

std::size_t RenderScene::emitter_count() const {
  return impl_->emitter_pdf_area.size();
}

std::optional<EmitterSample> RenderScene::SampleEmitter(float u_choice, Vec2f u) const {
  const std::size_t n = impl_->emitter_pdf_area.size();
  if (n == 0) return std::nullopt;
  if (impl_->emitter_table.size() != n) return std::nullopt;  // no emitter has power
  const std::size_t i = impl_->emitter_table.Sample(u_choice);
  const Emitter& e = impl_->emitters[i];
  // Uniform barycentrics by Heitz's low-distortion square-to-triangle map (pbrt-v4's
  // SampleUniformTriangle, PBR 4th ed. Section 6.5.4).
  float b0, b1;
  if (u.x < u.y) {
    b0 = u.x / 2;
    b1 = u.y - b0;
  } else {
    b1 = u.y / 2;
    b0 = u.x - b1;
  }
  EmitterSample s;
  s.p = e.p0 * b0 + e.p1 * b1 + e.p2 * (1 - b0 - b1);
  s.n = e.n;
  s.emission = e.emission;
  float rgb[3];
  const float b2 = 1 - b0 - b1;
  const Vec2f uv = {e.uv0.x * b0 + e.uv1.x * b1 + e.uv2.x * b2,
                    e.uv0.y * b0 + e.uv1.y * b1 + e.uv2.y * b2};
  if (e.texture >= 0 && impl_->textures.Lookup(e.texture, uv.x, uv.y, 0, 3, rgb, true))
    s.emission = {s.emission.x * rgb[0], s.emission.y * rgb[1], s.emission.z * rgb[2]};
  s.pdf_area = impl_->emitter_pdf_area[i];
  return s;
}

float RenderScene::EmitterPdfArea(const SceneHit& hit) const {
  if (hit.emitter < 0 || static_cast<std::size_t>(hit.emitter) >= impl_->emitter_pdf_area.size())
    return 0;
  return impl_->emitter_pdf_area[static_cast<std::size_t>(hit.emitter)];
}

Vec3f SampleHitNormal(const SceneHit& hit, Vec3f u) {
  if (!hit.svo) return hit.n_shade;
  const Vec3f mean = hit.n_geom_object;
  const auto& p = hit.normal_params;
  Vec3f n = mean;
  switch (hit.distribution) {
    case format::Distribution::kVmf:
      n = SampleVmf(mean, p[0], {u.x, u.y});
      break;
    case format::Distribution::kEllipse:
      n = SampleEllipse(mean, p[0], p[1], p[2], {u.x, u.y});
      break;
    case format::Distribution::kGauss:
      n = SampleGauss(mean, p.data(), u);
      break;
  }
  return hit.to_world ? hit.to_world->Normal(n) : n;
}

Vec3f RenderScene::bounds_min() const {
  return impl_->lo;
}
Vec3f RenderScene::bounds_max() const {
  return impl_->hi;
}
std::uint64_t RenderScene::triangle_count() const {
  return impl_->triangles;
}

SceneMemory RenderScene::memory() const {
  SceneMemory m;
  m.triangle_bytes = impl_->triangle_bytes + static_cast<std::uint64_t>(std::max<std::int64_t>(
                                                 0, impl_->embree_bytes.load()));
  m.material_bytes = impl_->material_bytes;
  for (const SvoInstance& s : impl_->svos) {
    m.svo_bytes += s.svo->file_bytes() - s.svo->material_bytes();
    m.material_bytes += s.svo->material_bytes();
  }
  return m;
}

}  // namespace svolod::runtime
