// svolod bench [--quick] --out DIR [ASSET ...]: the evaluation. Each asset (the built-in set,
// ../shared/data's when it is there, or the meshes named) is framed at on-screen sizes of 32-256
// px and rendered by every method (the full mesh, svolod's LOD, SVOs of each distribution at the
// vres Eq. 1-2 give, and the meshoptimizer low-poly of the LOD's memory), each against the full
// mesh. Writes DIR/results.csv, gnuplot charts and DIR/report.md (bench_report.h). Every step is
// a run of this executable, as a user would run it, so each figure is the one the command prints.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <deque>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "bench_assets.h"
#include "bench_report.h"
#include "commands.h"
#include "exit_codes.h"
#include "image_io.h"
#include "progress.h"
#include "svolod/baker/import.h"
#include "svolod/baker/sample.h"
#include "svolod/format/error.h"
#include "svolod/runtime/image_error.h"

extern char** environ;

namespace svolod::tools {
namespace {

using nlohmann::json;

// The lighting every method is rendered under: a sky and a sun. Background pixels are exactly the
// sky's colour, which tells the asset's own pixels apart.
constexpr float kSky[3] = {0.55f, 0.65f, 0.8f};
constexpr const char* kSkyOption = "0.55,0.65,0.8";
constexpr const char* kSunOption = "0.4,0.8,0.5,2.5,2.4,2.2";

struct BenchPlan {
  std::vector<int> sizes;
  int spp = 0;
  std::vector<double> lowpoly_ratios;
  bool all_distributions = false;
  std::vector<std::string> lod_options;  // --hybrid, --lowpoly-error: the lod rows' and city's
};

// Runs `svolod ARGS` with its stderr appended to `log` and its stdout to `out` (or `log` too);
// returns its exit code.
int RunSelf(const std::vector<std::string>& args, const std::filesystem::path& log,
            const std::filesystem::path& out = {}) {
  std::vector<std::string> all = {"svolod"};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, log.c_str(),
                                   O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (out.empty())
    posix_spawn_file_actions_adddup2(&actions, STDERR_FILENO, STDOUT_FILENO);
  else
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, out.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, "/proc/self/exe", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) return -1;
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// A command's JSON output; an empty object when it is missing or not JSON, so that every lookup
// below (value(), contains()) finds nothing rather than failing.
json ReadJson(const std::filesystem::path& path) {
  std::ifstream in(path);
  json j = json::parse(in, nullptr, /*allow_exceptions=*/false);
  return j.is_object() ? j : json::object();
}

// The object at `key` of `j`, or an empty one.
const json& Member(const json& j, const char* key) {
  static const json empty = json::object();
  const auto it = j.find(key);
  return it != j.end() && it->is_object() ? *it : empty;
}

// Removes a run's outputs before it runs, so that a failed run never leaves an earlier bench's
// files to be read as its own.
void RemoveOutputs(const std::filesystem::path& dir, const std::string& name) {
  std::error_code error;
  for (const char* extension : {".exr", ".png", ".json", ".svo", ".obj", ".mtl", ".bake.json"})
    std::filesystem::remove(dir / (name + extension), error);
}

// A render's arguments with its outputs renamed to `name` (-o and --stats-json in the same
// folder) and another --seed.
std::vector<std::string> WithOutputsAndSeed(std::vector<std::string> args, const std::string& name,
                                            int seed) {
  for (std::size_t i = 0; i + 1 < args.size(); ++i) {
    const std::filesystem::path value = args[i + 1];
    if (args[i] == "-o")
      args[i + 1] = (value.parent_path() / (name + ".exr")).string();
    else if (args[i] == "--stats-json")
      args[i + 1] = (value.parent_path() / (name + ".json")).string();
    else if (args[i] == "--seed")
      args[i + 1] = std::to_string(seed);
  }
  return args;
}

// The camera that frames the asset's bounding sphere at `size` px in a (2 size)^2 image.
std::string FramingCamera(const Box3f& b) {
  double c[3], r2 = 0;
  for (int a = 0; a < 3; ++a) {
    c[a] = 0.5 * (b.min[a] + b.max[a]);
    r2 += 0.25 * (b.max[a] - b.min[a]) * (b.max[a] - b.min[a]);
  }
  const double r = std::sqrt(r2), fov = 30;
  // Visible height at distance d is 2 d tan(fov/2); the sphere's diameter 2r is half of it.
  const double d = 2 * r / std::tan(fov * 0.5 * 3.14159265358979 / 180);
  const double dir[3] = {0.42, 0.5, 0.757};  // unit: from above and to the side
  char text[256];
  std::snprintf(text, sizeof text, "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,0,1,0,%g", c[0] + d * dir[0],
                c[1] + d * dir[1], c[2] + d * dir[2], c[0], c[1], c[2], fov);
  return text;
}

// Pixels that are not the sky in either image: the asset's own, and whatever a method adds
// around it (a bloated silhouette counts against it).
std::vector<std::uint8_t> ObjectMask(const runtime::Image& a, const runtime::Image& b) {
  std::vector<std::uint8_t> mask(a.rgb.size() / 3, 0);
  for (std::size_t p = 0; p < mask.size(); ++p)
    for (int c = 0; c < 3; ++c) {
      const std::size_t i = 3 * p + static_cast<std::size_t>(c);
      if (std::abs(a.rgb[i] - kSky[c]) > 1e-5f || std::abs(b.rgb[i] - kSky[c]) > 1e-5f) mask[p] = 1;
    }
  return mask;
}

class AssetBench {
 public:
  AssetBench(const BenchAsset& asset, const std::filesystem::path& out, const BenchPlan& plan,
             std::deque<BenchRow>& rows, ProgressBar& bar, double* progress, double step)
      : asset_(asset),
        out_(out),
        plan_(plan),
        rows_(rows),
        bar_(bar),
        progress_(progress),
        step_(step) {
    camera_ = FramingCamera(baker::ComputeBounds(baker::ImportMesh(asset.mesh).positions));
  }

