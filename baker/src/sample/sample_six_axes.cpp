#include <oneapi/tbb/enumerable_thread_specific.h>
#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <span>
#include <stdexcept>
#include <type_traits>

#include "embree_scene.h"
#include "svolod/baker/memory_budget.h"
#include "svolod/baker/mesh_components.h"
#include "svolod/baker/sample.h"
#include "svolod/baker/texture_cache.h"
#include "svolod/format/spec.h"
#include "svolod/format/split_mix.h"

namespace svolod::baker {

namespace {

Vec3f NormalizeOr(const Vec3f& v, const Vec3f& fallback) {
  const float len = std::sqrt(Dot(v, v));
  if (!(len > 0) || !std::isfinite(len)) return fallback;
  const float inv = 1 / len;  // one division per hit and normal, not three
  return {v[0] * inv, v[1] * inv, v[2] * inv};
}

// Everything about a hit that depends on the triangle and the barycentrics (u, v) of Embree:
// p = (1 - u - v) p0 + u p1 + v p2.
class HitShader {
 public:
  HitShader(const TriangleMesh& mesh, TextureCache* textures, float spacing)
      : mesh_(mesh), textures_(textures), spacing_(spacing) {}

  // Memory-level parallelism for a packet's hits on a large mesh, where each hit's triangle and
  // vertex normals are cache misses: the index triples of all hits are fetched first, then
  // (PrefetchAttributes, which loads those triples) the normals and UVs they name, so the
  // misses of sixteen hits overlap instead of running one after another in Shade.
  void PrefetchTriangle(std::uint32_t tri) const { __builtin_prefetch(&mesh_.triangles[tri]); }
  void PrefetchAttributes(std::uint32_t tri) const {
    if (!mesh_.normals.empty()) {
      const auto& t = mesh_.triangles[tri];
      for (int k = 0; k < 3; ++k) __builtin_prefetch(&mesh_.normals[t[k]]);
    }
    if (!mesh_.corner_uvs.empty()) __builtin_prefetch(&mesh_.corner_uvs[3 * tri]);
    if (!mesh_.triangle_materials.empty()) __builtin_prefetch(&mesh_.triangle_materials[tri]);
  }

  // ng: Embree's unnormalized geometric normal, (p1 - p0) x (p2 - p0), as ours: reading it from
  // the hit saves loading the three corners (cache misses on a large mesh) unless a normal map
  // needs the edges.
  SurfaceSample Shade(std::uint32_t tri, float u, float v, const Vec3f& p, const Vec3f& ng) const {
    const auto& t = mesh_.triangles[tri];
    const float w = 1 - u - v;
    SurfaceSample s{};
    s.p = p;
    s.material = mesh_.triangle_materials.empty() ? 0 : mesh_.triangle_materials[tri];
    s.n_geom = NormalizeOr(ng, {0, 0, 1});
    s.n_shade = s.n_geom;
    if (!mesh_.normals.empty()) {
      const Vec3f &n0 = mesh_.normals[t[0]], &n1 = mesh_.normals[t[1]], &n2 = mesh_.normals[t[2]];
      s.n_shade = NormalizeOr({w * n0[0] + u * n1[0] + v * n2[0], w * n0[1] + u * n1[1] + v * n2[1],
                               w * n0[2] + u * n1[2] + v * n2[2]},
                              s.n_geom);
    }
    if (!mesh_.corner_uvs.empty()) {
      const Vec2f &a = mesh_.corner_uvs[3 * tri], &b = mesh_.corner_uvs[3 * tri + 1],
                  &c = mesh_.corner_uvs[3 * tri + 2];
      s.uv = {w * a[0] + u * b[0] + v * c[0], w * a[1] + u * b[1] + v * c[1]};
      const float du1 = b[0] - a[0], dv1 = b[1] - a[1], du2 = c[0] - a[0], dv2 = c[1] - a[1];
      const float uv_area = 0.5f * std::abs(du1 * dv2 - du2 * dv1);
      const float area = 0.5f * std::sqrt(Dot(ng, ng));
      s.uv_footprint = area > 0 ? std::sqrt(uv_area / area) * spacing_ : 0;
      const std::string& normal_map = mesh_.materials[s.material].textures.normal;
      if (!normal_map.empty() && textures_ && uv_area > 0) {
        const Vec3f& p0 = mesh_.positions[t[0]];
        const Vec3f e1 = mesh_.positions[t[1]] - p0, e2 = mesh_.positions[t[2]] - p0;
        s.n_shade = ApplyNormalMap(normal_map, s, e1, e2, du1, dv1, du2, dv2);
      }
    }
    // n_shade describes the same side of the surface as n_geom.
    if (Dot(s.n_shade, s.n_geom) < 0) s.n_shade = -s.n_shade;
    return s;
  }

