// A farm bake plan: one job per LOD group that a render of one view selects, each a bake a farm
// task runs on its own (svolod farm run DIR --job I) into a content-addressed store that
// `svolod render --cache STORE` reads. The plan is DIR/manifest.json; the job model is plain
// enough for any farm manager: a job is an index, its inputs, its output and its memory.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "svolod/baker/bake.h"
#include "svolod/scene/prepare.h"
#include "svolod/scene/scene.h"

namespace svolod::farm {

inline constexpr int kManifestVersion = 1;

// One instance a job merges into its group's bake.
struct JobInstance {
  int index = -1;    // into the scene's FlattenInstances list
  std::string path;  // its node path, checked by the job against the scene it loads
  int mesh = -1;     // into Scene::meshes
  int level = 0;     // subdivision level of the bake
};

struct FarmJob {
  std::size_t index = 0;
  std::string key;    // the content address (scene::GroupKey)
  std::string group;  // the group's name
  std::vector<JobInstance> instances;
  baker::MeshBakeOptions bake;
  bool forced = false;
  std::uint64_t triangles_replaced = 0, triangles_baked = 0;
  // scene::EstimateGroupBake (scene/resource_estimate.h): the task's leaf voxels, its time on one
  // core, and the peak memory it asks the farm for.
  double estimated_voxels = 0;
  double predicted_seconds = 0;
  std::uint64_t predicted_peak_bytes = 0;
  std::vector<std::string> inputs;  // every file the bake reads: meshes and textures
  std::filesystem::path output;     // <store>/<key>.svo
  bool done_at_plan = false;        // verified in the store when planned
};

struct FarmManifest {
  std::filesystem::path scene;  // absolute
  std::filesystem::path store;  // absolute
  double max_svo_fraction = scene::kDefaultMaxSvoFraction;
  // The view the LOD was selected for, for the record (the jobs do not need it).
  double lambda = 1, vmax = 256, offscreen_multiplier = 4;
  int width = 0, height = 0;
  runtime::Camera camera;
  std::vector<FarmJob> jobs;
};

// Runs the selection that PrepareScene runs for these options (scene::PlanGroupBakes) and makes
// one job per group; jobs whose verified output is already in `store` are marked done.
FarmManifest PlanFarm(const scene::Scene& scene, const scene::PrepareOptions& options,
                      const std::filesystem::path& store);

std::filesystem::path ManifestPath(const std::filesystem::path& dir);
// Writes DIR/manifest.json atomically and creates DIR/logs.
void WriteManifest(const std::filesystem::path& dir, const FarmManifest& manifest);
// Throws baker::InputError naming the file and the problem.
FarmManifest ReadManifest(const std::filesystem::path& dir);

}  // namespace svolod::farm