  void Run(int size) {
    size_ = size;
    dir_ = out_ / "runs" / asset_.name / std::to_string(size);
    std::filesystem::create_directories(dir_);
    log_ = dir_ / "log.txt";
    Full();
    const BenchRow* lod = Lod();
    const std::uint32_t vres = lod && lod->vres > 0
                                   ? lod->vres
                                   : baker::PowerOfTwoAtLeast(static_cast<std::uint32_t>(size));
    const BenchRow* svo = Svo("svo_vmf", {"--vres", std::to_string(vres)});
    if (plan_.all_distributions) {
      Svo("svo_ellipse", {"--vres", std::to_string(vres), "--distribution", "ellipse"});
      Svo("svo_gauss", {"--vres", std::to_string(vres), "--distribution", "gauss"});
      Svo("svo_vmf_nocontours", {"--vres", std::to_string(vres), "--no-contours"});
      Svo("svo_vmf_allhits", {"--vres", std::to_string(vres), "--sampling", "all-hits"});
    }
    // The low-poly of the LOD's memory: what the user would have instead of it.
    const bool replaced = lod && (lod->kind == "svo" || lod->kind == "lowpoly");
    const std::uint64_t bytes = replaced ? lod->memory_bytes : svo ? svo->memory_bytes : 0;
    if (bytes > 0) Lowpoly("lowpoly", {"--bytes", std::to_string(bytes)});
    for (const double ratio : plan_.lowpoly_ratios) {
      char name[32];
      std::snprintf(name, sizeof name, "lowpoly_r%g", ratio);
      Lowpoly(name, {"--ratio", std::to_string(ratio)});
    }
  }