 private:
  // Tangent-space normal map: the tangent frame follows the UV parametrization (dp/du, dp/dv).
  Vec3f ApplyNormalMap(const std::string& map, const SurfaceSample& s, const Vec3f& e1,
                       const Vec3f& e2, float du1, float dv1, float du2, float dv2) const {
    const float r = 1.0f / (du1 * dv2 - du2 * dv1);
    Vec3f tangent = {(e1[0] * dv2 - e2[0] * dv1) * r, (e1[1] * dv2 - e2[1] * dv1) * r,
                     (e1[2] * dv2 - e2[2] * dv1) * r};
    const Vec3f bitangent_uv = {(e2[0] * du1 - e1[0] * du2) * r, (e2[1] * du1 - e1[1] * du2) * r,
                                (e2[2] * du1 - e1[2] * du2) * r};
    const Vec3f& n = s.n_shade;
    const float tn = Dot(tangent, n);
    tangent = NormalizeOr({tangent[0] - tn * n[0], tangent[1] - tn * n[1], tangent[2] - tn * n[2]},
                          {1, 0, 0});
    Vec3f bitangent = Cross(n, tangent);
    if (Dot(bitangent, bitangent_uv) < 0) bitangent = -bitangent;
    float rgb[3];
    textures_->Lookup(map, s.uv[0], s.uv[1], s.uv_footprint, 3, rgb);
    const float x = 2 * rgb[0] - 1, y = 2 * rgb[1] - 1, z = 2 * rgb[2] - 1;
    return NormalizeOr(
        {x * tangent[0] + y * bitangent[0] + z * n[0], x * tangent[1] + y * bitangent[1] + z * n[1],
         x * tangent[2] + y * bitangent[2] + z * n[2]},
        n);
  }

  const TriangleMesh& mesh_;
  TextureCache* textures_;
  float spacing_;
};

// A thread's sample storage: fixed-capacity chunks filled row by row. A row that does not fit
// in the current chunk's rest starts a new one (the rest, under a row's worth, stays unused).
struct SampleChunks {
  static constexpr std::size_t kChunkSamples = std::size_t{1} << 18;  // 13 MiB
  // Chunks are smaller for a stage with few rays (SampleSixAxes sets it): a 13 MiB chunk goes on
  // huge pages, whose first touch alone faults 2 MiB, more than a small bake's samples.
  std::size_t chunk_samples = kChunkSamples;

  struct Chunk {
    std::vector<SurfaceSample> samples;
    std::size_t last_row = 0;  // the highest row stored in it: free once that row is gathered
  };
  // Rows hold spans into chunks' buffers, which survive the outer vector's growth only if a
  // Chunk moves (keeping its buffer) rather than copies.
  static_assert(std::is_nothrow_move_constructible_v<Chunk>);
  std::vector<SurfaceSample> scratch;  // the row being cast
  std::vector<Chunk> chunks;

