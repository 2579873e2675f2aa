#include "svolod/farm/job.h"
#include "farm_internal.h"

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <ctime>
#include <map>
#include <new>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <thread>

#include "svolod/baker/error.h"
#include "svolod/baker/memory_budget.h"
#include "svolod/farm/manifest.h"
#include "svolod/format/error.h"
#include "svolod/scene/bake_cache.h"
#include "svolod/scene/group_bake.h"

namespace svolod::farm {

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// The job's log: JSON lines, each stamped with the time.
class JobLog {
 public:
  explicit JobLog(const std::filesystem::path& path) : file_(path) {}
  bool ok() const { return file_.ok(); }
  void Write(json line) {
    line["time"] = UtcNow();
    (void)file_.Append(line.dump());  // a full disk loses the log, not the bake
  }

 private:
  LineAppender file_;
};

struct Failure {
  int exit_code;
  std::string message;
};

// The group as the plan saw it, checked against the scene as it is now: the same instances and
// the same content address, or the job refuses to bake something the plan did not ask for.
scene::GroupBake CheckedGroup(const FarmManifest& manifest, const FarmJob& job,
                              const scene::Scene& scene,
                              const std::vector<scene::Instance>& instances) {
  const std::string what = manifest.scene.string() + ": group '" + job.group + "'";
  scene::GroupBake g;
  g.name = job.group;
  g.bake = job.bake;
  g.forced = job.forced;
  g.triangles_replaced = job.triangles_replaced;
  g.triangles_baked = job.triangles_baked;
  for (const JobInstance& i : job.instances) {
    const auto k = static_cast<std::size_t>(i.index);
    if (k >= instances.size() || instances[k].path != i.path || instances[k].mesh != i.mesh)
      throw baker::InputError(what + ": instance '" + i.path +
                              "' is not where the plan found it: the scene changed since the "
                              "plan; run `svolod farm plan` again");
    g.items.push_back(i.index);
    g.levels.push_back(i.level);
  }
  g.key = scene::GroupKey(scene, instances, g.items, g.levels, g.bake);
  if (g.key != job.key)
    throw baker::InputError(what + ": its inputs changed since the plan (key " + g.key +
                            ", planned " + job.key + "); run `svolod farm plan` again");
  return g;
}

double HoldSeconds() {
  const char* text = std::getenv("SVOLOD_FARM_HOLD_BEFORE_COMMIT_S");
  if (!text || !*text) return 0;
  char* end = nullptr;
  const double s = std::strtod(text, &end);
  return (end && *end == '\0' && s > 0 && s < 86400) ? s : 0;
}

JobResult Run(const FarmManifest& manifest, const FarmJob& job, JobLog& log) {
  const scene::BakeCache cache(manifest.store);
  if (cache.Find(job.key)) return {0, kOutcomeAlreadyDone, ""};

  auto t = Clock::now();
  std::set<int> meshes;
  for (const JobInstance& i : job.instances) meshes.insert(i.mesh);
  scene::SceneLoadOptions load;
  load.import_mesh = [&](std::size_t m) { return meshes.count(static_cast<int>(m)) > 0; };
  const scene::Scene scene = scene::LoadScene(manifest.scene, load);
  const std::vector<scene::Instance> instances = scene::FlattenInstances(scene);
  const scene::GroupBake group = CheckedGroup(manifest, job, scene, instances);
  log.Write({{"event", "stage"}, {"stage", "load"}, {"seconds", Since(t)}});

  t = Clock::now();
  baker::TextureCache textures;
  std::map<std::pair<int, int>, baker::TriangleMesh> tessellated;
  std::vector<std::string> warnings;
  baker::TriangleMesh merged =
      scene::MergeGroup(instances, group, [&](int mesh, int level) -> const baker::TriangleMesh& {
        auto it = tessellated.find({mesh, level});
        if (it == tessellated.end()) {
          std::string warning;
          it = tessellated
                   .emplace(std::pair(mesh, level),
                            scene::TessellateAsset(scene.meshes[static_cast<std::size_t>(mesh)],
                                                   level, textures, &warning))
                   .first;
          if (!warning.empty()) warnings.push_back(warning);
        }
        return it->second;
      });
  tessellated.clear();
  log.Write({{"event", "stage"},
             {"stage", "tessellate"},
             {"seconds", Since(t)},
             {"triangles", merged.triangles.size()},
             {"warnings", warnings}});

  t = Clock::now();
  scene::GroupBakeResult result =
      scene::BakeMergedGroup(scene, group, std::move(merged), manifest.max_svo_fraction, textures);
  log.Write({{"event", "stage"},
             {"stage", "bake"},
             {"seconds", Since(t)},
             {"bvh_s", result.summary.bvh_s},
             {"rays_s", result.summary.rays_s},
             {"filter_s", result.summary.filter_s},
             {"voxels", result.summary.voxels}});
  if (result.outcome == scene::GroupBakeOutcome::kSkipped)
    return {0, kOutcomeSkipped,
            "even its fewest voxels outweigh its triangles: render keeps it as triangles"};
  if (result.outcome == scene::GroupBakeOutcome::kRefused)
    return {0, kOutcomeRefused, result.message + "; render keeps it as triangles"};

  t = Clock::now();
  const double hold = HoldSeconds();
  cache.Store(job.key, result.bytes, [&] {
    if (hold <= 0) return;
    log.Write({{"event", "hold"}, {"seconds", hold}});
    std::this_thread::sleep_for(std::chrono::duration<double>(hold));
  });
  log.Write({{"event", "stage"},
             {"stage", "store"},
             {"seconds", Since(t)},
             {"file_bytes", result.bytes.size()}});
  return {0, kOutcomeBaked, ""};
}

}  // namespace

