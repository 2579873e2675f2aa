// Example: a renderer embedding svolod's runtime in its own Embree scene.
//
// The renderer owns the Embree device and scene and its own triangles (a ground quad); a baked
// .svo joins them as Embree user geometry whose callbacks call SvoObject::Intersect and
// SvoObject::Occluded on the memory-mapped file. It traces a camera ray onto the SVO, shades the
// hit with the voxel's filtered Disney parameters, leaves the surface with runtime::SpawnRay
// towards a light, and checks that the SVO shadows the ground below it. Exits 1 when any answer
// is not the expected one.
//
//   embed_runtime FILE.svo    (a closed object, such as pipeline_examples' write_sphere_svo)
#include <embree3/rtcore.h>

#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <optional>

#include "svolod/runtime/disney_brdf.h"
#include "svolod/runtime/path_tracer.h"
#include "svolod/runtime/svo_object.h"

namespace {

using svolod::Vec3f;

// Embree's way to hand per-ray data to user geometry: a context that starts with
// RTCIntersectContext. It carries the ray's svolod flags in and the SVO's hit record out.
struct SvoContext {
  RTCIntersectContext embree;
  bool leaves_surface = false;
  std::optional<svolod::runtime::RayHit> hit;
};

svolod::runtime::Ray ToSvoRay(RTCRayN* ray, unsigned n, unsigned i, const SvoContext& context) {
  svolod::runtime::Ray r;
  r.origin = {RTCRayN_org_x(ray, n, i), RTCRayN_org_y(ray, n, i), RTCRayN_org_z(ray, n, i)};
  r.direction = {RTCRayN_dir_x(ray, n, i), RTCRayN_dir_y(ray, n, i), RTCRayN_dir_z(ray, n, i)};
  r.tmin = RTCRayN_tnear(ray, n, i);
  r.tmax = RTCRayN_tfar(ray, n, i);
  r.leaves_surface = context.leaves_surface;
  return r;
}

void SvoBounds(const RTCBoundsFunctionArguments* args) {
  const auto* svo = static_cast<const svolod::runtime::SvoObject*>(args->geometryUserPtr);
  const svolod::runtime::Bounds b = svo->bounds();
  *args->bounds_o = {b.min[0], b.min[1], b.min[2], 0, b.max[0], b.max[1], b.max[2], 0};
}

void SvoIntersect(const RTCIntersectFunctionNArguments* args) {
  const auto* svo = static_cast<const svolod::runtime::SvoObject*>(args->geometryUserPtr);
  auto* context = reinterpret_cast<SvoContext*>(args->context);
  RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, args->N);
  RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, args->N);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const auto h = svo->Intersect(ToSvoRay(ray, args->N, i, *context));
    if (!h) continue;
    RTCRayN_tfar(ray, args->N, i) = h->t;
    RTCHitN_Ng_x(hit, args->N, i) = h->n_geom[0];
    RTCHitN_Ng_y(hit, args->N, i) = h->n_geom[1];
    RTCHitN_Ng_z(hit, args->N, i) = h->n_geom[2];
    RTCHitN_u(hit, args->N, i) = RTCHitN_v(hit, args->N, i) = 0;
    RTCHitN_primID(hit, args->N, i) = args->primID;
    RTCHitN_geomID(hit, args->N, i) = args->geomID;
    RTCHitN_instID(hit, args->N, i, 0) = args->context->instID[0];
    context->hit = h;
  }
}

void SvoOccluded(const RTCOccludedFunctionNArguments* args) {
  const auto* svo = static_cast<const svolod::runtime::SvoObject*>(args->geometryUserPtr);
  const auto* context = reinterpret_cast<const SvoContext*>(args->context);
  for (unsigned i = 0; i < args->N; ++i)
    if (args->valid[i] == -1 && svo->Occluded(ToSvoRay(args->ray, args->N, i, *context)))
      RTCRayN_tfar(args->ray, args->N, i) = -std::numeric_limits<float>::infinity();
}