  // The paper's Figure 5 at `size` px (after Run(size)): the low-poly of the LOD's memory and
  // SVOs of each distribution at the run's vres, each against the mesh by normal divergence.
  std::vector<Figure5Row> Figure5(int size) {
    size_ = size;
    const std::filesystem::path run = out_ / "runs" / asset_.name / std::to_string(size);
    dir_ = out_ / "runs" / "figure5";
    std::filesystem::create_directories(dir_);
    log_ = dir_ / "log.txt";
    std::uint32_t vres = baker::PowerOfTwoAtLeast(static_cast<std::uint32_t>(size));
    for (const BenchRow& r : rows_)
      if (r.asset == asset_.name && r.size_px == size && r.method == "svo_vmf") vres = r.vres;
    std::vector<Figure5Row> figure;
    const auto measure = [&](const std::string& method, const std::filesystem::path& input,
                             std::vector<std::string> extra) {
      std::vector<std::string> args = RenderArgs(input, method, 0);
      const std::string map = method + "_jsd.png";
      args.insert(args.end(), {"--normal-divergence", asset_.mesh.string(),
                               "--normal-divergence-map", (dir_ / map).string()});
      args.insert(args.end(), extra.begin(), extra.end());
      if (RunSelf(args, log_) != 0) {
        std::fprintf(stderr, "bench: Figure 5 %s failed, see %s\n", method.c_str(), log_.c_str());
        return;
      }
      const json stats = ReadJson(dir_ / (method + ".json"));
      const json& d = Member(stats, "normal_divergence");
      figure.push_back({method, d.value("mean_jsd", 0.0), d.value("mean_jsd_floor", 0.0),
                        "runs/figure5/" + map, "runs/figure5/" + method + ".png"});
    };
    for (const char* method : {"lowpoly", "svo_vmf", "svo_ellipse", "svo_gauss"})
      RemoveOutputs(dir_, method);
    if (std::filesystem::is_regular_file(run / "lowpoly.obj"))
      measure("lowpoly", run / "lowpoly.obj", {"--subdiv", "0"});
    for (const char* distribution : {"vmf", "ellipse", "gauss"}) {
      const std::string method = std::string("svo_") + distribution;
      const std::filesystem::path svo = dir_ / (method + ".svo");
      if (RunSelf({"bake", asset_.mesh.string(), "-o", svo.string(), "--vres", std::to_string(vres),
                   "--distribution", distribution},
                  log_) == 0)
        measure(method, svo, {});
    }
    return figure;
  }

 private:
  void Advance(const char* stage) {
    *progress_ += step_;
    bar_.Update(stage, *progress_);
  }

  std::vector<std::string> RenderArgs(const std::filesystem::path& input, const std::string& name,
                                      int seed) const {
    const std::string side = std::to_string(2 * size_);
    return {"render",       input.string(),
            "-o",           (dir_ / (name + ".exr")).string(),
            "--width",      side,
            "--height",     side,
            "--spp",        std::to_string(plan_.spp),
            "--seed",       std::to_string(seed),
            "--camera",     camera_,
            "--env-color",  kSkyOption,
            "--sun",        kSunOption,
            "--stats-json", (dir_ / (name + ".json")).string()};
  }

