// Where a farm plan stands, from its store and its jobs' logs alone, so that any farm manager's
// tasks can be followed: done, pending, running or failed, and for each failure its exit code and
// error line.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "svolod/farm/manifest.h"

namespace svolod::farm {

enum class JobState { kDone, kPending, kRunning, kFailed };
const char* JobStateName(JobState state);

struct JobStatus {
  std::size_t job = 0;
  JobState state = JobState::kPending;
  std::string outcome;  // the last "end" line's (job.h), when there is one
  int exit_code = 0;    // of a failure; -1 when the task left no "end" (killed)
  std::string error;    // of a failure
  std::string host;     // of the last attempt
  std::size_t attempts = 0;
};

struct FarmStatus {
  std::vector<JobStatus> jobs;
  std::size_t done = 0, pending = 0, running = 0, failed = 0;
  bool verified = false;  // every output read in full and verified (ReadFarmStatus's `verify`)
};

struct StatusOptions {
  // Every task has ended (a fan-in after all of them): an attempt with no "end" line was killed,
  // and a job never started has failed.
  bool tasks_over = false;
  // Verify every output in the store in full (format::SvoFile::Verify, as `svolod inspect
  // --verify`); a corrupt one fails its job.
  bool verify = false;
};

FarmStatus ReadFarmStatus(const std::filesystem::path& dir, const FarmManifest& manifest,
                          const StatusOptions& options);

// DIR/status.json: the counts and every job's state.
std::filesystem::path StatusPath(const std::filesystem::path& dir);
std::string StatusJson(const FarmStatus& status);

}  // namespace svolod::farm