struct Trace {
  unsigned geom_id = RTC_INVALID_GEOMETRY_ID;
  float t = 0;
  Vec3f ng{0, 0, 0};
  std::optional<svolod::runtime::RayHit> svo_hit;
};

Trace Intersect(RTCScene scene, Vec3f origin, Vec3f direction, bool leaves_surface = false) {
  SvoContext context;
  rtcInitIntersectContext(&context.embree);
  context.leaves_surface = leaves_surface;
  RTCRayHit rh{};
  rh.ray.org_x = origin.x, rh.ray.org_y = origin.y, rh.ray.org_z = origin.z;
  rh.ray.dir_x = direction.x, rh.ray.dir_y = direction.y, rh.ray.dir_z = direction.z;
  rh.ray.tfar = 1e30f;
  rh.ray.mask = ~0u;
  rh.hit.geomID = rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene, &context.embree, &rh);
  Trace t;
  t.geom_id = rh.hit.geomID;
  t.t = rh.ray.tfar;
  t.ng = svolod::Normalize(Vec3f{rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z});
  if (t.geom_id != RTC_INVALID_GEOMETRY_ID) t.svo_hit = context.hit;
  return t;
}

bool Occluded(RTCScene scene, const svolod::runtime::SceneRay& ray) {
  SvoContext context;
  rtcInitIntersectContext(&context.embree);
  context.leaves_surface = ray.leaves_surface;
  RTCRay r{};
  r.org_x = ray.origin.x, r.org_y = ray.origin.y, r.org_z = ray.origin.z;
  r.dir_x = ray.direction.x, r.dir_y = ray.direction.y, r.dir_z = ray.direction.z;
  r.tnear = ray.tmin;
  r.tfar = ray.tmax;
  r.mask = ~0u;
  rtcOccluded1(scene, &context.embree, &r);
  return r.tfar == -std::numeric_limits<float>::infinity();
}

int Check(bool ok, const char* what) {
  std::printf("%s: %s\n", ok ? "ok" : "FAILED", what);
  return ok ? 0 : 1;
}

