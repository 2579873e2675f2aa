#include "svolod/baker/bake.h"

#include <xxhash.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <vector>

#include "svolod/baker/error.h"
#include "svolod/baker/import.h"
#include "svolod/baker/memory_budget.h"
#include "svolod/baker/tessellate.h"
#include "svolod/baker/texture_cache.h"
#include "svolod/format/atomic_file.h"
#include "svolod/format/writer.h"

namespace svolod::baker {

namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// XXH3-64 of a file's bytes, as 16 hex digits ("" when it cannot be read).
std::string FileHash(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  XXH3_state_t* state = XXH3_createState();
  XXH3_64bits_reset(state);
  std::vector<char> buffer(1 << 20);
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    XXH3_64bits_update(state, buffer.data(), static_cast<std::size_t>(in.gcount()));
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx",
                static_cast<unsigned long long>(XXH3_64bits_digest(state)));
  XXH3_freeState(state);
  return hex;
}

std::uint32_t Log2(std::uint32_t pow2) {
  std::uint32_t d = 0;
  while ((1u << d) < pow2) ++d;
  return d;
}

// Every texture a bake will read, checked up front so a bad path fails before minutes of work;
// the message names the asset and the material as well as the texture.
void RequireTextures(const std::string& source, const std::vector<Material>& materials,
                     TextureCache& textures) {
  for (const Material& m : materials) {
    const MaterialTextures& t = m.textures;
    for (const std::string* path : {&t.base_color, &t.roughness, &t.metallic, &t.metallic_roughness,
                                    &t.normal, &t.displacement, &t.alpha}) {
      if (path->empty()) continue;
      try {
        textures.Require(*path);
      } catch (const InputError& e) {
        throw InputError(source + ": material '" + m.name + "': " + e.what());
      }
    }
  }
}

template <class T>
std::uint64_t ArrayBytes(const std::vector<T>& v) {
  return sizeof(T) * v.size();
}

}  // namespace

std::vector<std::byte> BakeTriangleMesh(
    TriangleMesh mesh, TextureCache& textures, const MeshBakeOptions& options,
    const std::string& what, BakeSummary& summary,
    const std::function<std::string(const BakeSummary&)>& metadata, const BakeProgress& progress) {
  auto report = [&](const char* stage, double fraction) {
    if (progress) progress(stage, fraction);
  };
  summary.mesh_bytes = ArrayBytes(mesh.positions) + ArrayBytes(mesh.normals) +
                       ArrayBytes(mesh.triangles) + ArrayBytes(mesh.corner_uvs) +
                       ArrayBytes(mesh.triangle_materials);
  const Box3f bounds = ComputeBounds(mesh.positions);
  SampleOptions sampling;
  FitRootCube(bounds, options.vres, sampling);
  if (!(sampling.root_size > 0)) throw InputError(what + ": the mesh has no extent");

  // Sample from six axes (Section 5). Embree shares the vertex array when it may read 4 bytes
  // past its end (sample/embree_scene.cpp); reserved now, while the mesh is all there is.
  mesh.positions.reserve(mesh.positions.size() + 1);
  report("rays", 0);
  sampling.samples_per_voxel = options.samples_per_voxel;
  sampling.mode = options.sampling;
  sampling.seed = options.seed;
  // Refused at once when even the samples could not be held (one triangle at vres 16384 threw
  // bad_alloc after 17 s, and vres 1000000 ran on): a first-hit ray stores at most a sample,
  // gathered once more from the threads' chunks, and where its first hit lies (9 bytes while
  // they are coded, sample.h's FirstHits).
  const std::uint64_t rays = SixAxisRayCount(bounds, sampling);
  const double sample_bytes = static_cast<double>(rays) * (2.0 * sizeof(SurfaceSample) + 9);
  if (const std::uint64_t available = AvailableMemoryBytes();
      sample_bytes > static_cast<double>(available))
    throw InputError(what + ": a bake at vres " + std::to_string(options.vres) + " casts " +
                     std::to_string(rays) + " rays, whose samples may take " +
                     FormatBytes(static_cast<std::uint64_t>(sample_bytes)) +
                     "; this process may use " + FormatBytes(available) +
                     " (lower --vres or --samples-per-voxel)");
  SampleSet samples =
      SampleSixAxes(mesh, sampling, &textures, [&](double f) { report("rays", f); });
  summary.bvh_s = samples.bvh_seconds;
  summary.rays_s = samples.ray_seconds;
  summary.rays = samples.rays;
  summary.samples = samples.samples.size();
  summary.sample_bytes = ArrayBytes(samples.samples);
  if (samples.samples.empty()) throw InputError(what + ": no ray hit the mesh, nothing to bake");
  const std::vector<Material> materials = std::move(mesh.materials);
  mesh = TriangleMesh();  // the samples hold all the filter needs
  ReleaseFreedMemory();

  // Filter into the octree (Sections 5.1-5.3, 6).
  const auto start = Clock::now();
  report("filter", 0);
  SvoBuildOptions build;
  build.depth = Log2(sampling.vres);
  build.root_min = sampling.root_min;
  build.root_size = sampling.root_size;
  build.bbox_min = bounds.min;
  build.bbox_max = bounds.max;
  build.distribution = options.distribution;
  build.contours = options.contours;
  build.sample_spacing = samples.sample_spacing;
  const BuiltSvo svo = BuildSvo(samples.samples, materials, &textures, build, &samples.first_hits);
  std::vector<SurfaceSample>().swap(samples.samples);  // before the file's bytes are made
  std::vector<std::uint32_t>().swap(samples.first_hits.codes);
  ReleaseFreedMemory();
  summary.voxels = svo.geometry.size();
  summary.inner_nodes = svo.inner_geometry.size();
  summary.brdf = svo.clustering;
  summary.filter_s = Since(start);
  return format::SerializeSvo(svo.contents(metadata(summary)));
}

