// `svolod farm` end to end on the example city, once per engine: `local` here, `slurm` when
// tests/farm/test_farm_slurm.sh has started a single-node Slurm and exported SLURM_CONF. What a
// farm must survive: a bake that equals the renderer's own, a failed job among good ones, a task
// killed with SIGKILL while it writes, and two plans sharing one store.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "support/cli.h"
#include "support/file_bytes.h"

namespace svolod {
namespace {

using nlohmann::json;
using test_support::CliResult;
using test_support::Quote;
using test_support::TempDir;

bool SlurmRunning() {
  const char* conf = std::getenv("SLURM_CONF");
  return conf && *conf;
}

json ReadJson(const std::filesystem::path& path) {
  std::ifstream in(path);
  return json::parse(in);
}

std::vector<json> ReadLines(const std::filesystem::path& path) {
  std::vector<json> lines;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) lines.push_back(json::parse(line));
  return lines;
}

std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Every .svo of a store, by name, with its bytes.
std::map<std::string, std::string> StoreFiles(const std::filesystem::path& store) {
  std::map<std::string, std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(store))
    if (e.path().extension() == ".svo") files[e.path().filename()] = ReadText(e.path());
  return files;
}

std::vector<std::string> Temporaries(const std::filesystem::path& store) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(store))
    if (e.path().filename().string().find(".tmp.") != std::string::npos)
      names.push_back(e.path().filename());
  return names;
}

class Farm : public testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    if (GetParam() == "slurm" && !SlurmRunning())
      GTEST_SKIP() << "no Slurm (tests/farm/test_farm_slurm.sh starts one)";
    const CliResult city =
        Run("example-city " + Quote(dir_.path() / "city") + " --blocks-x 1 --blocks-z 1");
    ASSERT_EQ(city.exit_code, 0) << city.err;
    scene_ = dir_.path() / "city" / "city.json";
  }

  CliResult Run(const std::string& args) { return test_support::RunCli(SVOLOD_BIN, args, dir_); }

  // The view every test plans and renders for: a small image, so that the groups bake quickly.
  static std::string View() { return " --width 160 --height 90"; }

  std::filesystem::path Plan(const std::string& name, const std::string& extra = "") {
    const std::filesystem::path plan = dir_.path() / name;
    const CliResult r =
        Run("farm plan " + Quote(scene_) + " --out " + Quote(plan) + View() + extra);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return plan;
  }

  // Runs the pending jobs with this test's engine and waits for the fan-in.
  CliResult Submit(const std::filesystem::path& plan, const std::string& engine = "",
                   const std::string& extra = "") {
    const std::string e = engine.empty() ? GetParam() : engine;
    return Run("farm submit " + Quote(plan) + " --engine " + e + " --max-parallel 2" +
               (e == "slurm" ? " --wait --timeout 300" : "") + extra);
  }

  json Status(const std::filesystem::path& plan) {
    const CliResult r = Run("farm status " + Quote(plan) + " --json");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return json::parse(r.out);
  }

  TempDir dir_;
  std::filesystem::path scene_;
};

