#include "svolod/farm/status.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <fstream>
#include <nlohmann/json.hpp>

#include "farm_internal.h"
#include "svolod/farm/job.h"
#include "svolod/format/reader.h"
#include "svolod/scene/bake_cache.h"

namespace svolod::farm {

namespace {

using nlohmann::json;

// The last attempt in a job's log: its "start" line and what follows it. Lines that do not parse
// (a line cut by a full disk) are passed over.
struct LastAttempt {
  std::size_t attempts = 0;
  json start, end;
};

LastAttempt ReadLastAttempt(const std::filesystem::path& log, const std::string& key) {
  LastAttempt a;
  std::ifstream in(log);
  std::string line;
  bool ours = false;  // the current attempt is at `key` (an older plan's job I had another)
  while (std::getline(in, line)) {
    const json j = json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (!j.is_object() || !j.contains("event")) continue;
    if (j["event"] == "start") {
      ours = !j.contains("key") || j["key"] == key;
      if (!ours) continue;
      ++a.attempts;
      a.start = j;
      a.end = json();
    } else if (j["event"] == "end" && ours && !a.start.is_null()) {
      a.end = j;
    }
  }
  return a;
}

bool ProcessGone(const json& start) {
  if (!start.contains("pid") || !start["pid"].is_number_integer()) return false;
  const auto pid = start["pid"].get<pid_t>();
  return pid > 0 && kill(pid, 0) != 0 && errno == ESRCH;
}

std::string Text(const json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : "";
}

}  // namespace

const char* JobStateName(JobState state) {
  switch (state) {
    case JobState::kDone:
      return "done";
    case JobState::kPending:
      return "pending";
    case JobState::kRunning:
      return "running";
    case JobState::kFailed:
      return "failed";
  }
  return "?";
}

FarmStatus ReadFarmStatus(const std::filesystem::path& dir, const FarmManifest& manifest,
                          const StatusOptions& options) {
  FarmStatus status;
  status.verified = options.verify;
  const std::string host = HostName();
  const scene::BakeCache cache(manifest.store);
  for (const FarmJob& job : manifest.jobs) {
    JobStatus& s = status.jobs.emplace_back();
    s.job = job.index;
    const LastAttempt a = ReadLastAttempt(JobLogPath(dir, job.index), job.key);
    s.attempts = a.attempts;
    s.host = Text(a.start, "host");
    s.outcome = Text(a.end, "outcome");
    const bool ended = a.end.is_object();
    const int exit_code =
        ended && a.end["exit_code"].is_number_integer() ? a.end["exit_code"].get<int>() : -1;
    std::error_code error;
    if (std::filesystem::is_regular_file(job.output, error)) {
      // A file in the store is done only when it is whole and verified; a corrupt one fails.
      std::string problem;
      if (options.verify) {
        try {
          format::SvoFile::Open(job.output).Verify();
        } catch (const std::exception& e) {
          problem = e.what();
        }
      } else if (!cache.Find(job.key, &problem)) {
        if (problem.empty()) problem = job.output.string() + ": not a verified bake";
      }
      if (problem.empty()) {
        s.state = JobState::kDone;
      } else {
        s.state = JobState::kFailed;
        s.exit_code = 1;
        s.error = problem;
      }
    } else if (ended && exit_code == 0 &&
               (s.outcome == kOutcomeSkipped || s.outcome == kOutcomeRefused)) {
      s.state = JobState::kDone;  // nothing to store: render keeps the group as triangles
    } else if (ended) {
      s.state = JobState::kFailed;
      s.exit_code = exit_code;
      s.error = Text(a.end, "error");
      if (exit_code == 0 && s.error.empty())
        s.error = "ended with outcome '" + s.outcome + "' but " + job.output.string() +
                  " is not in the store";
    } else if (a.attempts > 0) {
      // Started, never ended: running, unless every task is over or its process is gone.
      const bool gone = options.tasks_over || (s.host == host && ProcessGone(a.start));
      s.state = gone ? JobState::kFailed : JobState::kRunning;
      if (gone) {
        s.exit_code = -1;
        s.error =
            "the task ended without finishing its log: killed (SIGKILL, scancel, out of "
            "memory) or its node lost";
      }
    } else if (options.tasks_over) {
      s.state = JobState::kFailed;
      s.exit_code = -1;
      s.error = "never started (its task was cancelled, or did not run)";
    }
    switch (s.state) {
      case JobState::kDone:
        ++status.done;
        break;
      case JobState::kPending:
        ++status.pending;
        break;
      case JobState::kRunning:
        ++status.running;
        break;
      case JobState::kFailed:
        ++status.failed;
        break;
    }
  }
  return status;
}

std::filesystem::path StatusPath(const std::filesystem::path& dir) {
  return dir / "status.json";
}

std::string StatusJson(const FarmStatus& status) {
  json jobs = json::array();
  for (const JobStatus& s : status.jobs) {
    json j = {{"job", s.job}, {"state", JobStateName(s.state)}, {"attempts", s.attempts}};
    if (!s.outcome.empty()) j["outcome"] = s.outcome;
    if (!s.host.empty()) j["host"] = s.host;
    if (s.state == JobState::kFailed) j["exit_code"] = s.exit_code, j["error"] = s.error;
    jobs.push_back(j);
  }
  return json{{"done", status.done},     {"pending", status.pending},   {"running", status.running},
              {"failed", status.failed}, {"verified", status.verified}, {"jobs", jobs}}
             .dump(1) +
         "\n";
}

}  // namespace svolod::farm