  // Renders, then fills the row's memory, time and errors against the reference (seed 1).
  const BenchRow* Render(BenchRow row, std::vector<std::string> args) {
    std::error_code error;
    std::filesystem::remove(dir_ / (row.method + ".exr"), error);
    std::filesystem::remove(dir_ / (row.method + ".json"), error);
    if (RunSelf(args, log_) != 0) {
      std::fprintf(stderr, "bench: %s %d px %s failed, see %s\n", asset_.name.c_str(), size_,
                   row.method.c_str(), log_.c_str());
      return nullptr;
    }
    const json stats = ReadJson(dir_ / (row.method + ".json"));
    row.triangle_bytes = Member(stats, "memory").value("triangle_bytes", std::uint64_t{0});
    row.svo_bytes = Member(stats, "memory").value("svo_bytes", std::uint64_t{0});
    row.memory_bytes = row.triangle_bytes + row.svo_bytes;
    row.render_s = Member(stats, "time").value("render_s", 0.0);
    // The same render with other random numbers: the method's own noise.
    const std::string again = row.method + "_seed2";
    RemoveOutputs(dir_, again);
    if (RunSelf(WithOutputsAndSeed(args, again, 2), log_) != 0) {
      std::fprintf(stderr, "bench: %s %d px %s (seed 2) failed, see %s\n", asset_.name.c_str(),
                   size_, row.method.c_str(), log_.c_str());
      return nullptr;
    }
    const runtime::Image test = ReadLinearImage(dir_ / (row.method + ".exr"));
    const runtime::Image other = ReadLinearImage(dir_ / (again + ".exr"));
    const runtime::Image& reference = reference_;
    const std::vector<std::uint8_t> mask = ObjectMask(test, reference);
    const runtime::ImageError all = runtime::CompareImages(test, reference);
    const runtime::ImageError object = runtime::CompareImages(test, reference, mask);
    row.rmse = all.rmse_srgb;
    row.rmse_object = object.rmse_srgb;
    // MSE = LOD bias^2 + the method's noise variance + the reference's. Two renders of the
    // method differ by twice its variance, the full mesh and the reference by twice the
    // reference's: the floor is half of each, and what remains is the LOD's own error. (One
    // floor for all, the full mesh's, read a method less noisy than the full mesh, such as a
    // smooth SVO, as better than exact.)
    const auto floor = [&](double own_rmse, double full_floor) {
      return std::sqrt(0.5 * own_rmse * own_rmse + 0.5 * full_floor * full_floor);
    };
    row.noise_floor = floor(runtime::CompareImages(test, other).rmse_srgb, floor_);
    row.noise_floor_object =
        floor(runtime::CompareImages(test, other, mask).rmse_srgb, floor_object_);
    row.lod_error =
        std::sqrt(std::max(0.0, all.rmse_srgb * all.rmse_srgb - row.noise_floor * row.noise_floor));
    row.lod_error_object =
        std::sqrt(std::max(0.0, object.rmse_srgb * object.rmse_srgb -
                                    row.noise_floor_object * row.noise_floor_object));
    row.object_pixels = object.pixels;
    rows_.push_back(row);
    return &rows_.back();
  }

  BenchRow NewRow(const std::string& method) const {
    BenchRow row;
    row.asset = asset_.name;
    row.size_px = size_;
    row.method = method;
    return row;
  }

  void Full() {
    // The reference (seed 1) and the full mesh as a method (seed 0): their difference is the
    // noise floor.
    RemoveOutputs(dir_, "reference");
    std::vector<std::string> args = RenderArgs(asset_.mesh, "reference", 1);
    if (RunSelf(args, log_) != 0)
      throw format::IoError(asset_.mesh.string() + ": the reference render failed, see " +
                            log_.string());
    reference_ = ReadLinearImage(dir_ / "reference.exr");
    subdiv_level_ = 0;
    const json stats = ReadJson(dir_ / "reference.json");
    if (const auto levels = stats.find("mesh_subdiv_levels");
        levels != stats.end() && levels->is_array() && !levels->empty() &&
        levels->front().is_number_integer())
      subdiv_level_ = levels->front().get<int>();
    RemoveOutputs(dir_, "full");
    if (RunSelf(RenderArgs(asset_.mesh, "full", 0), log_) != 0)
      throw format::IoError(asset_.mesh.string() + ": the full mesh's render failed, see " +
                            log_.string());
    const runtime::Image full = ReadLinearImage(dir_ / "full.exr");
    floor_ = runtime::CompareImages(full, reference_).rmse_srgb;
    const runtime::ImageError full_object =
        runtime::CompareImages(full, reference_, ObjectMask(full, reference_));
    floor_object_ = full_object.rmse_srgb;
    Advance("full");
    BenchRow row = NewRow("full");
    const json full_stats = ReadJson(dir_ / "full.json");
    row.triangle_bytes = Member(full_stats, "memory").value("triangle_bytes", std::uint64_t{0});
    row.memory_bytes = row.triangle_bytes;
    row.render_s = Member(full_stats, "time").value("render_s", 0.0);
    row.rmse = floor_, row.rmse_object = floor_object_;
    row.noise_floor = floor_, row.noise_floor_object = floor_object_;
    row.object_pixels = full_object.pixels;
    rows_.push_back(row);
  }

