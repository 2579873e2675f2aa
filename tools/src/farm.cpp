// svolod farm plan|run|submit|status|verify: scene bakes on a farm. `plan` runs the LOD selection
// of a render (the same options, the same code: scene_view.h) and writes one job per group into
// DIR/manifest.json; `run` bakes one job into the content-addressed store that `svolod render
// --cache STORE` reads; `submit` runs the pending jobs on this machine or as Slurm job arrays
// with a fan-in; `status` reports the jobs from the store and their logs; `verify` is the fan-in.
// Any farm manager that can run `svolod farm run DIR --job I` per job can drive the same plan.
#include <cstdio>
#include <memory>
#include <string>
#include <thread>

#include "commands.h"
#include "exit_codes.h"
#include "scene_view.h"
#include "svolod/baker/memory_budget.h"
#include "svolod/farm/engine.h"
#include "svolod/farm/job.h"
#include "svolod/farm/manifest.h"
#include "svolod/farm/status.h"
#include "svolod/format/atomic_file.h"

namespace svolod::tools {

namespace {

std::filesystem::path SelfExecutable() {
  std::error_code error;
  std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  return error ? std::filesystem::path("svolod") : self;
}

void PrintFailures(const farm::FarmStatus& status, const farm::FarmManifest& manifest) {
  for (const farm::JobStatus& s : status.jobs)
    if (s.state == farm::JobState::kFailed)
      std::printf("  job %zu (%s) failed, exit %d: %s\n", s.job, manifest.jobs[s.job].group.c_str(),
                  s.exit_code, s.error.c_str());
}

void PrintCounts(const std::filesystem::path& dir, const farm::FarmStatus& status) {
  std::printf("%s: %zu jobs: %zu done, %zu pending, %zu running, %zu failed\n",
              dir.string().c_str(), status.jobs.size(), status.done, status.pending, status.running,
              status.failed);
}

// The fan-in: every task is over. Verifies every output in full, writes DIR/status.json, and
// fails when any job did.
int VerifyPlan(const std::filesystem::path& dir, const farm::FarmManifest& manifest) {
  const farm::FarmStatus status =
      farm::ReadFarmStatus(dir, manifest, {.tasks_over = true, .verify = true});
  format::WriteFileAtomically(farm::StatusPath(dir), farm::StatusJson(status));
  PrintCounts(dir, status);
  PrintFailures(status, manifest);
  return status.failed > 0 || status.done != status.jobs.size() ? kExitFailure : kExitOk;
}

}  // namespace

Command RegisterFarm(CLI::App& app) {
  struct Options {
    std::string scene, dir, store, engine = "local", partition;
    SceneViewOptions view;
    std::vector<std::size_t> jobs;
    std::size_t max_parallel = 0, max_array_size = 0;
    std::string jobs_per_task = "auto";
    bool json = false, wait = false;
    double timeout_s = 3600;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("farm", "Bake a scene's LOD groups as farm jobs");
  sub->require_subcommand(1);

  CLI::App* plan = sub->add_subcommand(
      "plan", "Select the LOD groups a render of this view needs; one bake job per group");
  plan->add_option("scene", o->scene, "a scene (.json, .gltf, .glb)")->required();
  plan->add_option("--out", o->dir, "the plan's directory (manifest.json, logs/)")->required();
  plan->add_option("--store", o->store, "the bake store the jobs fill (default DIR/store)");
  AddSceneViewOptions(*plan, o->view);

  CLI::App* run = sub->add_subcommand("run", "Run one job of a plan (what a farm task runs)");
  run->add_option("dir", o->dir, "the plan's directory")->required();
  run->add_option("--job", o->jobs, "the job's index in the manifest; I,J,... runs several in turn")
      ->required()
      ->delimiter(',');

  CLI::App* submit = sub->add_subcommand("submit", "Run a plan's pending jobs");
  submit->add_option("dir", o->dir, "the plan's directory")->required();
  submit->add_option("--engine", o->engine, "slurm (job arrays and a fan-in) or local (default)")
      ->check(CLI::IsMember({"slurm", "local"}));
  submit->add_option("--partition", o->partition, "Slurm partition (default: the cluster's)");
  submit->add_option("--max-parallel", o->max_parallel,
                     "tasks at once: local's pool (default: the cores) or each Slurm array's %N "
                     "throttle (default: none)");
  submit->add_option("--max-array-size", o->max_array_size,
                     "jobs per Slurm array (default: the cluster's MaxArraySize)");
  submit
      ->add_option("--jobs-per-task", o->jobs_per_task,
                   "jobs one task runs in turn, or auto (default): as many as make about 2 s "
                   "of predicted bake, sparing small groups a process start each")
      ->check(CLI::IsMember({"auto"}) | CLI::PositiveNumber);
  submit->add_flag("--wait", o->wait, "slurm: wait for the fan-in and report as local does");
  submit->add_option("--timeout", o->timeout_s, "with --wait, at most this many seconds");

  CLI::App* status = sub->add_subcommand("status", "Done, pending, running and failed jobs");
  status->add_option("dir", o->dir, "the plan's directory")->required();
  status->add_flag("--json", o->json, "print the status as JSON");

  CLI::App* verify = sub->add_subcommand(
      "verify", "The fan-in: verify every output, write DIR/status.json, fail if any job did");
  verify->add_option("dir", o->dir, "the plan's directory")->required();

  return {
      sub, [o, plan, run, submit, status, verify]() -> int {
        const std::filesystem::path dir = o->dir;
        if (plan->parsed()) {
          if (const std::string problem = SceneViewProblem(o->view); !problem.empty()) {
            PrintError(problem.c_str());
            return kExitBadInput;
          }
          if (!scene::IsSceneFile(o->scene)) {
            PrintError((o->scene + ": not a scene file (.json, .gltf, .glb)").c_str());
            return kExitBadInput;
          }
          scene::Scene s = scene::LoadScene(o->scene);
          const SceneView view = ResolveSceneView(o->view, s, o->scene);
          for (const std::string& w : s.warnings)
            std::fprintf(stderr, "svolod: warning: %s\n", w.c_str());
          const farm::FarmManifest m = farm::PlanFarm(
              s, view.prepare, o->store.empty() ? dir / "store" : std::filesystem::path(o->store));
          farm::WriteManifest(dir, m);
          std::size_t done = 0;
          std::uint64_t largest = 0;
          for (const farm::FarmJob& j : m.jobs) {
            done += j.done_at_plan;
            largest = std::max(largest, j.predicted_peak_bytes);
          }
          std::printf(
              "planned %zu jobs into %s (%zu already in the store %s, %zu to bake); the "
              "largest asks for %s\n",
              m.jobs.size(), farm::ManifestPath(dir).string().c_str(), done,
              m.store.string().c_str(), m.jobs.size() - done, baker::FormatBytes(largest).c_str());
          return kExitOk;
        }
        if (run->parsed()) {
          // Every job runs, whatever the one before did; the task fails with the worst.
          int exit_code = kExitOk;
          for (const std::size_t job : o->jobs) {
            const farm::JobResult r = farm::RunFarmJob(dir, job);
            if (r.exit_code != 0) {
              PrintError(("job " + std::to_string(job) + ": " + r.message).c_str());
            } else {
              std::printf("job %zu: %s%s%s\n", job, r.outcome.c_str(),
                          r.message.empty() ? "" : ": ", r.message.c_str());
            }
            exit_code = std::max(exit_code, r.exit_code);
          }
          return exit_code;
        }
        const farm::FarmManifest manifest = farm::ReadManifest(dir);
        if (submit->parsed()) {
          const std::vector<std::size_t> pending = farm::PendingJobs(dir, manifest);
          std::printf("%zu of %zu jobs to run\n", pending.size(), manifest.jobs.size());
          const std::size_t jobs_per_task =
              o->jobs_per_task == "auto" ? 0 : std::stoul(o->jobs_per_task);  // checked by CLI11
          if (o->engine == "local") {
            farm::RunLocal(dir, manifest, pending,
                           {.executable = SelfExecutable(),
                            .max_parallel = o->max_parallel > 0
                                                ? o->max_parallel
                                                : std::max(1u, std::thread::hardware_concurrency()),
                            .jobs_per_task = jobs_per_task});
            return VerifyPlan(dir, manifest);
          }
          const farm::SlurmSubmission s = farm::SubmitSlurm(dir, manifest, pending,
                                                            {.executable = SelfExecutable(),
                                                             .partition = o->partition,
                                                             .max_parallel = o->max_parallel,
                                                             .max_array_size = o->max_array_size,
                                                             .jobs_per_task = jobs_per_task});
          for (const auto& a : s.arrays)
            std::printf("submitted array %s: %zu tasks, --mem=%lluM\n", a.job_id.c_str(),
                        a.tasks.size(), static_cast<unsigned long long>(a.mem_mib));
          std::printf("submitted fan-in %s (farm verify, afterany)\n", s.fan_in_job_id.c_str());
          if (!o->wait) return kExitOk;
          const std::string state = farm::WaitForSlurmJob(s.fan_in_job_id, o->timeout_s);
          const farm::FarmStatus st =
              farm::ReadFarmStatus(dir, manifest, {.tasks_over = true, .verify = false});
          PrintCounts(dir, st);
          PrintFailures(st, manifest);
          std::printf("fan-in %s: %s\n", s.fan_in_job_id.c_str(), state.c_str());
          return state == "COMPLETED" && st.failed == 0 ? kExitOk : kExitFailure;
        }
        if (status->parsed()) {
          const farm::FarmStatus st = farm::ReadFarmStatus(dir, manifest, {});
          if (o->json) {
            std::printf("%s", farm::StatusJson(st).c_str());
          } else {
            PrintCounts(dir, st);
            PrintFailures(st, manifest);
          }
          return kExitOk;
        }
        if (verify->parsed()) return VerifyPlan(dir, manifest);
        return kExitFailure;
      }};
}

}  // namespace svolod::tools
