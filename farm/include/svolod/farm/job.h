// One farm job: `svolod farm run DIR --job I`. Idempotent (a job whose verified output is in the
// store ends at once) and crash-safe (the output is renamed into place whole, so a task killed at
// any point leaves no broken file), and it logs what it did to DIR/logs/I.jsonl.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

namespace svolod::farm {

// The job's log: JSON lines, appended, one "start" and one "end" per attempt with "stage" lines
// between them (each with its seconds), so that a log whose last attempt has no "end" belongs to
// a task still running or killed.
std::filesystem::path JobLogPath(const std::filesystem::path& dir, std::size_t job);

// What the job's "end" line says happened.
inline constexpr const char* kOutcomeBaked = "baked";
inline constexpr const char* kOutcomeAlreadyDone = "already_done";  // found in the store
inline constexpr const char* kOutcomeSkipped = "skipped";           // an SVO could not save memory
inline constexpr const char* kOutcomeRefused = "refused";           // the baker refused the group
inline constexpr const char* kOutcomeFailed = "failed";

struct JobResult {
  int exit_code = 0;    // tools/exit_codes.h: 0 done, 1 out of memory or another failure, 2 bad
                        // input (a missing mesh, a scene changed since the plan), 3 the store or
                        // the log could not be written
  std::string outcome;  // kOutcome*
  std::string message;  // the error of a failure, the reason of a refusal
};

// Runs job `job` of the plan in `dir`. Never throws: every failure is in the result and in the
// log's "end" line. SVOLOD_FARM_HOLD_BEFORE_COMMIT_S (seconds; for the crash-safety tests) holds
// the finished output in its temporary file before renaming it into the store, after logging a
// "hold" line.
JobResult RunFarmJob(const std::filesystem::path& dir, std::size_t job);

}  // namespace svolod::farm