  const BenchRow* Lod() {
    // The asset as a one-node scene, svolod's own selection at lambda 1.
    const std::filesystem::path scene = dir_ / "scene.json";
    // Its triangles never finer than the reference's (the scene's own level rule picks by the
    // median edge, the mesh input's by the cage): the LOD stands in for the reference's surface,
    // as the SVO rows' --max-subdiv and the low-poly's --subdiv make theirs.
    const json j = {{"svolod_scene", 1},
                    {"meshes",
                     {{{"name", asset_.name},
                       {"path", std::filesystem::absolute(asset_.mesh).string()},
                       {"max_subdiv", subdiv_level_}}}},
                    {"nodes", {{{"name", asset_.name}, {"mesh", asset_.name}}}}};
    std::ofstream(scene) << j.dump(2);
    std::vector<std::string> args = RenderArgs(scene, "lod", 0);
    // A cache of its own, emptied first: the bake time is a cold bake's.
    std::filesystem::remove_all(dir_ / "cache");
    args.insert(args.end(), {"--lambda", "1", "--cache", (dir_ / "cache").string()});
    args.insert(args.end(), plan_.lod_options.begin(), plan_.lod_options.end());
    BenchRow row = NewRow("lod");
    const BenchRow* r = Render(row, args);
    Advance("lod");
    if (!r) return nullptr;
    const json stats = ReadJson(dir_ / "lod.json");
    BenchRow& back = rows_.back();
    back.bake_s = Member(Member(stats, "lod"), "time").value("bake_s", 0.0);
    const json& lod = Member(stats, "lod");
    if (const auto groups = lod.find("group_list"); groups != lod.end() && groups->is_array())
      for (const json& g : *groups) {  // Eq. 1-2's vres, also where the group stayed triangles
        back.vres = std::max(back.vres, g.value("bake_vres", 0u));
        back.kind = g.value("kind", "");
      }
    return &back;
  }

  const BenchRow* Svo(const std::string& method, const std::vector<std::string>& bake_options) {
    const std::filesystem::path svo = dir_ / (method + ".svo");
    // Tessellated for half a voxel, but never finer than the reference's triangles, as the
    // scene's own bakes are (PlanGroupBakes): the SVO stands in for what those show.
    std::vector<std::string> bake = {
        "bake",         asset_.mesh.string(),         "-o", svo.string(), "--json",
        "--max-subdiv", std::to_string(subdiv_level_)};
    bake.insert(bake.end(), bake_options.begin(), bake_options.end());
    const std::filesystem::path bake_json = dir_ / (method + ".bake.json");
    std::filesystem::remove(bake_json);
    if (RunSelf(bake, log_, bake_json) != 0) {
      std::fprintf(stderr, "bench: %s %d px bake %s failed, see %s\n", asset_.name.c_str(), size_,
                   method.c_str(), bake_json.c_str());
      Advance("bake");
      return nullptr;
    }
    const json summary = ReadJson(bake_json);
    BenchRow row = NewRow(method);
    row.bake_s = Member(summary, "time").value("total_s", 0.0);
    row.vres = static_cast<std::uint32_t>(std::stoul(bake_options[1]));
    const BenchRow* r = Render(row, RenderArgs(svo, method, 0));
    Advance("svo");
    return r;
  }

