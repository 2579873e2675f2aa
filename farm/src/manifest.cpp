#include "svolod/farm/manifest.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "svolod/baker/error.h"
#include "svolod/baker/sample.h"
#include "svolod/format/atomic_file.h"
#include "svolod/format/error.h"
#include "svolod/format/spec.h"
#include "svolod/scene/bake_cache.h"
#include "svolod/scene/group_bake.h"
#include "svolod/scene/resource_estimate.h"

namespace svolod::farm {

namespace {

using nlohmann::json;

std::filesystem::path Absolute(const std::filesystem::path& p) {
  return std::filesystem::absolute(p).lexically_normal();
}

std::vector<std::string> JobInputs(const scene::Scene& scene, const std::vector<int>& meshes) {
  std::set<std::string> files;
  const auto add = [&](const std::string& path) {
    if (!path.empty()) files.insert(Absolute(path).string());
  };
  for (int m : meshes) {
    const std::shared_ptr<const baker::PolyMesh> cage =
        scene.meshes[static_cast<std::size_t>(m)].cage.Get();
    add(cage->source);
    for (const baker::Material& material : cage->materials) {
      const baker::MaterialTextures& t = material.textures;
      for (const std::string* path :
           {&t.base_color, &t.roughness, &t.metallic, &t.metallic_roughness, &t.normal,
            &t.displacement, &t.emission, &t.alpha})
        add(*path);
    }
  }
  return {files.begin(), files.end()};
}

json BakeJson(const baker::MeshBakeOptions& b) {
  return {{"vres", b.vres},
          {"distribution", format::DistributionName(b.distribution)},
          {"contours", b.contours},
          {"samples_per_voxel", b.samples_per_voxel},
          {"sampling", baker::SamplingModeName(b.sampling)},
          {"seed", b.seed}};
}

json CameraJson(const runtime::Camera& c) {
  return {{"eye", {c.eye.x, c.eye.y, c.eye.z}},   {"target", {c.target.x, c.target.y, c.target.z}},
          {"up", {c.up.x, c.up.y, c.up.z}},       {"vertical_fov_degrees", c.vertical_fov_degrees},
          {"aperture_radius", c.aperture_radius}, {"focus_distance", c.focus_distance}};
}

// Reading: every value checked, every refusal naming the file and the JSON path.
class ManifestReader {
 public:
  explicit ManifestReader(std::filesystem::path path) : path_(std::move(path)) {}

  FarmManifest Run() {
    std::ifstream in(path_, std::ios::binary);
    if (!in) Fail("", "cannot be read (is this a directory that `svolod farm plan` wrote?)");
    std::stringstream text;
    text << in.rdbuf();
    json root;
    try {
      root = json::parse(text.str());
    } catch (const json::exception& e) {
      Fail("", std::string("not valid JSON: ") + e.what());
    }
    if (!root.is_object()) Fail("", "must be a JSON object");
    if (!root.contains("svolod_farm") || root["svolod_farm"] != kManifestVersion)
      Fail("svolod_farm", "must be " + std::to_string(kManifestVersion) +
                              " (the manifest version this svolod reads)");
    FarmManifest m;
    m.scene = String(root, "scene");
    m.store = String(root, "store");
    m.max_svo_fraction = Number(root, "max_svo_fraction");
    const json& jobs = Get(root, "jobs", "jobs");
    if (!jobs.is_array()) Fail("jobs", "must be an array");
    for (std::size_t i = 0; i < jobs.size(); ++i) m.jobs.push_back(Job(jobs[i], i));
    return m;
  }

