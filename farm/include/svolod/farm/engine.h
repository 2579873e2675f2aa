// Running a plan's pending jobs: on this machine with a bounded pool of processes, or on Slurm as
// job arrays with a fan-in job that verifies the store. Both run the same `svolod farm run DIR
// --job I` per job, so a store baked by either is the same, byte for byte.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "svolod/farm/manifest.h"

namespace svolod::farm {

// The jobs that are not done (status.h), in index order: what a (re)submission runs.
std::vector<std::size_t> PendingJobs(const std::filesystem::path& dir,
                                     const FarmManifest& manifest);

// Jobs in tasks, consecutive in `jobs`: a task runs its jobs one after the other in one process
// (`svolod farm run DIR --job I,J,...`), which spares small groups the start of a process each
// (about 0.4 s here: the dynamic linking of OpenImageIO's dependencies). jobs_per_task jobs a
// task, or with 0 as many as make kTaskSeconds of predicted bake time (at most kMaxJobsPerTask),
// so that a process start costs a task at most about a fifth of its time.
inline constexpr double kTaskSeconds = 2;
inline constexpr std::size_t kMaxJobsPerTask = 64;
std::vector<std::vector<std::size_t>> PackTasks(const FarmManifest& manifest,
                                                const std::vector<std::size_t>& jobs,
                                                std::size_t jobs_per_task);

struct LocalOptions {
  std::filesystem::path executable;  // svolod
  std::size_t max_parallel = 1;
  std::size_t jobs_per_task = 0;  // PackTasks; 0: by predicted time
};

// Runs `jobs` in tasks (PackTasks) as child processes, at most max_parallel at once, each task's
// stdout and stderr in DIR/logs/task-I.out (I its first job); returns how many tasks exited
// non-zero.
std::size_t RunLocal(const std::filesystem::path& dir, const FarmManifest& manifest,
                     const std::vector<std::size_t>& jobs, const LocalOptions& options);

struct SlurmOptions {
  std::filesystem::path executable;  // svolod, on a file system every node sees
  std::string partition;             // empty: the cluster's default
  std::size_t max_parallel = 0;      // %N throttle of each array; 0: none
  std::size_t max_array_size = 0;    // 0: Slurm's MaxArraySize (scontrol show config), else 1001
  std::size_t jobs_per_task = 0;     // PackTasks within each memory class; 0: by predicted time
  std::string sbatch = "sbatch";
};

struct SlurmSubmission {
  struct Array {
    std::string job_id;
    std::vector<std::vector<std::size_t>> tasks;  // task i runs tasks[i]
    std::uint64_t mem_mib = 0;
  };
  std::vector<Array> arrays;
  std::string fan_in_job_id;
};

// One sbatch --array per memory class and per MaxArraySize tasks, each with the --mem its jobs'
// predictions need (the largest, rounded up to a power of two), then a fan-in job
// (--dependency=afterany on every array, so that failed tasks never leave it pending) that runs
// `svolod farm verify DIR`. Records the submission in DIR/submissions.jsonl. Throws format::IoError
// when sbatch fails, with its output.
SlurmSubmission SubmitSlurm(const std::filesystem::path& dir, const FarmManifest& manifest,
                            const std::vector<std::size_t>& jobs, const SlurmOptions& options);

// Polls `scontrol show job` until the Slurm job (every task of an array) has left the queue or
// ended, or `timeout_s` passes; returns its last JobState ("COMPLETED", "FAILED", ...), or
// "UNKNOWN" once Slurm has forgotten it.
std::string WaitForSlurmJob(const std::string& job_id, double timeout_s);

}  // namespace svolod::farm