std::filesystem::path JobLogPath(const std::filesystem::path& dir, std::size_t job) {
  return dir / "logs" / (std::to_string(job) + ".jsonl");
}

JobResult RunFarmJob(const std::filesystem::path& dir, std::size_t job) {
  const auto start = Clock::now();
  std::error_code error;
  if (std::filesystem::is_directory(dir, error))
    std::filesystem::create_directories(dir / "logs", error);
  JobLog log(JobLogPath(dir, job));
  if (!log.ok())
    return {3, kOutcomeFailed,
            JobLogPath(dir, job).string() + ": cannot open the job's log for appending"};
  // The start line names the job's key when the manifest can be read: a plan made again into
  // the same directory renumbers its jobs, and the status reads only attempts at the same key.
  std::optional<FarmManifest> manifest;
  std::string manifest_error;
  try {
    manifest = ReadManifest(dir);
  } catch (const std::exception& e) {
    manifest_error = e.what();
  }
  json begin = {{"event", "start"}, {"job", job}, {"host", HostName()}, {"pid", getpid()}};
  if (manifest && job < manifest->jobs.size()) begin["key"] = manifest->jobs[job].key;
  for (const char* name : {"SLURM_JOB_ID", "SLURM_ARRAY_JOB_ID", "SLURM_ARRAY_TASK_ID"})
    if (const char* v = std::getenv(name)) begin[name] = v;
  log.Write(begin);
  JobResult result;
  try {
    if (!manifest) throw baker::InputError(manifest_error);
    if (job >= manifest->jobs.size())
      throw baker::InputError(ManifestPath(dir).string() + ": no job " + std::to_string(job) +
                              " (the plan has " + std::to_string(manifest->jobs.size()) + ")");
    result = Run(*manifest, manifest->jobs[job], log);
  } catch (const baker::InputError& e) {
    result = {2, kOutcomeFailed, e.what()};
  } catch (const format::FormatError& e) {
    result = {2, kOutcomeFailed, e.what()};
  } catch (const format::IoError& e) {
    result = {3, kOutcomeFailed, e.what()};
  } catch (const std::bad_alloc&) {
    result = {1, kOutcomeFailed, "out of memory"};
  } catch (const std::exception& e) {
    result = {1, kOutcomeFailed, e.what()};
  }
  json end = {{"event", "end"},
              {"exit_code", result.exit_code},
              {"outcome", result.outcome},
              {"seconds", Since(start)},
              {"peak_rss_bytes", baker::PeakRssBytes()}};
  if (!result.message.empty()) end[result.exit_code == 0 ? "message" : "error"] = result.message;
  log.Write(end);
  return result;
}

}  // namespace svolod::farm
