// Bake benchmarks (issue: baker): per-stage times, samples per second, peak memory and bytes per
// voxel by component, for the Stanford bunny, the Armadillo and a displaced subdivision cage of
// more than 2 million triangles, at vres 64, 256 and 1024. Not a test: run it by hand,
//   build/bin/bench_bake --benchmark_filter='bunny/256'
// Peak memory is each case's own: the process's high-water mark is reset before it (Linux's
// /proc/self/clear_refs); where that is refused it is the process's, so run one case alone.
#include <benchmark/benchmark.h>
#include <malloc.h>

#include <embree3/rtcore.h>
#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#if defined(SVOLOD_HAVE_OPENVDB)
#include <openvdb/openvdb.h>
#include <openvdb/tools/MeshToVolume.h>
#endif

#include "support/process_memory.h"
#include "svolod/baker/bake.h"
#include "svolod/baker/import.h"
#include "svolod/baker/tessellate.h"
#include "svolod/format/reader.h"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

namespace {

namespace fs = std::filesystem;
using svolod::baker::BakeOptions;
using svolod::baker::BakeSummary;
using svolod::test_support::ProcessStatusMiB;

const fs::path kData = SVOLOD_SHARED_DATA;

// Resets VmHWM to the current resident size (proc(5), clear_refs "5"), after handing free heap
// pages back (malloc_trim) so that earlier cases' garbage does not stand in the baseline;
// false where refused.
bool ResetPeakRss() {
  malloc_trim(0);
  std::ofstream clear("/proc/self/clear_refs");
  return static_cast<bool>(clear << "5" << std::flush);
}

void RunBake(benchmark::State& state, BakeOptions options) {
  if (!fs::exists(options.input)) {
    state.SkipWithError(("missing " + options.input.string()).c_str());
    return;
  }
  options.mesh.vres = static_cast<std::uint32_t>(state.range(0));
  options.output =
      fs::temp_directory_path() / ("svolod-bench-" + std::to_string(getpid()) + ".svo");
  BakeSummary s;
  // Small bakes (budgets of a few MB) first bake once unmeasured: a process's first bake faults
  // in code and state that stay for good (Embree's builders, OpenMesh's readers, TBB's worker
  // stacks), 3-4 MB that made the bunny at vres 64 read 1.45x its 8 MB budget when it ran first
  // and 0.8-1.1x after another case.
  if (options.mesh.vres <= 64) (void)svolod::baker::Bake(options);
  const bool own_peak = ResetPeakRss();
  if (!own_peak) state.SetLabel("peak: the process's, not this case's");
  const double start_mib = own_peak ? ProcessStatusMiB("VmRSS") : 0;
  for (auto _ : state) s = svolod::baker::Bake(options);
  const svolod::format::SvoFile file = svolod::format::SvoFile::Open(options.output);
  auto bytes = [&](svolod::format::SectionKind k) {
    const auto* section = file.FindSection(k);
    return section ? static_cast<double>(section->size) : 0.0;
  };
  const double voxels = static_cast<double>(s.voxels);
  using K = svolod::format::SectionKind;
  state.counters["triangles"] = static_cast<double>(s.triangles);
  state.counters["voxels"] = voxels;
  state.counters["load_s"] = s.load_s;
  state.counters["tessellate_s"] = s.tessellate_s;
  state.counters["bvh_s"] = s.bvh_s;
  state.counters["rays_s"] = s.rays_s;
  state.counters["filter_s"] = s.filter_s;
  state.counters["write_s"] = s.write_s;
  state.counters["samples_per_s"] = s.rays_s > 0 ? static_cast<double>(s.samples) / s.rays_s : 0;
  // The memory target: peak under 2x (tessellated mesh + samples). The bake's peak is
  // what it adds to the process it runs in (libraries, the benchmark's own data: start_MiB).
  const double peak_mib = ProcessStatusMiB("VmHWM");
  const double budget_mib =
      2.0 * static_cast<double>(s.mesh_bytes + s.sample_bytes) / (1024.0 * 1024.0);
  state.counters["start_MiB"] = start_mib;
  state.counters["peak_rss_MiB"] = peak_mib;
  state.counters["budget_MiB"] = budget_mib;
  state.counters["peak_over_budget"] = (peak_mib - start_mib) / budget_mib;
  state.counters["B_per_voxel"] = static_cast<double>(file.header().file_size) / voxels;
  state.counters["B_geometry"] = bytes(K::kGeometry) / voxels;
  state.counters["B_normals"] = bytes(K::kNormals) / voxels;
  state.counters["B_nodes"] =
      (bytes(K::kNodes) + bytes(K::kNodeBlocks) + bytes(K::kNodeGroups)) / voxels;
  state.counters["B_inner"] = (bytes(K::kInnerGeometry) + bytes(K::kInnerNormals)) / voxels;
  state.counters["B_brdf"] = bytes(K::kBrdf) / voxels;
  fs::remove(options.output);
}

BakeOptions Scan(const char* relative) {
  BakeOptions o;
  o.input = kData / relative;
  return o;
}

// Big Guy's 1,450-quad cage at level 5 is 2.97 million triangles, displaced by Poly Haven's
// square_floor height map.
BakeOptions DisplacedCage() {
  BakeOptions o;
  o.input = kData / "subd/bigguy/bigguy.obj";
  o.subdiv_level = 5;
  o.displace_map = (kData / "textures/polyhaven_square_floor/displacement.png").string();
  o.displace_scale = 0.3f;
  o.displace_bias = -0.15f;
  return o;
}

// The sampling stage against Embree's raw throughput on exactly the same rays (cast and count,
// nothing shaded or stored), side by side in one run on the tessellated bunny.
void BM_RaysVsRawEmbree(benchmark::State& state) {
  const fs::path input = kData / "scanned/bunny/bun_zipper.ply";
  if (!fs::exists(input)) {
    state.SkipWithError(("missing " + input.string()).c_str());
    return;
  }
  const auto vres = static_cast<std::uint32_t>(state.range(0));
  const svolod::baker::PolyMesh cage = svolod::baker::ImportMesh(input);
  const svolod::Box3f b = svolod::baker::ComputeBounds(cage.positions);
  float size = 0;
  for (int a = 0; a < 3; ++a) size = std::max(size, b.max[a] - b.min[a]);
  svolod::baker::TessellateOptions tess;
  tess.target_edge_length = 0.5f * size / static_cast<float>(vres);
  svolod::baker::TriangleMesh mesh = svolod::baker::Tessellate(cage, tess, nullptr, nullptr);
  mesh.positions.reserve(mesh.positions.size() + 1);  // Embree shares it, as in a bake
  svolod::baker::SampleOptions options;
  options.vres = vres;
  options.root_min = b.min;
  options.root_size = size * 1.001f;
  double sampled = 0, raw = 0;
  std::uint64_t rays = 0;
  for (auto _ : state) {
    options.record_hits = true;
    const auto full = svolod::baker::SampleSixAxes(mesh, options, nullptr);
    options.record_hits = false;
    const auto bare = svolod::baker::SampleSixAxes(mesh, options, nullptr);
    sampled = full.ray_seconds;
    raw = bare.ray_seconds;
    rays = bare.rays;
  }
  state.counters["triangles"] = static_cast<double>(mesh.triangles.size());
  state.counters["rays"] = static_cast<double>(rays);
  state.counters["sampled_s"] = sampled;
  state.counters["raw_embree_s"] = raw;
  state.counters["sampled_over_raw"] = raw > 0 ? sampled / raw : 0;
  state.counters["raw_Mrays_per_s"] = raw > 0 ? static_cast<double>(rays) / raw / 1e6 : 0;
}
BENCHMARK(BM_RaysVsRawEmbree)
    ->Name("rays_vs_raw_embree")
    ->Arg(256)
    ->Arg(1024)
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

// A scan made denser by `level` Loop subdivisions, written once per process as a binary PLY
// through OpenMesh: the input a farm job gets (load included in the bake). The bunny at level 2
// is the "1M-triangle mesh" (1,111,216 triangles); the Armadillo at level 3 is 5.5M triangles.
struct TempFile {
  fs::path path;
  ~TempFile() {
    if (!path.empty()) fs::remove(path);
  }
};

fs::path WriteSubdividedPly(const fs::path& source, int level, const char* tag) {
  const fs::path out = fs::temp_directory_path() / ("svolod-bench-" + std::string(tag) + "-" +
                                                    std::to_string(getpid()) + ".ply");
  if (!fs::exists(source)) return fs::path();
  svolod::baker::TessellateOptions tess;
  tess.level = level;
  const svolod::baker::TriangleMesh mesh =
      svolod::baker::Tessellate(svolod::baker::ImportMesh(source), tess, nullptr, nullptr);
  OpenMesh::TriMesh_ArrayKernelT<> m;
  std::vector<OpenMesh::VertexHandle> v;
  v.reserve(mesh.positions.size());
  for (const auto& p : mesh.positions) v.push_back(m.add_vertex({p[0], p[1], p[2]}));
  for (const auto& t : mesh.triangles) m.add_face(v[t[0]], v[t[1]], v[t[2]]);
  if (!OpenMesh::IO::write_mesh(m, out.string(), OpenMesh::IO::Options::Binary)) return fs::path();
  return out;
}

fs::path MillionTrianglePly() {
  static const TempFile file{
      WriteSubdividedPly(kData / "scanned/bunny/bun_zipper.ply", 2, "million")};
  return file.path;
}

fs::path ArmadilloLevel3Ply() {
  static const TempFile file{
      WriteSubdividedPly(kData / "scanned/armadillo/armadillo.obj", 3, "armadillo-l3")};
  return file.path;
}

void BM_MillionTriangles(benchmark::State& s) {
  BakeOptions o;
  o.input = MillionTrianglePly();
  if (o.input.empty()) o.input = kData / "scanned/bunny/bun_zipper.ply (level 2 as PLY)";
  RunBake(s, o);
}
BENCHMARK(BM_MillionTriangles)
    ->Name("million_triangle_input")
    ->Arg(64)
    ->Arg(256)
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

float LargestExtent(const svolod::baker::TriangleMesh& mesh) {
  const svolod::Box3f b = svolod::baker::ComputeBounds(mesh.positions);
  float size = 0;
  for (int a = 0; a < 3; ++a) size = std::max(size, b.max[a] - b.min[a]);
  return size;
}

// The floor a bake cannot go under: Embree's BVH over the whole mesh (one geometry on the
// mesh's own arrays, Embree's default build) and the six-axis rays at R = vres, one through each
// cell of the root cube's faces, cast raw with rtcIntersect16 (counted, nothing shaded or
// stored). The bake casts n x n rays a voxel face (samples_per_voxel), more than this floor.
struct EmbreeFloor {
  double bvh_s = 0, rays_s = 0;
  std::uint64_t rays = 0;
};

EmbreeFloor MeasureEmbreeFloor(const svolod::baker::TriangleMesh& mesh, std::uint32_t vres) {
  using Clock = std::chrono::steady_clock;
  EmbreeFloor floor;
  const svolod::Box3f b = svolod::baker::ComputeBounds(mesh.positions);
  const float size = 1.001f * LargestExtent(mesh);
  const float spacing = size / static_cast<float>(vres);
  RTCDevice device = rtcNewDevice(nullptr);
  auto start = Clock::now();
  RTCScene scene = rtcNewScene(device);
  RTCGeometry geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                             mesh.positions.data(), 0, 12, mesh.positions.size());
  rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                             mesh.triangles.data(), 0, 12, mesh.triangles.size());
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(scene, geometry);
  rtcReleaseGeometry(geometry);
  rtcCommitScene(scene);
  floor.bvh_s = std::chrono::duration<double>(Clock::now() - start).count();
  start = Clock::now();
  std::atomic<std::uint64_t> hits{0};
  // Row (face, i): the rays j = 0..vres-1 along the face's second axis, in packets of 16.
  oneapi::tbb::parallel_for(std::uint32_t{0}, 6 * vres, [&](std::uint32_t row) {
    const int face = static_cast<int>(row / vres), a = face / 2, ba = (a + 1) % 3, ca = (a + 2) % 3;
    const float sign = face % 2 ? -1.0f : 1.0f;
    const std::uint32_t i = row % vres;
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    std::uint64_t row_hits = 0;
    for (std::uint32_t j0 = 0; j0 < vres; j0 += 16) {
      alignas(64) RTCRayHit16 packet;
      alignas(64) int valid[16];
      for (int k = 0; k < 16; ++k) {
        const std::uint32_t j = j0 + static_cast<std::uint32_t>(k);
        valid[k] = j < vres ? -1 : 0;
        float* org[3] = {packet.ray.org_x, packet.ray.org_y, packet.ray.org_z};
        float* dir[3] = {packet.ray.dir_x, packet.ray.dir_y, packet.ray.dir_z};
        org[a][k] = sign > 0 ? b.min[a] - 0.01f * size : b.min[a] + 1.01f * size;
        org[ba][k] = b.min[ba] + (static_cast<float>(i) + 0.5f) * spacing;
        org[ca][k] = b.min[ca] + (static_cast<float>(j) + 0.5f) * spacing;
        dir[a][k] = sign, dir[ba][k] = 0, dir[ca][k] = 0;
        packet.ray.tnear[k] = 0;
        packet.ray.tfar[k] = 1.02f * size;
        packet.ray.time[k] = 0;
        packet.ray.mask[k] = ~0u;
        packet.ray.id[k] = static_cast<unsigned>(k);
        packet.ray.flags[k] = 0;
        packet.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect16(valid, scene, &context, &packet);
      for (int k = 0; k < 16; ++k)
        row_hits += valid[k] && packet.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
    }
    hits += row_hits;
  });
  floor.rays_s = std::chrono::duration<double>(Clock::now() - start).count();
  floor.rays = 6ull * vres * vres;
  rtcReleaseScene(scene);
  rtcReleaseDevice(device);
  benchmark::DoNotOptimize(hits.load());
  return floor;
}