TEST_P(Farm, BakesTheStoreTheRendererBakesAndFindsWhole) {
  const auto plan = Plan("plan");
  const json manifest = ReadJson(plan / "manifest.json");
  const std::size_t jobs = manifest["jobs"].size();
  ASSERT_GT(jobs, 5u);
  // Three jobs a task and, on Slurm, arrays of at most 2 tasks: a plan larger than MaxArraySize
  // is split.
  const bool slurm = GetParam() == "slurm";
  const CliResult submit = Submit(
      plan, "",
      std::string(" --jobs-per-task 3") + (slurm ? " --max-array-size 2 --partition test" : ""));
  ASSERT_EQ(submit.exit_code, 0) << submit.out << submit.err;
  if (slurm) {
    std::size_t arrays = 0, tasks = 0;
    std::istringstream lines(submit.out);
    for (std::string line; std::getline(lines, line);) {
      std::istringstream words(line);
      std::string a, b, id;
      std::size_t n = 0;
      words >> a >> b >> id >> n;
      if (a != "submitted" || b != "array") continue;
      ++arrays, tasks += n;
      EXPECT_LE(n, 2u) << line;
    }
    EXPECT_GE(arrays, (jobs + 5) / 6) << submit.out;  // 3 jobs a task, 2 tasks an array
    EXPECT_GE(tasks, (jobs + 2) / 3) << submit.out;
  }
  const json status = Status(plan);
  EXPECT_EQ(status["done"], jobs);
  EXPECT_EQ(status["failed"], 0);

  // The renderer's own lazy bake of the same view makes the same files, byte for byte.
  const auto lazy = dir_.path() / "lazy";
  const CliResult lazy_render =
      Run("render " + Quote(scene_) + " -o " + Quote(dir_.path() / "lazy.exr") + View() +
          " --spp 1 --cache " + Quote(lazy));
  ASSERT_EQ(lazy_render.exit_code, 0) << lazy_render.err;
  const auto store = StoreFiles(plan / "store");
  EXPECT_EQ(store.size(), jobs);
  EXPECT_TRUE(store == StoreFiles(lazy)) << "the farm's store differs from the render's bake";
  if (slurm) {
    const auto local = Plan("local_plan");
    ASSERT_EQ(Submit(local, "local").exit_code, 0);
    EXPECT_TRUE(store == StoreFiles(local / "store")) << "slurm and local stores differ";
  }

  // A render with the store as its cache bakes nothing.
  const CliResult render =
      Run("render " + Quote(scene_) + " -o " + Quote(dir_.path() / "farm.exr") + View() +
          " --spp 1 --cache " + Quote(plan / "store") + " --stats-json " +
          Quote(dir_.path() / "stats.json"));
  ASSERT_EQ(render.exit_code, 0) << render.err;
  const json stats = ReadJson(dir_.path() / "stats.json");
  EXPECT_EQ(stats["lod"]["cache"]["misses"], 0);
  EXPECT_EQ(stats["lod"]["cache"]["hits"], jobs);

  // Each job asked for at least the memory it peaked at, and not wildly more.
  for (const json& job : manifest["jobs"]) {
    const auto log = ReadLines(plan / "logs" / (std::to_string(job["job"].get<int>()) + ".jsonl"));
    ASSERT_FALSE(log.empty());
    EXPECT_EQ(log.front()["event"], "start");
    std::set<std::string> stages;
    for (const json& line : log)
      if (line["event"] == "stage") stages.insert(line["stage"]);
    EXPECT_EQ(stages, (std::set<std::string>{"load", "tessellate", "bake", "store"}));
    const json& end = log.back();
    ASSERT_EQ(end["event"], "end");
    EXPECT_EQ(end["exit_code"], 0);
    EXPECT_EQ(end["outcome"], "baked");
    const auto peak = end["peak_rss_bytes"].get<double>();
    const auto predicted = job["predicted_peak_bytes"].get<double>();
    EXPECT_GE(predicted, peak) << job["group"];
    EXPECT_LE(predicted, 4 * peak) << job["group"];
  }

  // Idempotent: a job whose output is in the store ends at once and leaves it alone.
  const auto output = std::filesystem::path(manifest["jobs"][0]["output"].get<std::string>());
  const auto mtime = std::filesystem::last_write_time(output);
  const CliResult again = Run("farm run " + Quote(plan) + " --job 0");
  EXPECT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.out.find("already_done"), std::string::npos) << again.out;
  EXPECT_EQ(std::filesystem::last_write_time(output), mtime);
}

TEST_P(Farm, AFailedJobIsReportedAndOnlyItRunsAgain) {
  const auto plan = Plan("plan");
  const json manifest = ReadJson(plan / "manifest.json");
  // The mesh file the fewest jobs read: those jobs fail without it, the others do not.
  std::map<std::string, std::set<int>> readers;
  for (const json& job : manifest["jobs"])
    for (const json& input : job["inputs"])
      if (std::filesystem::path(input.get<std::string>()).extension() == ".obj")
        readers[input].insert(job["job"].get<int>());
  ASSERT_FALSE(readers.empty());
  auto fewest = readers.begin();
  for (auto it = readers.begin(); it != readers.end(); ++it)
    if (it->second.size() < fewest->second.size()) fewest = it;
  const std::filesystem::path mesh = fewest->first;
  const std::set<int> failing = fewest->second;
  ASSERT_LT(failing.size(), manifest["jobs"].size());
  std::filesystem::rename(mesh, mesh.string() + ".away");

  const CliResult submit = Submit(plan);
  EXPECT_NE(submit.exit_code, 0) << submit.out;
  json status = Status(plan);
  EXPECT_EQ(status["failed"], failing.size());
  EXPECT_EQ(status["done"], manifest["jobs"].size() - failing.size());
  for (const json& s : status["jobs"]) {
    const int job = s["job"];
    if (failing.count(job)) {
      EXPECT_EQ(s["state"], "failed");
      EXPECT_EQ(s["exit_code"], 2);
      EXPECT_NE(s["error"].get<std::string>().find(mesh.filename().string()), std::string::npos)
          << s["error"];
      EXPECT_FALSE(std::filesystem::exists(manifest["jobs"][job]["output"].get<std::string>()));
    } else {
      EXPECT_EQ(s["state"], "done");  // kept
    }
  }
  // The human-readable status names each failure with its error line.
  const CliResult text = Run("farm status " + Quote(plan));
  EXPECT_NE(text.out.find("no such file"), std::string::npos) << text.out;

  std::filesystem::rename(mesh.string() + ".away", mesh);
  const CliResult resubmit = Submit(plan);
  EXPECT_EQ(resubmit.exit_code, 0) << resubmit.out << resubmit.err;
  EXPECT_NE(resubmit.out.find(std::to_string(failing.size()) + " of "), std::string::npos)
      << resubmit.out;
  status = Status(plan);
  EXPECT_EQ(status["done"], manifest["jobs"].size());
  for (const json& s : status["jobs"])
    EXPECT_EQ(s["attempts"], failing.count(s["job"].get<int>()) ? 2 : 1) << s;
}