  void Lowpoly(const std::string& method, const std::vector<std::string>& target) {
    const std::filesystem::path obj = dir_ / (method + ".obj");
    std::vector<std::string> args = {"lowpoly",  asset_.mesh.string(),         "-o", obj.string(),
                                     "--subdiv", std::to_string(subdiv_level_)};
    args.insert(args.end(), target.begin(), target.end());
    if (RunSelf(args, log_) != 0) {
      std::fprintf(stderr, "bench: %s %d px %s failed, see %s\n", asset_.name.c_str(), size_,
                   method.c_str(), log_.c_str());
      Advance("lowpoly");
      return;
    }
    std::vector<std::string> render = RenderArgs(obj, method, 0);
    render.insert(render.end(), {"--subdiv", "0"});
    Render(NewRow(method), render);
    Advance("lowpoly");
  }

  const BenchAsset& asset_;
  const std::filesystem::path out_;
  const BenchPlan& plan_;
  std::deque<BenchRow>& rows_;
  ProgressBar& bar_;
  double* progress_;
  double step_;
  std::string camera_;
  int size_ = 0;
  std::filesystem::path dir_, log_;
  runtime::Image reference_;
  double floor_ = 0, floor_object_ = 0;
  int subdiv_level_ = 0;
};

// The paper's Table 1: the asset baked at 64^3 with each distribution, read back by inspect.
std::vector<Table1Row> PaperTable1(const BenchAsset& asset, const std::filesystem::path& out) {
  const std::filesystem::path dir = out / "runs" / "table1";
  std::filesystem::create_directories(dir);
  std::vector<Table1Row> table;
  for (const std::string distribution : {"vmf", "ellipse", "gauss"}) {
    const std::filesystem::path svo = dir / (distribution + ".svo");
    const std::filesystem::path bake_json = dir / (distribution + ".bake.json");
    const std::filesystem::path inspect_json = dir / (distribution + ".inspect.json");
    std::filesystem::remove(bake_json);
    std::filesystem::remove(inspect_json);
    if (RunSelf({"bake", asset.mesh.string(), "-o", svo.string(), "--vres", "64", "--distribution",
                 distribution, "--json"},
                dir / "log.txt", bake_json) != 0 ||
        RunSelf({"inspect", svo.string(), "--json"}, dir / "log.txt", inspect_json) != 0) {
      std::fprintf(stderr, "bench: Table 1 bake (%s) failed, see %s\n", distribution.c_str(),
                   bake_json.c_str());
      continue;
    }
    const json bake = ReadJson(bake_json), inspect = ReadJson(inspect_json);
    const json& bytes = inspect["bytes"];
    const json& per = inspect["bytes_per_voxel"];
    Table1Row r;
    r.distribution = distribution;
    r.voxels = inspect.value("voxels", std::uint64_t{0});
    r.inner_nodes = inspect.value("inner_nodes", std::uint64_t{0});
    if (r.inner_nodes > 0)
      r.nodes_per_inner_node = bytes.value("nodes", 0.0) / static_cast<double>(r.inner_nodes);
    r.geometry = per.value("geometry", 0.0);
    r.normals = per.value("normals", 0.0);
    r.inner_attributes = per.value("inner_attributes", 0.0);
    r.total = per.value("total", 0.0);
    r.file_kb = bytes.value("total", 0.0) / 1024;
    r.bake_s = Member(bake, "time").value("total_s", 0.0);
    table.push_back(r);
  }
  return table;
}

// The paper's Table 2: the example city rendered at lambda 0 (seeds 0 and 1: the reference and
// the noise floor) and at each lambda from a cold cache, each against lambda 0.
std::vector<Table2Row> PaperTable2(const std::filesystem::path& out, bool quick,
                                   const std::vector<std::string>& lod_options,
                                   std::string* setup) {
  const std::filesystem::path dir = out / "runs" / "table2";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::filesystem::path log = dir / "log.txt";
  std::vector<std::string> city = {"example-city", (dir / "city").string()};
  if (quick) city.insert(city.end(), {"--blocks-x", "2", "--blocks-z", "2"});
  const std::string width = quick ? "192" : "640", height = quick ? "108" : "360",
                    spp = quick ? "16" : "64";
  *setup = std::string(quick ? "the example city of 2 x 2 blocks" : "the example city") + " at " +
           width + "x" + height + ", " + spp + " spp";
  if (RunSelf(city, log) != 0) return {};
  const auto render = [&](const std::string& lambda, const std::string& name, int seed) {
    std::vector<std::string> args = {"render",       (dir / "city" / "city.json").string(),
                                     "-o",           (dir / (name + ".exr")).string(),
                                     "--lambda",     lambda,
                                     "--width",      width,
                                     "--height",     height,
                                     "--spp",        spp,
                                     "--seed",       std::to_string(seed),
                                     "--cache",      (dir / "cache").string(),
                                     "--stats-json", (dir / (name + ".json")).string()};
    args.insert(args.end(), lod_options.begin(), lod_options.end());
    return RunSelf(args, log) == 0;
  };
  if (!render("0", "lambda0", 0) || !render("0", "lambda0_seed1", 1)) return {};
  const runtime::Image reference = ReadLinearImage(dir / "lambda0.exr");
  const runtime::Image other = ReadLinearImage(dir / "lambda0_seed1.exr");
  const double floor = runtime::CompareImages(other, reference).rmse_srgb;
  std::vector<Table2Row> table;
  for (const char* lambda : {"0", "1", "3", "5"}) {
    const std::string name = std::string("lambda") + lambda;
    if (std::string(lambda) != "0" && !render(lambda, name, 0)) continue;
    const json stats = ReadJson(dir / (name + ".json"));
    Table2Row r;
    r.lambda = std::stod(lambda);
    r.groups = Member(stats, "lod").value("groups", std::size_t{0});
    r.triangles_replaced = Member(stats, "lod").value("triangles_replaced", std::uint64_t{0});
    r.geometry_bytes = Member(stats, "memory").value("triangle_bytes", std::uint64_t{0}) +
                       Member(stats, "memory").value("svo_bytes", std::uint64_t{0});
    r.material_bytes = Member(stats, "memory").value("material_bytes", std::uint64_t{0});
    r.bake_s = Member(Member(stats, "lod"), "time").value("bake_s", 0.0);
    r.render_s = Member(stats, "time").value("render_s", 0.0);
    const runtime::Image test = ReadLinearImage(dir / (name + ".exr"));
    r.rmse = runtime::CompareImages(test, reference).rmse_srgb;
    // Against the seed-1 lambda 0, whose noise is independent of this render's.
    const double independent = runtime::CompareImages(test, other).rmse_srgb;
    r.lod_error = std::sqrt(std::max(0.0, independent * independent - floor * floor));
    table.push_back(r);
  }
  return table;
}

// ../shared/data's meshes, when the folder is there: one of each kind the project keeps.
std::vector<BenchAsset> SharedDataAssets(const std::filesystem::path& data) {
  std::vector<BenchAsset> assets;
  const std::pair<const char*, const char*> picks[] = {
      {"bunny_scan", "scanned/bunny/bun_zipper.ply"},
      {"spot_cage", "subd/spot/spot_control_mesh.obj"}};
  for (const auto& [name, relative] : picks)
    if (std::filesystem::is_regular_file(data / relative))
      assets.push_back({name, data / relative});
  return assets;
}

}  // namespace

Command RegisterBench(CLI::App& app) {
  struct Options {
    std::string out, data = "../shared/data";
    std::vector<std::string> assets;
    bool quick = false, hybrid = false;
    std::optional<double> lowpoly_error;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "bench", "The evaluation: svolod's LOD and SVOs against the low-poly of the same memory");
  sub->add_option("assets", o->assets, "meshes to evaluate (default: the built-in set)");
  sub->add_option("--out", o->out, "the report folder")->required();
  sub->add_flag("--quick", o->quick, "small assets, 32 and 64 px, 16 spp: a minute or two");
  sub->add_option("--data", o->data,
                  "a folder of shared meshes added to the built-in set when present (default "
                  "../shared/data)");
  sub->add_flag("--hybrid", o->hybrid,
                "svolod's LOD and the city with the hybrid selection (render --hybrid)");
  sub->add_option("--lowpoly-error", o->lowpoly_error,
                  "with --hybrid: render --lowpoly-error VOXELS")
      ->check(CLI::PositiveNumber);
  return {
      sub, [o]() -> int {
        const std::filesystem::path out = o->out;
        if (std::error_code error;
            std::filesystem::exists(out, error) && !std::filesystem::is_directory(out, error)) {
          PrintError((o->out + ": not a directory (the report folder)").c_str());
          return kExitBadInput;
        }
        BenchPlan plan;
        plan.sizes = o->quick ? std::vector<int>{32, 64} : std::vector<int>{32, 64, 128, 256};
        plan.spp = o->quick ? 16 : 64;
        plan.all_distributions = !o->quick;
        plan.lowpoly_ratios = o->quick ? std::vector<double>{0.01} : std::vector<double>{0.1, 0.01};
        if (o->hybrid) plan.lod_options.push_back("--hybrid");
        if (o->hybrid && o->lowpoly_error)
          plan.lod_options.insert(plan.lod_options.end(),
                                  {"--lowpoly-error", std::to_string(*o->lowpoly_error)});
        std::vector<BenchAsset> assets;
        for (const std::string& a : o->assets) {
          if (!std::filesystem::is_regular_file(a)) {
            PrintError((a + ": no such mesh").c_str());
            return kExitBadInput;
          }
          assets.push_back({std::filesystem::path(a).stem().string(), a});
        }
        std::filesystem::create_directories(out);
        if (assets.empty()) {
          assets = WriteBuiltinBenchAssets(out / "assets", o->quick);
          if (!o->quick)
            for (BenchAsset& a : SharedDataAssets(o->data)) assets.push_back(a);
        }
        std::deque<BenchRow> rows;
        ProgressBar bar;
        double progress = 0;
        const int per_size =
            3 + (plan.all_distributions ? 4 : 0) + 1 + static_cast<int>(plan.lowpoly_ratios.size());
        const double step = 1.0 / static_cast<double>(assets.size() * plan.sizes.size() *
                                                      static_cast<std::size_t>(per_size));
        PaperTables tables;
        // Figure 5 on the displaced cage (the paper's is a displaced T-Rex), else the first.
        const int figure5_size = o->quick ? 64 : 128;
        std::size_t figure5_asset = 0;
        for (std::size_t i = 0; i < assets.size(); ++i)
          if (assets[i].name == "displaced_cage") figure5_asset = i;
        for (std::size_t i = 0; i < assets.size(); ++i) {
          AssetBench bench(assets[i], out, plan, rows, bar, &progress, step);
          for (const int size : plan.sizes) bench.Run(size);
          if (i == figure5_asset) {
            bar.Update("figure 5", progress);
            tables.figure5 = bench.Figure5(figure5_size);
            tables.figure5_setup = assets[i].name + " at " + std::to_string(figure5_size) + " px";
          }
        }
        bar.Update("stability", progress);
        runtime::Image figure4;
        tables.stability = RunStabilitySuite(out / "runs" / "stability", &figure4);
        if (!figure4.rgb.empty()) {
          WriteSrgbImage(out / "figure4.png", figure4);
          tables.figure4 = "figure4.png";
        }
        tables.table1 = PaperTable1(assets.front(), out);
        tables.table1_asset = assets.front().name;
        bar.Update("table 2", 1);
        tables.table2 = PaperTable2(out, o->quick, plan.lod_options, &tables.table2_setup);
        bar.Finish();
        WriteBenchReport(out, rows, tables, plan.spp);
        std::printf("bench: %zu rows in %s (results.csv, report.md)\n", rows.size(),
                    out.string().c_str());
        return kExitOk;
      }};
}

}  // namespace svolod::tools