BakeSummary Bake(const BakeOptions& options, const BakeProgress& progress) {
  auto report = [&](const char* stage, double fraction) {
    if (progress) progress(stage, fraction);
  };
  if (options.mesh.vres == 0 || options.mesh.vres > (1u << format::kMaxDepth))
    throw InputError("--vres must be between 1 and " + std::to_string(1u << format::kMaxDepth));
  if (options.mesh.samples_per_voxel == 0 || options.mesh.samples_per_voxel > 4096)
    throw InputError("--samples-per-voxel must be from 1 to 4096");
  BakeSummary summary;
  summary.vres = options.mesh.vres;  // any: FitRootCube pads the root cube to the octree's

  // Load.
  auto start = Clock::now();
  report("load", 0);
  PolyMesh cage = ImportMesh(options.input);
  ReleaseFreedMemory();  // the reader's buffers
  summary.warnings.insert(summary.warnings.end(), cage.warnings.begin(), cage.warnings.end());
  if (!options.material_file.empty()) ApplyMaterials(cage, LoadMaterialFile(options.material_file));
  if (!options.displace_map.empty()) {
    for (Material& m : cage.materials) {
      m.textures.displacement = options.displace_map;
      m.displacement = {options.displace_scale, options.displace_bias};
    }
  }
  TextureCache textures;
  RequireTextures(options.input.string(), cage.materials, textures);
  summary.cage_faces = cage.face_count();
  summary.load_s = Since(start);

  // Tessellate to about half a voxel (never finer), displace. Tessellate validates the cage and
  // applies the non-manifold policy.
  start = Clock::now();
  report("tessellate", 0);
  const Box3f cage_bounds = ComputeBounds(cage.positions);
  float extent = 0;
  for (int a = 0; a < 3; ++a) extent = std::max(extent, cage_bounds.max[a] - cage_bounds.min[a]);
  if (!(extent > 0) || !std::isfinite(extent))
    throw InputError(options.input.string() + ": the mesh has no extent");
  TessellateOptions tess;
  tess.level = options.subdiv_level;
  tess.max_level = options.max_subdiv_level;
  tess.target_edge_length = 0.5f * extent / static_cast<float>(summary.vres);
  tess.allow_nonmanifold = options.allow_nonmanifold;
  TessellateReport tess_report;
  TriangleMesh mesh = Tessellate(cage, tess, &textures, &tess_report);
  if (!tess_report.warning.empty()) summary.warnings.push_back(tess_report.warning);
  summary.subdiv_level = tess_report.level;
  summary.subdiv_scheme = tess_report.scheme;
  summary.triangles = mesh.triangles.size();
  summary.tessellate_s = Since(start);
  cage = PolyMesh();  // the tessellated mesh is all the rest needs; a 1M-face cage is 30 MB
  ReleaseFreedMemory();

  const std::vector<std::byte> bytes = BakeTriangleMesh(
      std::move(mesh), textures, options.mesh, options.input.string(), summary,
      [&](const BakeSummary& filled) { return BakeMetadata(options, filled); }, progress);

  // Write, atomically.
  start = Clock::now();
  report("write", 0);
  format::WriteFileAtomically(options.output, bytes);
  summary.file_bytes = bytes.size();
  summary.write_s = Since(start);
  report("done", 1);
  return summary;
}

std::string BakeMetadata(const BakeOptions& o, const BakeSummary& s) {
  using nlohmann::json;
  json bake = {
      {"vres", s.vres},
      {"distribution", std::string(format::DistributionName(o.mesh.distribution))},
      {"contours", o.mesh.contours},
      {"subdiv", o.subdiv_level < 0 ? json("auto") : json(o.subdiv_level)},
      {"subdiv_level", s.subdiv_level},
      {"max_subdiv_level", o.max_subdiv_level},
      {"samples_per_voxel", o.mesh.samples_per_voxel},
      {"sampling", SamplingModeName(o.mesh.sampling)},
      {"seed", o.mesh.seed},
      {"allow_nonmanifold", o.allow_nonmanifold},
  };
  if (!o.displace_map.empty())
    bake["displace"] = {{"map", o.displace_map},
                        {"hash", FileHash(o.displace_map)},
                        {"scale", o.displace_scale},
                        {"bias", o.displace_bias}};
  json source = {{"path", o.input.string()}, {"hash", FileHash(o.input)}};
  if (!o.material_file.empty())
    source["material_file"] = {{"path", o.material_file.string()},
                               {"hash", FileHash(o.material_file)}};
  json meta = {{"tool", "svolod " SVOLOD_VERSION},
               {"bake_revision", kBakeRevision},
               {"source", source},
               {"bake", bake},
               {"result",
                {{"cage_faces", s.cage_faces},
                 {"triangles", s.triangles},
                 {"samples", s.samples},
                 {"voxels", s.voxels},
                 {"brdf_entries", s.brdf.entries},
                 {"brdf_rms_error", s.brdf.rms_error}}}};
  return meta.dump();
}

}  // namespace svolod::baker