TEST_P(Farm, AKilledTaskLeavesNoBrokenFileAndTheResubmitCompletesIt) {
  const auto plan = Plan("plan");
  const json manifest = ReadJson(plan / "manifest.json");
  const std::size_t jobs = manifest["jobs"].size();
  // Every job holds its finished output in a temporary file for a minute before the rename; the
  // first one to get there is killed with SIGKILL.
  const std::string hold = "SVOLOD_FARM_HOLD_BEFORE_COMMIT_S=60 ";
  const auto out = dir_.path() / "submit.out";
  const bool slurm = GetParam() == "slurm";
  if (slurm) {
    ASSERT_EQ(
        std::system((hold + Quote(SVOLOD_BIN) + " farm submit " + Quote(plan) +
                     " --engine slurm --max-parallel 1 --jobs-per-task 1 > " + Quote(out) + " 2>&1")
                        .c_str()),
        0)
        << ReadText(out);
  } else {
    // Its own session and process group, so that the submit and its children die together.
    ASSERT_EQ(std::system((hold + "setsid " + Quote(SVOLOD_BIN) + " farm submit " + Quote(plan) +
                           " --engine local --max-parallel 1 --jobs-per-task 1 > " + Quote(out) +
                           " 2>&1 < /dev/null & echo $! > " + Quote(dir_.path() / "pid"))
                              .c_str()),
              0);
  }
  // A job that has logged "hold" holds its finished output in its temporary file.
  const auto wait_for_hold = [&](int other_than) {
    for (int tries = 0; tries < 600; ++tries) {
      for (std::size_t j = 0; j < jobs; ++j) {
        const auto log = plan / "logs" / (std::to_string(j) + ".jsonl");
        if (static_cast<int>(j) != other_than && std::filesystem::exists(log) &&
            ReadText(log).find("\"hold\"") != std::string::npos)
          return static_cast<int>(j);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return -1;
  };
  const int held = wait_for_hold(-1);
  ASSERT_GE(held, 0) << "no job reached its commit; submit said: " << ReadText(out);
  const auto pid_of = [&](int job) {
    return ReadLines(plan / "logs" / (std::to_string(job) + ".jsonl")).front()["pid"].get<int>();
  };
  const std::string held_output = manifest["jobs"][held]["output"];
  if (slurm) {
    // SIGKILL to the task's process: nothing of it runs any more, its temporary stays.
    ASSERT_EQ(kill(pid_of(held), SIGKILL), 0);
    // The array goes on with the next task, which reaches its own commit: then scancel the
    // arrays (Slurm's SIGTERM, then SIGKILL) and leave the fan-in, which afterany must still run.
    const int second = wait_for_hold(held);
    ASSERT_GE(second, 0) << "the array did not go on after a task was killed";
    std::istringstream lines(ReadText(out));
    std::string line, fan_in;
    while (std::getline(lines, line)) {
      std::istringstream words(line);
      std::string a, b, id;
      words >> a >> b >> id;
      if (a == "submitted" && b == "array") {
        ASSERT_EQ(std::system(("scancel " + id.substr(0, id.find(':'))).c_str()), 0);
      }
      if (a == "submitted" && b == "fan-in") fan_in = id;
    }
    ASSERT_FALSE(fan_in.empty()) << ReadText(out);
    for (int tries = 0; tries < 600 && !std::filesystem::exists(plan / "status.json"); ++tries)
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    ASSERT_TRUE(std::filesystem::exists(plan / "status.json")) << "the fan-in never ran";
    const json fan = ReadJson(plan / "status.json");
    EXPECT_EQ(fan["done"], 0);
    EXPECT_EQ(fan["failed"], jobs);  // killed, cancelled, or never started
    EXPECT_EQ(fan["jobs"][second]["exit_code"], -1);
    EXPECT_FALSE(std::filesystem::exists(manifest["jobs"][second]["output"].get<std::string>()));
    // The second writer removed the first one's temporary (a dead process's, on this host), and
    // SIGTERM's handler its own.
    EXPECT_LE(Temporaries(plan / "store").size(), 1u);
  } else {
    const int pid = std::stoi(ReadText(dir_.path() / "pid"));
    ASSERT_EQ(kill(-pid, SIGKILL), 0);
    for (int tries = 0; tries < 100 && kill(pid, 0) == 0; ++tries)
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    EXPECT_EQ(Temporaries(plan / "store").size(), 1u);  // the killed writer's, whole
  }

  // No file for the killed job in the store, whole or broken.
  EXPECT_FALSE(std::filesystem::exists(held_output));
  EXPECT_TRUE(StoreFiles(plan / "store").empty());
  const json killed = Status(plan);
  EXPECT_EQ(killed["done"], 0);
  EXPECT_EQ(killed["running"], 0);
  EXPECT_EQ(killed["jobs"][held]["state"], "failed");
  EXPECT_EQ(killed["jobs"][held]["exit_code"], -1);

  const CliResult resubmit = Submit(plan);
  EXPECT_EQ(resubmit.exit_code, 0) << resubmit.out << resubmit.err;
  EXPECT_EQ(Status(plan)["done"], jobs);
  EXPECT_EQ(StoreFiles(plan / "store").size(), jobs);
  EXPECT_TRUE(Temporaries(plan / "store").empty()) << "the killed writer's temporary is left";
  const CliResult verify = Run("farm verify " + Quote(plan));
  EXPECT_EQ(verify.exit_code, 0) << verify.out;
}

TEST_P(Farm, TwoPlansOfOneSceneShareEveryJob) {
  const auto first = Plan("first");
  const auto second = Plan("second", " --store " + Quote(first / "store"));
  const json a = ReadJson(first / "manifest.json"), b = ReadJson(second / "manifest.json");
  ASSERT_EQ(a["jobs"].size(), b["jobs"].size());
  for (std::size_t j = 0; j < a["jobs"].size(); ++j)
    EXPECT_EQ(a["jobs"][j]["key"], b["jobs"][j]["key"]);
  ASSERT_EQ(Submit(first).exit_code, 0);
  const auto before = StoreFiles(first / "store");
  std::map<std::string, std::filesystem::file_time_type> mtimes;
  for (const auto& [name, bytes] : before)
    mtimes[name] = std::filesystem::last_write_time(first / "store" / name);

  const CliResult submit = Submit(second);
  EXPECT_EQ(submit.exit_code, 0) << submit.out << submit.err;
  EXPECT_NE(submit.out.find("0 of " + std::to_string(b["jobs"].size()) + " jobs to run"),
            std::string::npos)
      << submit.out;
  EXPECT_EQ(Status(second)["done"], b["jobs"].size());
  EXPECT_TRUE(StoreFiles(first / "store") == before);
  for (const auto& [name, t] : mtimes)
    EXPECT_EQ(std::filesystem::last_write_time(first / "store" / name), t) << name;
  // Planned again once the store is full, every job is marked done.
  const auto third = Plan("third", " --store " + Quote(first / "store"));
  for (const json& job : ReadJson(third / "manifest.json")["jobs"])
    EXPECT_TRUE(job["done_at_plan"]);
}

INSTANTIATE_TEST_SUITE_P(Engines, Farm, testing::Values("local", "slurm"),
                         [](const testing::TestParamInfo<std::string>& engine) {
                           return engine.param;
                         });

TEST(FarmInput, BadPlansAndJobsFailWithTheFileAndTheProblem) {
  const TempDir dir;
  const auto run = [&](const std::string& args) {
    return test_support::RunCli(SVOLOD_BIN, args, dir);
  };
  CliResult r = run("farm status " + Quote(dir.path() / "missing"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("manifest.json"), std::string::npos) << r.err;
  std::filesystem::create_directories(dir.path() / "bad");
  std::ofstream(dir.path() / "bad" / "manifest.json") << "{\"svolod_farm\": 1, \"scene\": 3}";
  r = run("farm submit " + Quote(dir.path() / "bad"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("manifest.json: scene: must be a string"), std::string::npos) << r.err;
  r = run("farm run " + Quote(dir.path() / "bad") + " --job 0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("manifest.json"), std::string::npos) << r.err;
  // The failed run still logged its attempt, start and end.
  const auto log = ReadLines(dir.path() / "bad" / "logs" / "0.jsonl");
  ASSERT_EQ(log.size(), 2u);
  EXPECT_EQ(log[1]["exit_code"], 2);
  r = run("farm plan " + Quote(dir.path() / "nope.json") + " --out " + Quote(dir.path() / "p"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("nope.json"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "p" / "manifest.json"));
}

}  // namespace
}  // namespace svolod
