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
  double estimated_voxels = 0;             // EstimateLeafVoxels
  double predicted_seconds = 0;            // PredictBakeSeconds, on one core of this machine
  std::uint64_t predicted_peak_bytes = 0;  // PredictBakePeakBytes: what the task asks the farm for
  std::vector<std::string> inputs;         // every file the bake reads: meshes and textures
  std::filesystem::path output;            // <store>/<key>.svo
  bool done_at_plan = false;               // verified in the store when planned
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

// A bake's peak resident memory from what the plan knows before tessellating: the process, the
// tessellated triangles (mesh arrays and Embree's BVH) and the leaf voxels (samples, filter
// arrays, the file), estimated by EstimateLeafVoxels. Calibrated against `svolod bake --json`'s
// and `farm run`'s peak_rss_bytes (README, "farm"), with room to spare: a task that asks for too
// little is killed.
std::uint64_t PredictBakePeakBytes(std::uint64_t triangles_baked, double leaf_voxels);

// A bake's time on one core from the same counts, fitted like PredictBakePeakBytes: what packing
// small jobs into tasks goes by (engine.h, PackTasks).
double PredictBakeSeconds(std::uint64_t triangles_baked, double leaf_voxels);

// Leaf voxels of a bake of a surface of `area` (world units squared) into voxels of edge
// `voxel`: a plane crosses about 1.5 voxels per voxel face of its area over all orientations, at
// most vres^3.
double EstimateLeafVoxels(double area, double voxel, std::uint32_t vres);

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