 private:
  [[noreturn]] void Fail(const std::string& where, const std::string& problem) const {
    throw baker::InputError(path_.string() + ": " + (where.empty() ? "" : where + ": ") + problem);
  }
  const json& Get(const json& j, const char* key, const std::string& where) const {
    if (!j.is_object() || !j.contains(key)) Fail(where, "missing");
    return j[key];
  }
  std::string String(const json& j, const char* key, const std::string& at = "") const {
    const std::string where = at.empty() ? key : at + "." + key;
    const json& v = Get(j, key, where);
    if (!v.is_string()) Fail(where, "must be a string");
    return v.get<std::string>();
  }
  double Number(const json& j, const char* key, const std::string& at = "") const {
    const std::string where = at.empty() ? key : at + "." + key;
    const json& v = Get(j, key, where);
    if (!v.is_number() || !std::isfinite(v.get<double>())) Fail(where, "must be a number");
    return v.get<double>();
  }
  std::uint64_t Unsigned(const json& j, const char* key, const std::string& at) const {
    const std::string where = at + "." + key;
    const json& v = Get(j, key, where);
    if (!v.is_number_unsigned()) Fail(where, "must be a non-negative integer");
    return v.get<std::uint64_t>();
  }
  bool Bool(const json& j, const char* key, const std::string& at) const {
    const std::string where = at + "." + key;
    const json& v = Get(j, key, where);
    if (!v.is_boolean()) Fail(where, "must be true or false");
    return v.get<bool>();
  }

  FarmJob Job(const json& j, std::size_t i) const {
    const std::string at = "jobs[" + std::to_string(i) + "]";
    FarmJob job;
    job.index = i;
    if (Unsigned(j, "job", at) != i) Fail(at + ".job", "must be its index, " + std::to_string(i));
    job.key = String(j, "key", at);
    if (job.key.size() != 32 || job.key.find_first_not_of("0123456789abcdef") != std::string::npos)
      Fail(at + ".key", "must be 32 hex digits");
    job.group = String(j, "group", at);
    job.output = String(j, "output", at);
    const json& instances = Get(j, "instances", at + ".instances");
    if (!instances.is_array() || instances.empty()) Fail(at + ".instances", "must be a list");
    for (std::size_t k = 0; k < instances.size(); ++k) {
      const std::string ik = at + ".instances[" + std::to_string(k) + "]";
      JobInstance inst;
      inst.index = static_cast<int>(
          std::min<std::uint64_t>(Unsigned(instances[k], "index", ik), std::uint64_t{1} << 30));
      inst.path = String(instances[k], "path", ik);
      inst.mesh = static_cast<int>(
          std::min<std::uint64_t>(Unsigned(instances[k], "mesh", ik), std::uint64_t{1} << 30));
      inst.level =
          static_cast<int>(std::min<std::uint64_t>(Unsigned(instances[k], "level", ik), 8));
      job.instances.push_back(std::move(inst));
    }
    const std::string b = at + ".bake";
    const json& bake = Get(j, "bake", b);
    job.bake.vres = static_cast<std::uint32_t>(
        std::clamp<std::uint64_t>(Unsigned(bake, "vres", b), 1, 1u << format::kMaxDepth));
    if (!format::ParseDistribution(String(bake, "distribution", b), &job.bake.distribution))
      Fail(b + ".distribution", "must be vmf, ellipse or gauss");
    job.bake.contours = Bool(bake, "contours", b);
    job.bake.samples_per_voxel = static_cast<std::uint32_t>(
        std::min<std::uint64_t>(Unsigned(bake, "samples_per_voxel", b), 1024));
    if (!baker::ParseSamplingMode(String(bake, "sampling", b), &job.bake.sampling))
      Fail(b + ".sampling", "must be first-hit or all-hits");
    job.bake.seed = Unsigned(bake, "seed", b);
    job.forced = Bool(j, "forced", at);
    job.triangles_replaced = Unsigned(j, "triangles_replaced", at);
    job.triangles_baked = Unsigned(j, "triangles_baked", at);
    job.estimated_voxels = Number(j, "estimated_voxels", at);
    job.predicted_seconds = Number(j, "predicted_seconds", at);
    job.predicted_peak_bytes = Unsigned(j, "predicted_peak_bytes", at);
    for (const json& f : Get(j, "inputs", at + ".inputs"))
      if (f.is_string()) job.inputs.push_back(f.get<std::string>());
    job.done_at_plan = Bool(j, "done_at_plan", at);
    return job;
  }