  std::span<const SurfaceSample> Append(std::size_t row_index,
                                        const std::vector<SurfaceSample>& row) {
    if (row.empty()) return {};
    if (chunks.empty() ||
        chunks.back().samples.capacity() - chunks.back().samples.size() < row.size()) {
      chunks.emplace_back();
      // An all-hits row may be longer than a chunk.
      chunks.back().samples.reserve(std::max(chunk_samples, row.size()));
    }
    Chunk& chunk = chunks.back();
    chunk.last_row = std::max(chunk.last_row, row_index);
    const std::size_t begin = chunk.samples.size();
    chunk.samples.insert(chunk.samples.end(), row.begin(), row.end());  // within capacity
    return {chunk.samples.data() + begin, row.size()};
  }
};

// The ray grid: n x n rays per voxel face (n = ceil(sqrt(samples_per_voxel))), and only the
// cells overlapping the mesh bounds' projection, [lo, hi] along each axis.
struct RayGrid {
  std::uint32_t grid = 0;  // rays per side of the root cube
  float spacing = 0;
  std::uint32_t lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  RayGrid(const Box3f& bounds, const SampleOptions& options) {
    const auto n = static_cast<std::uint64_t>(
        std::ceil(std::sqrt(static_cast<double>(std::max(1u, options.samples_per_voxel)))));
    grid = static_cast<std::uint32_t>(
        std::min<std::uint64_t>(std::uint64_t{options.vres} * n, 0xFFFFFFFFu));
    spacing = options.root_size / static_cast<float>(grid);
    for (int a = 0; a < 3; ++a) {
      const auto cell = [&](float x) {
        return static_cast<std::int64_t>(std::floor((x - options.root_min[a]) / spacing));
      };
      lo[a] = static_cast<std::uint32_t>(
          std::clamp<std::int64_t>(cell(bounds.min[a]), 0, std::int64_t{grid} - 1));
      hi[a] = static_cast<std::uint32_t>(
          std::clamp<std::int64_t>(cell(bounds.max[a]), 0, std::int64_t{grid} - 1));
    }
  }
};

// The rows of the stage: for each of the six faces (axis a, sign), one row per cell along the
// first transverse axis b, each row's rays stepping along the second, c. Ray k of row r (its
// column j = lo[c] + k) is ray row_first[r] + k of the stage.
struct Row {
  int axis, sign;
  std::uint32_t i;  // index along the row's first transverse axis
};
struct RayRows {
  std::vector<Row> rows;
  std::vector<std::uint64_t> row_first;  // rows.size() + 1 entries
  std::uint64_t ray_count() const { return row_first.back(); }
};

RayRows LayOutRows(const RayGrid& grid) {
  RayRows out;
  for (int face = 0; face < 6; ++face) {
    const int axis = face / 2;
    const int b = (axis + 1) % 3;
    for (std::uint32_t i = grid.lo[b]; i <= grid.hi[b]; ++i)
      out.rows.push_back({axis, face % 2 ? -1 : 1, i});
  }
  out.row_first.assign(out.rows.size() + 1, 0);
  for (std::size_t r = 0; r < out.rows.size(); ++r) {
    const int c = (out.rows[r].axis + 2) % 3;
    out.row_first[r + 1] = out.row_first[r] + (grid.hi[c] - grid.lo[c] + 1);
  }
  return out;
}

// How many parts the BVH is built in. A mesh with four times more triangles than rays (a dense
// scan at a low vres): its BVH, whose build peaks at about kBvhBuildBytesPerTriangle, would be
// the bake's largest array (several times the mesh itself) and most of it never hit. Parts whose
// build peaks under the mesh's own bytes keep the stage within the memory budget of twice the
// mesh and samples, each part one more cast of every ray, cheap since the rays are few. The
// fewest such parts, not small ones: each build has a cost of its own.
std::size_t BvhPartCount(const TriangleMesh& mesh, const SampleOptions& options,
                         std::uint64_t ray_count) {
  const std::size_t triangles = mesh.triangles.size();
  std::size_t parts = options.bvh_parts;
  if (options.mode == SamplingMode::kAllHits) {
    parts = 1;
  } else if (parts == 0) {
    constexpr std::size_t kMinPartTriangles = std::size_t{1} << 18;
    const std::size_t mesh_bytes = sizeof(Vec3f) * (mesh.positions.size() + mesh.normals.size()) +
                                   sizeof(mesh.triangles[0]) * triangles +
                                   sizeof(Vec2f) * mesh.corner_uvs.size() +
                                   sizeof(std::uint32_t) * mesh.triangle_materials.size();
    const std::size_t bvh_bytes = kBvhBuildBytesPerTriangle * triangles;
    parts = ray_count * 4 < triangles && triangles > kMinPartTriangles
                ? (bvh_bytes + mesh_bytes - 1) / mesh_bytes
                : 1;
  }
  return std::clamp<std::size_t>(parts, 1, triangles);
}

// Packet j0 of a row: 16 neighbouring rays (Embree wants them 64-byte aligned and valid = -1),
// jittered by the seed, starting outside the root cube.
struct Packet {
  alignas(64) RTCRayHit16 rays;
  alignas(64) int valid[16];
  float origin_b[16], origin_c[16];
  float start_a;
};

class PacketMaker {
 public:
  PacketMaker(const SampleOptions& options, const RayGrid& grid)
      : far(1.02f * options.root_size), options_(options), grid_(grid) {}

  void Make(const Row& row, std::uint32_t j0, Packet& packet) const {
    const int a = row.axis, b = (a + 1) % 3, c = (a + 2) % 3;
    packet.start_a = row.sign > 0 ? options_.root_min[a] - 0.01f * options_.root_size
                                  : options_.root_min[a] + 1.01f * options_.root_size;
    for (int k = 0; k < 16; ++k) {
      const std::uint32_t j = j0 + static_cast<std::uint32_t>(k);
      packet.valid[k] = j <= grid_.hi[c] ? -1 : 0;
      const auto [jitter_b, jitter_c] = RayJitter(options_.seed, a * 2 + (row.sign < 0), row.i, j);
      packet.origin_b[k] =
          options_.root_min[b] + (static_cast<float>(row.i) + jitter_b) * grid_.spacing;
      packet.origin_c[k] =
          options_.root_min[c] + (static_cast<float>(j) + jitter_c) * grid_.spacing;
      RTCRay16& ray = packet.rays.ray;
      float* org[3] = {ray.org_x, ray.org_y, ray.org_z};
      float* dir[3] = {ray.dir_x, ray.dir_y, ray.dir_z};
      org[a][k] = packet.start_a, org[b][k] = packet.origin_b[k], org[c][k] = packet.origin_c[k];
      dir[a][k] = static_cast<float>(row.sign), dir[b][k] = 0, dir[c][k] = 0;
      ray.tnear[k] = 0;
      ray.tfar[k] = far;
      ray.time[k] = 0;
      ray.mask[k] = ~0u;
      ray.id[k] = static_cast<unsigned>(k);
      ray.flags[k] = 0;
      packet.rays.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
    }
  }