// The 5.5M-triangle Armadillo against another method on the same mesh, in the same process: the
// other first, on the PLY loaded and kept at level 0 (as the bake's auto level keeps it), then
// the bake, which loads the file again. False when the input is missing.
bool DenseScanAgainst(
    benchmark::State& state,
    const std::function<void(const svolod::baker::TriangleMesh&, std::uint32_t vres)>& other) {
  const fs::path input = ArmadilloLevel3Ply();
  if (input.empty()) {
    state.SkipWithError("missing scanned/armadillo/armadillo.obj");
    return false;
  }
  const auto vres = static_cast<std::uint32_t>(state.range(0));
  other(svolod::baker::Tessellate(svolod::baker::ImportMesh(input),
                                  svolod::baker::TessellateOptions{.level = 0}, nullptr, nullptr),
        vres);
  BakeOptions o;
  o.input = input;
  RunBake(state, o);
  state.counters["load_MB_per_s"] =
      static_cast<double>(fs::file_size(input)) / 1e6 / state.counters["load_s"];
  return true;
}

// bake_over_floor excludes the bake's load_s.
void BM_DenseScanVsFloor(benchmark::State& state) {
  EmbreeFloor floor;
  if (!DenseScanAgainst(state, [&](const svolod::baker::TriangleMesh& mesh, std::uint32_t vres) {
        floor = MeasureEmbreeFloor(mesh, vres);
      }))
    return;
  const double floor_s = floor.bvh_s + floor.rays_s;
  const double bake_s = state.counters["tessellate_s"] + state.counters["bvh_s"] +
                        state.counters["rays_s"] + state.counters["filter_s"] +
                        state.counters["write_s"];
  state.counters["floor_bvh_s"] = floor.bvh_s;
  state.counters["floor_rays_s"] = floor.rays_s;
  state.counters["floor_rays"] = static_cast<double>(floor.rays);
  state.counters["floor_s"] = floor_s;
  state.counters["bake_excl_load_s"] = bake_s;
  state.counters["bake_over_floor"] = bake_s / floor_s;
}
BENCHMARK(BM_DenseScanVsFloor)
    ->Name("dense_scan_vs_floor")
    ->Arg(256)
    ->Arg(1024)
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