  std::filesystem::path path_;
};

}  // namespace

FarmManifest PlanFarm(const scene::Scene& scene, const scene::PrepareOptions& options,
                      const std::filesystem::path& store) {
  FarmManifest m;
  m.scene = Absolute(scene.source);
  m.store = Absolute(store);
  m.max_svo_fraction = options.max_svo_fraction;
  m.lambda = options.lod.lambda, m.vmax = options.lod.vmax;
  m.offscreen_multiplier = options.lod.offscreen_multiplier;
  m.width = options.width, m.height = options.height;
  m.camera = options.camera;
  const scene::BakePlan plan = scene::PlanGroupBakes(scene, options);
  const scene::BakeCache cache(m.store);
  for (std::size_t gi = 0; gi < plan.groups.size(); ++gi) {
    const scene::GroupBake& g = plan.groups[gi];
    FarmJob& job = m.jobs.emplace_back();
    job.index = m.jobs.size() - 1;
    job.key = g.key;
    job.group = g.name;
    std::vector<int> meshes;
    for (std::size_t k = 0; k < g.items.size(); ++k) {
      const scene::Instance& inst = plan.instances[static_cast<std::size_t>(g.items[k])];
      job.instances.push_back({g.items[k], inst.path, inst.mesh, g.levels[k]});
      meshes.push_back(inst.mesh);
    }
    std::sort(meshes.begin(), meshes.end());
    meshes.erase(std::unique(meshes.begin(), meshes.end()), meshes.end());
    job.bake = g.bake;
    job.forced = g.forced;
    job.triangles_replaced = g.triangles_replaced;
    job.triangles_baked = g.triangles_baked;
    const scene::GroupBakeEstimate estimate = scene::EstimateGroupBake(scene, plan, gi);
    job.estimated_voxels = estimate.leaf_voxels;
    job.predicted_peak_bytes = scene::kProcessBytes + estimate.bytes;
    job.predicted_seconds = estimate.seconds;
    job.inputs = JobInputs(scene, meshes);
    job.output = cache.PathFor(g.key);
    job.done_at_plan = cache.Find(g.key).has_value();
  }
  return m;
}

std::filesystem::path ManifestPath(const std::filesystem::path& dir) {
  return dir / "manifest.json";
}

void WriteManifest(const std::filesystem::path& dir, const FarmManifest& m) {
  json jobs = json::array();
  for (const FarmJob& job : m.jobs) {
    json instances = json::array();
    for (const JobInstance& i : job.instances)
      instances.push_back(
          {{"index", i.index}, {"path", i.path}, {"mesh", i.mesh}, {"level", i.level}});
    jobs.push_back({{"job", job.index},
                    {"key", job.key},
                    {"group", job.group},
                    {"output", job.output.string()},
                    {"instances", instances},
                    {"bake", BakeJson(job.bake)},
                    {"forced", job.forced},
                    {"triangles_replaced", job.triangles_replaced},
                    {"triangles_baked", job.triangles_baked},
                    {"estimated_voxels", job.estimated_voxels},
                    {"predicted_seconds", job.predicted_seconds},
                    {"predicted_peak_bytes", job.predicted_peak_bytes},
                    {"inputs", job.inputs},
                    {"done_at_plan", job.done_at_plan}});
  }
  const json root = {{"svolod_farm", kManifestVersion},
                     {"tool", "svolod " SVOLOD_VERSION},
                     {"scene", m.scene.string()},
                     {"store", m.store.string()},
                     {"max_svo_fraction", m.max_svo_fraction},
                     {"view",
                      {{"lambda", m.lambda},
                       {"vmax", m.vmax},
                       {"offscreen_multiplier", m.offscreen_multiplier},
                       {"width", m.width},
                       {"height", m.height},
                       {"camera", CameraJson(m.camera)}}},
                     {"jobs", jobs}};
  std::error_code error;
  std::filesystem::create_directories(dir / "logs", error);
  if (error)
    throw format::IoError((dir / "logs").string() + ": cannot create (" + error.message() + ")");
  format::WriteFileAtomically(ManifestPath(dir), root.dump(1) + "\n");
}

FarmManifest ReadManifest(const std::filesystem::path& dir) {
  return ManifestReader(ManifestPath(dir)).Run();
}

}  // namespace svolod::farm