int Run(const char* path) {
  const auto svo = svolod::runtime::SvoObject::Open(path);
  const svolod::runtime::Bounds b = svo->bounds();
  const Vec3f lo{b.min[0], b.min[1], b.min[2]}, hi{b.max[0], b.max[1], b.max[2]};
  const Vec3f centre = (lo + hi) * 0.5f;
  const float size = svolod::Length(hi - lo);

  RTCDevice device = rtcNewDevice(nullptr);
  RTCScene scene = rtcNewScene(device);
  // The renderer's own triangles: a ground quad just below the SVO.
  const float y = lo.y - 0.05f * size, r = 4 * size;
  RTCGeometry ground = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(ground, RTC_BUFFER_TYPE_VERTEX, 0,
                                                        RTC_FORMAT_FLOAT3, 3 * sizeof(float), 4));
  const float corners[12] = {centre.x - r, y, centre.z - r, centre.x + r, y, centre.z - r,
                             centre.x + r, y, centre.z + r, centre.x - r, y, centre.z + r};
  for (int k = 0; k < 12; ++k) v[k] = corners[k];
  auto* index = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      ground, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), 2));
  const unsigned quads[6] = {0, 2, 1, 0, 3, 2};  // facing +y
  for (int k = 0; k < 6; ++k) index[k] = quads[k];
  rtcCommitGeometry(ground);
  const unsigned ground_id = rtcAttachGeometry(scene, ground);
  rtcReleaseGeometry(ground);
  // The SVO as user geometry over the mapped file.
  RTCGeometry user = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
  rtcSetGeometryUserPrimitiveCount(user, 1);
  rtcSetGeometryUserData(user, svo.get());
  rtcSetGeometryBoundsFunction(user, SvoBounds, nullptr);
  rtcSetGeometryIntersectFunction(user, SvoIntersect);
  rtcSetGeometryOccludedFunction(user, SvoOccluded);
  rtcCommitGeometry(user);
  const unsigned svo_id = rtcAttachGeometry(scene, user);
  rtcReleaseGeometry(user);
  rtcCommitScene(scene);

  int failures = 0;
  // A camera ray from the front onto the SVO's centre, off the voxel grid's planes: a ray
  // exactly along the faces shared by four voxels can pass between slabs that do not reach
  // their voxels' boundary (write_sphere_svo's; the baker joins neighbouring slabs).
  const Vec3f off{0.0131f * size, 0.0071f * size, 0};
  const Vec3f eye = centre + off + Vec3f{0, 0, 2 * size};
  const Trace camera = Intersect(scene, eye, {0, 0, -1});
  failures +=
      Check(camera.geom_id == svo_id && camera.svo_hit.has_value(), "camera ray hits the SVO");
  if (camera.svo_hit) {
    const svolod::runtime::RayHit& h = *camera.svo_hit;
    std::printf("  hit at t %.4f, node %llu (level %u), n_geom %.3f %.3f %.3f\n", h.t,
                static_cast<unsigned long long>(h.node), h.level, h.n_geom[0], h.n_geom[1],
                h.n_geom[2]);
    failures += Check(h.t > 0 && h.t < 2 * size, "the hit lies in front of the eye, on the SVO");
    // Shading: the voxel's filtered Disney parameters, lit by a light towards the eye and up.
    const auto shading = svo->ShadingAt(h);
    failures += Check(shading.has_value(), "the hit node has shading");
    const Vec3f n{h.n_geom[0], h.n_geom[1], h.n_geom[2]};
    const Vec3f to_light = svolod::Normalize(Vec3f{0.3f, 1, 1});
    if (shading) {
      const svolod::runtime::DisneyMaterial m = svolod::runtime::MaterialFromBrdf(shading->brdf);
      const svolod::runtime::Frame frame = svolod::runtime::Frame::FromNormal(n);
      const Vec3f f =
          svolod::runtime::DisneyEval(m, frame.ToLocal({0, 0, 1}), frame.ToLocal(to_light));
      const float cosine = svolod::Dot(n, to_light);
      std::printf("  Disney f cos = %.4f %.4f %.4f (base colour %.3f %.3f %.3f)\n", f.x * cosine,
                  f.y * cosine, f.z * cosine, m.base_color[0], m.base_color[1], m.base_color[2]);
      failures += Check(f.x > 0 && cosine > 0, "the BRDF reflects the light towards the eye");
    }
    // Leaving the surface towards the light with SpawnRay: past the slab, not shadowed by the
    // voxels next to the origin.
    svolod::runtime::SceneHit scene_hit;
    scene_hit.t = h.t;
    scene_hit.p = eye + Vec3f{0, 0, -1} * h.t;
    scene_hit.n_geom = n;
    scene_hit.svo = true;
    scene_hit.node_size = h.node_size;
    scene_hit.exit_offset = h.exit_offset;
    svolod::runtime::SceneRay shadow =
        svolod::runtime::SpawnRay(scene_hit, n, /*flipped=*/false, 1e-4f * size);
    shadow.direction = to_light;
    failures += Check(!Occluded(scene, shadow), "the lit side's shadow ray reaches the light");
  }
  // The renderer's triangles below: unshadowed beside the SVO, shadowed right under it.
  const Trace beside = Intersect(scene, centre + Vec3f{2 * size, 0, 0}, {0, -1, 0});
  failures += Check(beside.geom_id == ground_id, "a ray beside the SVO hits the ground");
  const svolod::runtime::SceneRay up_beside{
      centre + Vec3f{2 * size, y - centre.y + 1e-3f * size, 0}, {0, 1, 0}};
  failures += Check(!Occluded(scene, up_beside), "the ground beside the SVO sees the sky");
  const svolod::runtime::SceneRay up_under{{centre.x + off.x, y + 1e-3f * size, centre.z + off.y},
                                           {0, 1, 0}};
  failures += Check(Occluded(scene, up_under), "the SVO shadows the ground under it");

  rtcReleaseScene(scene);
  rtcReleaseDevice(device);
  return failures ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: embed_runtime FILE.svo\n");
    return 2;
  }
  try {
    return Run(argv[1]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "embed_runtime: %s\n", e.what());
    return 2;
  }
}