#if defined(SVOLOD_HAVE_OPENVDB)
// The whole bake of the 5.5M-triangle PLY (load included) against OpenVDB's narrow-band level
// set of the same mesh at the same voxel size (meshToLevelSet, half width 3, the mesh already
// loaded), side by side in one process.
void BM_DenseScanVsOpenVdb(benchmark::State& state) {
  double vdb_s = 0;
  std::uint64_t vdb_voxels = 0;
  if (!DenseScanAgainst(state, [&](const svolod::baker::TriangleMesh& mesh, std::uint32_t vres) {
        std::vector<openvdb::Vec3s> points;
        points.reserve(mesh.positions.size());
        for (const auto& p : mesh.positions) points.emplace_back(p[0], p[1], p[2]);
        std::vector<openvdb::Vec3I> triangles;
        triangles.reserve(mesh.triangles.size());
        for (const auto& t : mesh.triangles) triangles.emplace_back(t[0], t[1], t[2]);
        openvdb::initialize();
        const float voxel = LargestExtent(mesh) / static_cast<float>(vres);
        const auto start = std::chrono::steady_clock::now();
        const openvdb::FloatGrid::Ptr grid = openvdb::tools::meshToLevelSet<openvdb::FloatGrid>(
            *openvdb::math::Transform::createLinearTransform(voxel), points, triangles, 3.0f);
        vdb_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        vdb_voxels = grid->activeVoxelCount();
      }))
    return;
  const double bake_s = state.counters["load_s"] + state.counters["tessellate_s"] +
                        state.counters["bvh_s"] + state.counters["rays_s"] +
                        state.counters["filter_s"] + state.counters["write_s"];
  state.counters["openvdb_s"] = vdb_s;
  state.counters["openvdb_active_voxels"] = static_cast<double>(vdb_voxels);
  state.counters["bake_s"] = bake_s;
  state.counters["openvdb_over_bake"] = vdb_s / bake_s;
}
BENCHMARK(BM_DenseScanVsOpenVdb)
    ->Name("dense_scan_vs_openvdb")
    ->Arg(256)
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();
#endif

void BM_Bunny(benchmark::State& s) {
  RunBake(s, Scan("scanned/bunny/bun_zipper.ply"));
}
void BM_Armadillo(benchmark::State& s) {
  RunBake(s, Scan("scanned/armadillo/armadillo.obj"));
}
void BM_DisplacedCage(benchmark::State& s) {
  RunBake(s, DisplacedCage());
}

#define SVOLOD_BAKE_BENCH(fn, name) \
  BENCHMARK(fn)                     \
      ->Name(name)                  \
      ->Arg(64)                     \
      ->Arg(256)                    \
      ->Arg(1024)                   \
      ->Unit(benchmark::kSecond)    \
      ->Iterations(1)               \
      ->UseRealTime()

SVOLOD_BAKE_BENCH(BM_Bunny, "bunny");
SVOLOD_BAKE_BENCH(BM_Armadillo, "armadillo");
SVOLOD_BAKE_BENCH(BM_DisplacedCage, "displaced_cage");

}  // namespace

BENCHMARK_MAIN();
