#include "svolod/farm/engine.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "farm_internal.h"
#include "svolod/farm/job.h"
#include "svolod/farm/status.h"
#include "svolod/format/atomic_file.h"
#include "svolod/format/error.h"

extern char** environ;

namespace svolod::farm {

namespace {

using nlohmann::json;

std::vector<char*> Argv(std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  return argv;
}

// Runs a program (looked up in PATH) with its stdout and stderr captured; returns the exit
// status, or -1 when it could not be started.
int RunCapture(std::vector<std::string> args, std::string& output) {
  int pipe_fds[2];
  if (pipe2(pipe_fds, O_CLOEXEC) != 0) return -1;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], 1);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], 2);
  std::vector<char*> argv = Argv(args);
  pid_t pid = -1;
  const int spawned = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(pipe_fds[1]);
  if (spawned != 0) {
    close(pipe_fds[0]);
    return -1;
  }
  char buffer[4096];
  ssize_t n;
  while ((n = read(pipe_fds[0], buffer, sizeof buffer)) > 0 || (n < 0 && errno == EINTR))
    if (n > 0) output.append(buffer, static_cast<std::size_t>(n));
  close(pipe_fds[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string Trim(std::string s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  return s;
}

// A path in single quotes for sh.
std::string Quote(const std::string& s) {
  std::string q = "'";
  for (const char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::size_t SlurmMaxArraySize() {
  std::string out;
  if (RunCapture({"scontrol", "show", "config"}, out) == 0) {
    std::istringstream lines(out);
    std::string line;
    while (std::getline(lines, line))
      if (line.rfind("MaxArraySize", 0) == 0) {
        const std::size_t eq = line.find('=');
        if (eq != std::string::npos) {
          try {
            return std::max<std::size_t>(std::stoull(line.substr(eq + 1)), 1);
          } catch (const std::exception&) {
          }
        }
      }
  }
  return 1001;  // Slurm's default
}

// --mem classes: powers of two from 256 MiB, so that a plan of thousands of groups makes a few
// arrays, each task asking for at most twice its prediction.
std::uint64_t MemClassMib(std::uint64_t predicted_bytes) {
  const double mib = std::ceil(static_cast<double>(predicted_bytes) / (1 << 20));
  std::uint64_t m = 256;
  while (static_cast<double>(m) < mib) m *= 2;
  return m;
}

std::string Sbatch(const SlurmOptions& options, std::vector<std::string> args) {
  args.insert(args.begin(), {options.sbatch, "--parsable"});
  if (!options.partition.empty()) args.insert(args.begin() + 2, "--partition=" + options.partition);
  std::string out;
  const int rc = RunCapture(args, out);
  if (rc < 0)
    throw format::IoError(options.sbatch + ": cannot be run (is Slurm installed, and on PATH?)");
  const std::string id = Trim(out.substr(0, out.find(';')));  // "ID" or "ID;cluster"
  if (rc != 0 || id.empty() || id.find_first_not_of("0123456789") != std::string::npos) {
    std::string command;
    for (const std::string& a : args) command += (command.empty() ? "" : " ") + a;
    throw format::IoError("sbatch failed (exit " + std::to_string(rc) + "): " + command + ": " +
                          Trim(out));
  }
  return id;
}

std::string JobList(const std::vector<std::size_t>& task) {
  std::string list;
  for (std::size_t j : task) list += (list.empty() ? "" : ",") + std::to_string(j);
  return list;
}

void AppendLine(const std::filesystem::path& path, const std::string& line) {
  LineAppender file(path);
  if (!file.ok()) throw format::IoError(path.string() + ": cannot append");
  if (!file.Append(line)) throw format::IoError(path.string() + ": write failed");
}

}  // namespace

std::vector<std::size_t> PendingJobs(const std::filesystem::path& dir,
                                     const FarmManifest& manifest) {
  const FarmStatus status = ReadFarmStatus(dir, manifest, {});
  std::vector<std::size_t> jobs;
  for (const JobStatus& s : status.jobs)
    if (s.state == JobState::kPending || s.state == JobState::kFailed) jobs.push_back(s.job);
  return jobs;
}

std::vector<std::vector<std::size_t>> PackTasks(const FarmManifest& manifest,
                                                const std::vector<std::size_t>& jobs,
                                                std::size_t jobs_per_task) {
  std::vector<std::vector<std::size_t>> tasks;
  double seconds = 0;
  for (const std::size_t j : jobs) {
    const bool full =
        tasks.empty() ||
        (jobs_per_task > 0 ? tasks.back().size() >= jobs_per_task
                           : seconds >= kTaskSeconds || tasks.back().size() >= kMaxJobsPerTask);
    if (full) tasks.emplace_back(), seconds = 0;
    tasks.back().push_back(j);
    seconds += manifest.jobs.at(j).predicted_seconds;
  }
  return tasks;
}

std::size_t RunLocal(const std::filesystem::path& dir, const FarmManifest& manifest,
                     const std::vector<std::size_t>& jobs, const LocalOptions& options) {
  const std::size_t parallel = std::max<std::size_t>(options.max_parallel, 1);
  const std::vector<std::vector<std::size_t>> tasks =
      PackTasks(manifest, jobs, options.jobs_per_task);
  std::size_t next = 0, running = 0, failed = 0;
  std::set<pid_t> children;
  const auto spawn = [&](const std::vector<std::size_t>& task) {
    std::vector<std::string> args = {
        options.executable.string(), "farm", "run", dir.string(), "--job", JobList(task)};
    std::vector<char*> argv = Argv(args);
    const std::string out = (dir / "logs" / ("task-" + std::to_string(task[0]) + ".out")).string();
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0666);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    pid_t pid = -1;
    const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0)
      throw format::IoError(options.executable.string() + ": cannot start a job (" +
                            std::strerror(rc) + ")");
    children.insert(pid);
    ++running;
  };
  while (next < tasks.size() || running > 0) {
    while (running < parallel && next < tasks.size()) spawn(tasks[next++]);
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      break;
    }
    if (children.erase(pid) == 0) continue;
    --running;
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) ++failed;
  }
  return failed;
}