  static RTCIntersectContext CoherentContext() {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;  // parallel rays, neighbours in a packet
    return context;
  }

  const float far;  // a ray's length: from its start outside the root cube past the far side

 private:
  const SampleOptions& options_;
  const RayGrid& grid_;
};

// The Embree scene of the stage and the time its builds took: one BVH alive at a time.
struct StageBvh {
  const TriangleMesh& mesh;
  TextureCache* textures;
  std::unique_ptr<EmbreeScene> scene;
  double seconds = 0;

  void Build(std::size_t first, std::size_t count) {
    const auto start = std::chrono::steady_clock::now();
    if (scene)
      scene->Rebuild(first, count);
    else
      scene = std::make_unique<EmbreeScene>(mesh, textures, first, count);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  // Freed memory stays resident in the heap (glibc's raised mmap threshold) unless returned.
  void Release() {
    if (!scene) return;
    scene.reset();
    ReleaseFreedMemory();
  }
};

// A ray's nearest hit over the BVH parts cast so far.
struct NearestHit {
  float t = std::numeric_limits<float>::infinity();
  std::uint32_t triangle = 0;
  float u = 0, v = 0;
  float ng[3] = {0, 0, 0};
};

// With parts: every ray's nearest hit over all parts (a strictly nearer hit replaces it, so ties
// keep the earlier part's), one BVH alive at a time. Shading then reads these instead of casting.
std::vector<NearestHit> CastNearestOverParts(StageBvh& bvh, std::size_t parts, const RayRows& rays,
                                             const RayGrid& grid, const PacketMaker& packets,
                                             const ProgressCallback& progress) {
  const std::size_t triangles = bvh.mesh.triangles.size();
  std::vector<NearestHit> nearest(rays.ray_count());
  for (std::size_t part = 0; part < parts; ++part) {
    const std::size_t first = triangles * part / parts;
    const std::size_t count = triangles * (part + 1) / parts - first;
    bvh.Build(first, count);
    oneapi::tbb::parallel_for(std::size_t{0}, rays.rows.size(), [&](std::size_t r) {
      const int c = (rays.rows[r].axis + 2) % 3;
      RTCIntersectContext context = PacketMaker::CoherentContext();
      for (std::uint32_t j0 = grid.lo[c]; j0 <= grid.hi[c]; j0 += 16) {
        alignas(64) Packet packet;
        packets.Make(rays.rows[r], j0, packet);
        NearestHit* best = &nearest[rays.row_first[r] + (j0 - grid.lo[c])];
        for (int k = 0; k < 16; ++k)
          if (packet.valid[k]) packet.rays.ray.tfar[k] = std::min(packets.far, best[k].t);
        rtcIntersect16(packet.valid, bvh.scene->scene(), &context, &packet.rays);
        const RTCHit16& hit = packet.rays.hit;
        for (int k = 0; k < 16; ++k) {
          if (!packet.valid[k] || hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) continue;
          if (!(packet.rays.ray.tfar[k] < best[k].t)) continue;
          best[k] = {packet.rays.ray.tfar[k],
                     static_cast<std::uint32_t>(first + hit.primID[k]),
                     hit.u[k],
                     hit.v[k],
                     {hit.Ng_x[k], hit.Ng_y[k], hit.Ng_z[k]}};
        }
      }
    });
    if (progress) progress(0.5 * static_cast<double>(part + 1) / static_cast<double>(parts));
  }
  bvh.Release();
  return nearest;
}

// The samples of each row (spans into the threads' chunks) and its ray and hit counts.
struct RowSamples {
  std::vector<std::span<const SurfaceSample>> samples;
  std::vector<std::uint64_t> rays, hits;
  oneapi::tbb::enumerable_thread_specific<SampleChunks> chunks_per_thread;
  RowSamples(std::size_t rows, const SampleChunks& empty_chunks)
      : samples(rows), rays(rows, 0), hits(rows, 0), chunks_per_thread(empty_chunks) {}
};

constexpr std::uint32_t kFrontFacing = 1u << 31;  // with a MeshComponents value

// What the rows' casts share.
struct RowCaster {
  const RayRows& rays;
  const RayGrid& grid;
  const PacketMaker& packets;
  const SampleOptions& options;
  const HitShader& shader;
  RTCScene scene;             // null when the BVH came in parts
  const NearestHit* nearest;  // the parts' nearest hits, or null
  // Each ray's first hit, when hits are recorded.
  struct FirstHitRecord {
    std::uint32_t* position;  // the bits of the float along the ray's axis; NaN for a miss
    // The hit triangle, | kFrontFacing where the ray meets its front (the side its winding
    // faces); ComponentsOfHits makes it the triangle's component.
    std::uint32_t* triangle;
  } first_hit;

  // Casts row r's packets (or reads their nearest hits) and shades every hit into `hits`. Each
  // pass casts the rays still active; all-hits re-casts past each hit.
  void CastAndShade(std::size_t r, std::vector<SurfaceSample>& hits, RowSamples& out) const {
    const Row row = rays.rows[r];
    const int a = row.axis, b = (a + 1) % 3, c = (a + 2) % 3;
    const float far = packets.far;
    const float step = 1e-6f * options.root_size;  // past a hit, for the next one (all-hits)
    RTCIntersectContext context = PacketMaker::CoherentContext();
    for (std::uint32_t j0 = grid.lo[c]; j0 <= grid.hi[c]; j0 += 16) {
      alignas(64) Packet storage;
      packets.Make(row, j0, storage);
      RTCRayHit16& packet = storage.rays;
      int* valid = storage.valid;
      const float start_a = storage.start_a;
      const float* origin_b = storage.origin_b;
      const float* origin_c = storage.origin_c;
      const NearestHit* best = nearest ? nearest + rays.row_first[r] + (j0 - grid.lo[c]) : nullptr;
      for (int pass = 0; pass < 256; ++pass) {
        int active = 0;
        for (int k = 0; k < 16; ++k) {
          if (!valid[k]) continue;
          ++active;
          packet.ray.tfar[k] = far;
          packet.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        }
        if (active == 0) break;
        if (best) {
          for (int k = 0; k < 16; ++k) {
            if (!valid[k] || !(best[k].t < std::numeric_limits<float>::infinity())) continue;
            packet.ray.tfar[k] = best[k].t;
            packet.hit.geomID[k] = 0;
            packet.hit.primID[k] = best[k].triangle;
            packet.hit.u[k] = best[k].u, packet.hit.v[k] = best[k].v;
            packet.hit.Ng_x[k] = best[k].ng[0], packet.hit.Ng_y[k] = best[k].ng[1];
            packet.hit.Ng_z[k] = best[k].ng[2];
          }
        } else {
          rtcIntersect16(valid, scene, &context, &packet);
        }
        out.rays[r] += static_cast<std::uint64_t>(active);
        if (pass == 0 && first_hit.position) {
          const std::uint64_t first_ray = rays.row_first[r] + (j0 - grid.lo[c]);
          for (int k = 0; k < 16; ++k) {
            if (!valid[k]) continue;
            const bool hit = packet.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
            first_hit.position[first_ray + k] = std::bit_cast<std::uint32_t>(
                hit ? start_a + static_cast<float>(row.sign) * packet.ray.tfar[k]
                    : std::numeric_limits<float>::quiet_NaN());
            const float ng[3] = {packet.hit.Ng_x[k], packet.hit.Ng_y[k], packet.hit.Ng_z[k]};
            first_hit.triangle[first_ray + k] =
                hit ? packet.hit.primID[k] |
                          (static_cast<float>(row.sign) * ng[a] < 0 ? kFrontFacing : 0u)
                    : 0u;
          }
        }
        if (options.record_hits) {
          for (int k = 0; k < 16; ++k)
            if (valid[k] && packet.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID)
              shader.PrefetchTriangle(packet.hit.primID[k]);
          for (int k = 0; k < 16; ++k)
            if (valid[k] && packet.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID)
              shader.PrefetchAttributes(packet.hit.primID[k]);
        }
        for (int k = 0; k < 16; ++k) {
          if (!valid[k]) continue;
          if (packet.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) {
            valid[k] = 0;
            continue;
          }
          const float t = packet.ray.tfar[k];
          ++out.hits[r];
          if (options.record_hits) {
            Vec3f p;
            p[a] = start_a + static_cast<float>(row.sign) * t;
            p[b] = origin_b[k];
            p[c] = origin_c[k];
            const Vec3f ng = {packet.hit.Ng_x[k], packet.hit.Ng_y[k], packet.hit.Ng_z[k]};
            hits.push_back(
                shader.Shade(packet.hit.primID[k], packet.hit.u[k], packet.hit.v[k], p, ng));
          }
          if (options.mode == SamplingMode::kFirstHit)
            valid[k] = 0;
          else
            packet.ray.tnear[k] = t + step;
        }
      }
    }
  }
};

// Every row in parallel. A row's hits gather in its thread's scratch buffer (hot in cache), then
// are copied once into that thread's current chunk. Chunks are large (operator new gives such
// blocks huge pages, tools/src/huge_page_new.cpp) and never reallocated, so a row's span stays
// valid: with a vector per row, every sample would go to freshly faulted 4 KiB pages, which cost
// more than shading the samples. The loop body must not start TBB work of its own: a thread
// waiting on it could take another row, which would reuse the scratch.
void CastAndShadeRows(const RowCaster& caster, const ProgressCallback& progress, RowSamples& out) {
  std::atomic<std::size_t> rows_done{0};
  std::mutex progress_mutex;
  const std::size_t row_count = caster.rays.rows.size();
  oneapi::tbb::parallel_for(std::size_t{0}, row_count, [&](std::size_t r) {
    SampleChunks& chunks = out.chunks_per_thread.local();
    std::vector<SurfaceSample>& hits = chunks.scratch;
    hits.clear();
    caster.CastAndShade(r, hits, out);
    out.samples[r] = chunks.Append(r, hits);
    const std::size_t done = ++rows_done;
    if (progress && (done % 64 == 0 || done == row_count)) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      const double f = static_cast<double>(done) / static_cast<double>(row_count);
      progress(caster.nearest ? 0.5 + 0.5 * f : f);  // after the parts' casts
    }
  });
}

// Copies the rows' samples into one array in row order, freeing each chunk once its last row is
// copied (threads take contiguous runs of rows, so chunks go about as fast as the copy grows):
// the mesh, the BVH and two copies of the samples are never held at once.
void GatherRows(RowSamples& rows, SampleSet& result) {
  std::vector<SampleChunks::Chunk*> by_last_row;
  for (SampleChunks& thread : rows.chunks_per_thread)
    for (SampleChunks::Chunk& chunk : thread.chunks) by_last_row.push_back(&chunk);
  std::sort(by_last_row.begin(), by_last_row.end(),
            [](const auto* x, const auto* y) { return x->last_row < y->last_row; });
  std::size_t total = 0;
  for (const auto& v : rows.samples) total += v.size();
  result.samples.reserve(total);
  std::size_t next_free = 0;
  for (std::size_t r = 0; r < rows.samples.size(); ++r) {
    result.samples.insert(result.samples.end(), rows.samples[r].begin(), rows.samples[r].end());
    result.rays += rows.rays[r];
    result.hits += rows.hits[r];
    bool freed = false;
    for (; next_free < by_last_row.size() && by_last_row[next_free]->last_row <= r; ++next_free) {
      std::vector<SurfaceSample>().swap(by_last_row[next_free]->samples);
      freed = true;
    }
    // Returned as it goes, or the gathered copy grows over chunks that are free but resident,
    // and both copies of the samples stand at the peak.
    if (freed) ReleaseFreedMemory();
  }
}

// Whether a ray that first hits component `mine` enters a solid that the opposite ray's first
// hit `theirs`, `depth` further along, bounds: one component, more than a voxel thick, and
// closed, or else met from the front by both rays (a scan with holes is open; a leaf behind
// another is another component, and a bent leaf shows the opposite ray its back).
bool EntersSolid(std::uint32_t mine, std::uint32_t theirs, double depth, double voxel) {
  if ((mine & kComponentIdMask) != (theirs & kComponentIdMask) || !(depth > voxel)) return false;
  return !(mine & kOpenComponentBit) || (mine & theirs & kFrontFacing);
}

// Each first hit's triangle (| kFrontFacing) as its component (MeshComponents, | kFrontFacing),
// in place: after the casts, so that the BVH's build, the stage's peak, does not hold the
// components, nor their scratch.
void ComponentsOfHits(const TriangleMesh& mesh, const std::vector<std::uint32_t>& position,
                      std::vector<std::uint32_t>& triangle) {
  const std::vector<std::uint32_t> components = MeshComponents(mesh);
  oneapi::tbb::parallel_for(std::size_t{0}, triangle.size(), [&](std::size_t ray) {
    if (std::isnan(std::bit_cast<float>(position[ray]))) return;
    triangle[ray] = components[triangle[ray] & ~kFrontFacing] | (triangle[ray] & kFrontFacing);
  });
}

// The rays that met the front of a closed component and have no opposite ray to show its far
// side (another object hides it, as a part behind a part or a building behind a building): each
// goes on from its hit for a voxel, and enters a solid where it meets nothing there, since
// inside a closed surface the next surface is its way out.
void ContinueIntoSolids(RTCScene scene, const RayGrid& grid, const SampleOptions& options,
                        const std::uint64_t (&face_first)[7],
                        const std::vector<std::uint32_t>& position,
                        const std::vector<std::uint32_t>& component,
                        std::vector<std::uint8_t>& enters) {
  const auto voxel = static_cast<float>(static_cast<double>(options.root_size) / options.vres);
  const float step = 1e-6f * options.root_size;  // past the hit, as all-hits steps
  for (int face = 0; face < 6; ++face) {
    const int a = face / 2, b = (a + 1) % 3, c = (a + 2) % 3;
    const std::uint32_t rows = grid.hi[b] - grid.lo[b] + 1,
                        row_length = grid.hi[c] - grid.lo[c] + 1;
    oneapi::tbb::parallel_for(std::uint32_t{0}, rows, [&](std::uint32_t i) {
      RTCIntersectContext context;
      rtcInitIntersectContext(&context);
      for (std::uint32_t j = 0; j < row_length; ++j) {
        const std::uint64_t ray = face_first[face] + std::uint64_t{i} * row_length + j;
        const std::uint32_t hit = component[ray];
        const float x = std::bit_cast<float>(position[ray]);
        if (enters[ray] || std::isnan(x) || (hit & kOpenComponentBit) || !(hit & kFrontFacing))
          continue;
        const auto [jitter_b, jitter_c] =
            RayJitter(options.seed, face, grid.lo[b] + i, grid.lo[c] + j);
        float origin[3], direction[3] = {0, 0, 0};
        origin[a] = x;
        origin[b] =
            options.root_min[b] + (static_cast<float>(grid.lo[b] + i) + jitter_b) * grid.spacing;
        origin[c] =
            options.root_min[c] + (static_cast<float>(grid.lo[c] + j) + jitter_c) * grid.spacing;
        direction[a] = face % 2 == 0 ? 1.0f : -1.0f;
        RTCRay r{};
        r.org_x = origin[0], r.org_y = origin[1], r.org_z = origin[2];
        r.dir_x = direction[0], r.dir_y = direction[1], r.dir_z = direction[2];
        r.tnear = step;
        r.tfar = voxel;
        r.mask = ~0u;
        rtcOccluded1(scene, &context, &r);
        enters[ray] = r.tfar >= 0;  // -inf where something was hit
      }
    });
  }
}

// The first hits as FirstHits' codes, written over `position`. A ray enters a solid
// (EntersSolid) as the opposite face's rays show it: those of its own cells and the eight cells
// around (its own cells' opposite ray is jittered apart and may pass beside a solid's rim that
// the ray itself hit). Which rays enter is found for all first, as the codes replace the
// positions that the opposite face's rays read.
FirstHits CodeFirstHits(const RayGrid& grid, const SampleOptions& options, RTCScene scene,
                        std::vector<std::uint32_t> position,
                        const std::vector<std::uint32_t>& component) {
  FirstHits out;
  out.n = grid.grid / std::max(1u, options.vres);
  out.seed = options.seed;
  std::copy(std::begin(grid.lo), std::end(grid.lo), out.lo);
  std::copy(std::begin(grid.hi), std::end(grid.hi), out.hi);
  for (int face = 0; face < 6; ++face) {  // as LayOutRows lays them out
    const int a = face / 2, b = (a + 1) % 3, c = (a + 2) % 3;
    out.face_first[face + 1] = out.face_first[face] + std::uint64_t{grid.hi[b] - grid.lo[b] + 1} *
                                                          (grid.hi[c] - grid.lo[c] + 1);
  }
  auto at = [&](std::uint64_t ray) { return std::bit_cast<float>(position[ray]); };
  const double voxel = static_cast<double>(options.root_size) / options.vres;
  std::vector<std::uint8_t> enters(position.size(), 0);
  for (int face = 0; face < 6; ++face) {
    const int a = face / 2, b = (a + 1) % 3, c = (a + 2) % 3;
    const bool towards_plus = face % 2 == 0;
    const std::uint64_t own = out.face_first[face];
    const std::uint64_t opposite = out.face_first[face ^ 1];
    const std::int64_t rows = grid.hi[b] - grid.lo[b] + 1, row_length = grid.hi[c] - grid.lo[c] + 1;
    oneapi::tbb::parallel_for(std::int64_t{0}, rows, [&](std::int64_t i) {
      for (std::int64_t j = 0; j < row_length; ++j) {
        const std::uint64_t ray = own + static_cast<std::uint64_t>(i * row_length + j);
        const float x = at(ray);
        if (std::isnan(x)) continue;  // a miss
        for (int d = 0; d < 9 && !enters[ray]; ++d) {
          // The ray's own cells first.
          const std::int64_t oi = i + (d == 0 ? 0 : (d - 1) % 3 - 1);
          const std::int64_t oj = j + (d == 0 ? 0 : (d - 1) / 3 - 1);
          if (oi < 0 || oi >= rows || oj < 0 || oj >= row_length || (d > 0 && oi == i && oj == j))
            continue;
          const std::uint64_t other = opposite + static_cast<std::uint64_t>(oi * row_length + oj);
          const float depth = towards_plus ? at(other) - x : x - at(other);
          enters[ray] = EntersSolid(component[ray], component[other], depth, voxel);
        }
      }
    });
  }
  if (scene) ContinueIntoSolids(scene, grid, options, out.face_first, position, component, enters);
  for (int face = 0; face < 6; ++face) {
    const int a = face / 2;
    oneapi::tbb::parallel_for(
        out.face_first[face], out.face_first[face + 1], [&](std::uint64_t ray) {
          const float x = at(ray);
          position[ray] = std::isnan(x) ? FirstHits::kMiss
                                        : CellAlong(x, options.root_min[a], voxel, options.vres) |
                                              (enters[ray] ? FirstHits::kEntersSolid : 0u);
        });
  }
  out.codes = std::move(position);
  return out;
}

}  // namespace

std::uint32_t PowerOfTwoAtLeast(std::uint32_t v) {
  std::uint32_t r = 1;
  while (r < v && r < (1u << format::kMaxDepth)) r <<= 1;
  return r;
}

void FitRootCube(const Box3f& bounds, std::uint32_t vres, SampleOptions& options) {
  float size = 0;
  for (int a = 0; a < 3; ++a) size = std::max(size, bounds.max[a] - bounds.min[a]);
  options.vres = PowerOfTwoAtLeast(std::max(1u, vres));
  if (!(size > 0) || !std::isfinite(size)) {
    options.root_size = 0;
    return;
  }
  const float padded = size * 1.001f;
  for (int a = 0; a < 3; ++a)
    options.root_min[a] = 0.5f * (bounds.min[a] + bounds.max[a]) - 0.5f * padded;
  options.root_size = static_cast<float>(static_cast<double>(padded) * options.vres /
                                         std::max(1u, std::min(vres, options.vres)));
}

std::uint64_t SixAxisRayCount(const Box3f& bounds, const SampleOptions& options) {
  const RayGrid g(bounds, options);
  std::uint64_t rays = 0;
  for (int axis = 0; axis < 3; ++axis) {
    const int b = (axis + 1) % 3, c = (axis + 2) % 3;
    rays += 2 * std::uint64_t{g.hi[b] - g.lo[b] + 1} * (g.hi[c] - g.lo[c] + 1);
  }
  return rays;
}

std::string_view SamplingModeName(SamplingMode mode) {
  return mode == SamplingMode::kAllHits ? "all-hits" : "first-hit";
}

bool ParseSamplingMode(std::string_view name, SamplingMode* out) {
  for (const SamplingMode mode : {SamplingMode::kFirstHit, SamplingMode::kAllHits})
    if (name == SamplingModeName(mode)) {
      *out = mode;
      return true;
    }
  return false;
}

// The stage: lay out the rays, build the BVH (in parts when it would outgrow the mesh), cast and
// shade every row, then gather the rows' samples in order.
SampleSet SampleSixAxes(const TriangleMesh& mesh, const SampleOptions& options,
                        TextureCache* textures, const ProgressCallback& progress) {
  SampleSet result;
  if (mesh.triangles.empty()) return result;
  if (mesh.triangles.size() >= kFrontFacing)
    throw std::invalid_argument("SampleSixAxes: 2^31 triangles or more; bake in tiles");
  const auto stage_start = std::chrono::steady_clock::now();
  const RayGrid grid(ComputeBounds(mesh.positions), options);
  result.sample_spacing = grid.spacing;
  const RayRows rays = LayOutRows(grid);
  const std::size_t parts = BvhPartCount(mesh, options, rays.ray_count());
  result.bvh_parts = static_cast<std::uint32_t>(parts);
  const PacketMaker packets(options, grid);

  StageBvh bvh{mesh, textures, nullptr};
  std::vector<NearestHit> nearest;
  if (parts == 1)
    bvh.Build(0, mesh.triangles.size());
  else
    nearest = CastNearestOverParts(bvh, parts, rays, grid, packets, progress);

  // Full chunks unless the stage's rays (a first-hit stage makes at most a sample each) would
  // not fill two: huge pages are what make large stages fast to fill.
  SampleChunks empty_chunks;
  empty_chunks.chunk_samples =
      rays.ray_count() >= 2 * SampleChunks::kChunkSamples
          ? SampleChunks::kChunkSamples
          : std::clamp<std::size_t>(rays.ray_count() / 16, 4096, SampleChunks::kChunkSamples);
  RowSamples rows(rays.rows.size(), empty_chunks);
  const HitShader shader(mesh, textures, grid.spacing);
  std::vector<std::uint32_t> first_position, first_component;
  if (options.record_hits) {
    first_position.resize(rays.ray_count());
    first_component.resize(rays.ray_count());
  }
  const RowCaster caster{
      rays,
      grid,
      packets,
      options,
      shader,
      bvh.scene ? bvh.scene->scene() : nullptr,
      nearest.empty() ? nullptr : nearest.data(),
      {options.record_hits ? first_position.data() : nullptr, first_component.data()}};
  CastAndShadeRows(caster, progress, rows);
  result.bvh_seconds = bvh.seconds;
  if (options.record_hits) {
    ComponentsOfHits(mesh, first_position, first_component);
    ReleaseFreedMemory();
    // The BVH in parts has no scene of the whole mesh: the opposite rays alone then show solids.
    result.first_hits = CodeFirstHits(grid, options, parts == 1 ? bvh.scene->scene() : nullptr,
                                      std::move(first_position), first_component);
    std::vector<std::uint32_t>().swap(first_component);
  }
  bvh.Release();  // before the samples are gathered
  // The casts and the first hits' coding.
  result.ray_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - stage_start).count() -
      bvh.seconds;
  GatherRows(rows, result);
  return result;
}

}  // namespace svolod::baker