SlurmSubmission SubmitSlurm(const std::filesystem::path& dir, const FarmManifest& manifest,
                            const std::vector<std::size_t>& jobs, const SlurmOptions& options) {
  const std::filesystem::path abs_dir = std::filesystem::absolute(dir).lexically_normal();
  const std::filesystem::path slurm_dir = abs_dir / "slurm";
  std::error_code error;
  std::filesystem::create_directories(slurm_dir, error);
  if (error)
    throw format::IoError(slurm_dir.string() + ": cannot create (" + error.message() + ")");
  const std::size_t max_array =
      options.max_array_size > 0 ? options.max_array_size : SlurmMaxArraySize();
  const std::string exe = Quote(options.executable.string());
  const std::string dir_q = Quote(abs_dir.string());
  const std::string stamp = std::to_string(std::time(nullptr)) + "_" + std::to_string(getpid());

  std::map<std::uint64_t, std::vector<std::size_t>> by_mem;
  for (std::size_t j : jobs)
    by_mem[MemClassMib(manifest.jobs.at(j).predicted_peak_bytes)].push_back(j);
  SlurmSubmission submission;
  for (const auto& [mem, members] : by_mem) {
    const std::vector<std::vector<std::size_t>> tasks =
        PackTasks(manifest, members, options.jobs_per_task);
    for (std::size_t from = 0; from < tasks.size(); from += max_array) {
      SlurmSubmission::Array& a = submission.arrays.emplace_back();
      a.mem_mib = mem;
      a.tasks.assign(
          tasks.begin() + static_cast<std::ptrdiff_t>(from),
          tasks.begin() + static_cast<std::ptrdiff_t>(std::min(from + max_array, tasks.size())));
      const std::string name =
          "array_" + stamp + "_" + std::to_string(submission.arrays.size() - 1);
      std::string list;
      for (const auto& task : a.tasks) list += JobList(task) + "\n";
      format::WriteFileAtomically(slurm_dir / (name + ".jobs"), list);
      // Task i runs the jobs on line i + 1 of the list: array indices stay below MaxArraySize
      // however large the plan.
      const std::string script =
          "#!/bin/sh\n"
          "job=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" " +
          Quote((slurm_dir / (name + ".jobs")).string()) + ")\n" + "exec " + exe + " farm run " +
          dir_q + " --job \"$job\"\n";
      const std::filesystem::path script_path = slurm_dir / (name + ".sh");
      format::WriteFileAtomically(script_path, script);
      std::string range = "0-" + std::to_string(a.tasks.size() - 1);
      if (options.max_parallel > 0) range += "%" + std::to_string(options.max_parallel);
      a.job_id = Sbatch(
          options, {"--job-name=svolod-bake", "--array=" + range, "--mem=" + std::to_string(mem),
                    "--output=" + (abs_dir / "logs" / "slurm-%A_%a.out").string(),
                    "--chdir=" + abs_dir.string(), script_path.string()});
    }
  }
  // The fan-in: afterany, so that it runs (and reports them) when tasks fail.
  const std::filesystem::path fan_in = slurm_dir / ("fan_in_" + stamp + ".sh");
  format::WriteFileAtomically(fan_in, "#!/bin/sh\nexec " + exe + " farm verify " + dir_q + "\n");
  std::vector<std::string> args = {
      "--job-name=svolod-verify", "--mem=512",
      "--output=" + (abs_dir / "logs" / "slurm-verify-%j.out").string(),
      "--chdir=" + abs_dir.string()};
  if (!submission.arrays.empty()) {
    std::string dependency = "--dependency=afterany";
    for (const auto& a : submission.arrays) dependency += ":" + a.job_id;
    args.push_back(dependency);
  }
  args.push_back(fan_in.string());
  submission.fan_in_job_id = Sbatch(options, args);

  json arrays = json::array();
  for (const auto& a : submission.arrays)
    arrays.push_back({{"job_id", a.job_id}, {"tasks", a.tasks}, {"mem_mib", a.mem_mib}});
  AppendLine(abs_dir / "submissions.jsonl", json{{"time", UtcNow()},
                                                 {"engine", "slurm"},
                                                 {"arrays", arrays},
                                                 {"fan_in_job_id", submission.fan_in_job_id}}
                                                .dump());
  return submission;
}

std::string WaitForSlurmJob(const std::string& job_id, double timeout_s) {
  const auto start = std::chrono::steady_clock::now();
  std::string state = "UNKNOWN";
  for (;;) {
    std::string out;
    if (RunCapture({"scontrol", "show", "job", job_id, "-o"}, out) != 0) return "UNKNOWN";
    // One line per task of an array: done when none is pending, configuring or running.
    bool active = false;
    std::istringstream lines(out);
    std::string line;
    bool any = false;
    while (std::getline(lines, line)) {
      const std::size_t at = line.find("JobState=");
      if (at == std::string::npos) continue;
      any = true;
      state = line.substr(at + 9, line.find(' ', at) - at - 9);
      if (state == "PENDING" || state == "RUNNING" || state == "CONFIGURING" ||
          state == "COMPLETING" || state == "SUSPENDED" || state == "REQUEUED")
        active = true;
    }
    if (!any) return "UNKNOWN";
    if (!active) return state;
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() > timeout_s)
      return state;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
}

}  // namespace svolod::farm
