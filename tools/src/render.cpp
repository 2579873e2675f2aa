// svolod render INPUT... -o OUT.exr [options]: path-traces meshes (as triangles) and baked .svo
// files together, or one scene (.json, .gltf, .glb) with view-dependent LOD: groups selected by
// Eq. (1)-(2) with aggregation (scene/lod_selection.h) are baked lazily through the bake cache
// and rendered as SVOs, the rest as triangles. Writes linear EXR plus an sRGB PNG beside it, and
// a stats JSON with rays, times, memory and the LOD groups.
#include <oneapi/tbb/global_control.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "commands.h"
#include "exit_codes.h"
#include "image_io.h"
#include "output_paths.h"
#include "progress.h"
#include "quiet_stderr.h"
#include "scene_input.h"
#include "scene_view.h"
#include "staged_outputs.h"
#include "svolod/baker/error.h"
#include "svolod/baker/memory_budget.h"
#include "svolod/baker/sample.h"
#include "svolod/format/atomic_file.h"
#include "svolod/format/error.h"
#include "svolod/runtime/group_view.h"
#include "svolod/runtime/normal_divergence.h"
#include "svolod/scene/bake_cache.h"
#include "svolod/scene/group_bake.h"
#include "svolod/scene/prepare.h"
#include "svolod/scene/resource_estimate.h"

namespace svolod::tools {

namespace {

using nlohmann::json;

// Limits of what a render may ask for: a million samples per pixel is far beyond converged, and
// an image costs its float RGB, the sRGB copy and the group view.
constexpr int kMaxSpp = 1 << 20;
constexpr int kMaxBounces = 1024;
constexpr double kImageBytesPerPixel = 3 * 4 + 3 + 3 + 16;

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

struct Options {
  std::vector<std::string> inputs;
  std::string output, env_color, env_map, sun, stats_json, show_groups;
  std::string subdiv = "auto";
  std::string normal_divergence, normal_divergence_map;
  int divergence_rays = 512;
  float env_intensity = 1, env_rotation = 0;
  SceneViewOptions view;      // the camera, the image size and the scene's LOD
  std::string memory_budget;  // bytes, with an optional K, M, G or T (powers of 1024)
  runtime::RenderSettings settings;
  bool no_lod = false;
  int threads = 0;
};

// The LOD selection's figures of a scene render (its stats JSON's "lod"): kept typed and
// serialized once by LodJson. Mesh inputs fill groups (their .svo files) alone.
struct LodReport {
  bool scene = false;  // a scene file: everything below, not only groups
  std::size_t groups = 0, groups_kept_as_triangles = 0;
  std::size_t groups_lowpoly = 0;  // of groups, the hybrid selection's low-polys
  std::uint64_t lowpoly_triangles = 0;
  bool hybrid = false;
  double lowpoly_voxel_error = 0;
  std::uint64_t triangles_replaced = 0, triangles_rendered = 0, instances = 0;
  double lambda = 0, vmax = 0, offscreen_multiplier = 0, max_svo_fraction = 0;
  std::string cache_dir;
  std::size_t cache_hits = 0, cache_misses = 0, bakes_skipped = 0;
  double select_s = 0, bake_s = 0, tessellate_s = 0, build_s = 0;
  json group_list = json::array();
};

json LodJson(const LodReport& r) {
  if (!r.scene) return {{"groups", r.groups}, {"triangles_replaced", r.triangles_replaced}};
  return {{"groups", r.groups},
          {"groups_kept_as_triangles", r.groups_kept_as_triangles},
          {"groups_lowpoly", r.groups_lowpoly},
          {"lowpoly_triangles", r.lowpoly_triangles},
          {"hybrid", r.hybrid},
          {"lowpoly_voxel_error", r.lowpoly_voxel_error},
          {"triangles_replaced", r.triangles_replaced},
          {"triangles_rendered", r.triangles_rendered},
          {"instances", r.instances},
          {"lambda", r.lambda},
          {"vmax", r.vmax},
          {"offscreen_multiplier", r.offscreen_multiplier},
          {"max_svo_fraction", r.max_svo_fraction},
          {"cache",
           {{"dir", r.cache_dir},
            {"hits", r.cache_hits},
            {"misses", r.cache_misses},
            {"bakes_skipped", r.bakes_skipped}}},
          {"time",
           {{"select_s", r.select_s},
            {"bake_s", r.bake_s},
            {"tessellate_s", r.tessellate_s},
            {"build_s", r.build_s}}},
          {"group_list", r.group_list}};
}

// What either kind of input leaves for rendering.
struct Loaded {
  std::unique_ptr<runtime::RenderScene> scene;
  std::optional<scene::CameraSpec> camera;  // a scene's own
  std::optional<scene::EnvironmentSpec> environment;
  std::optional<runtime::Sun> sun;
  std::vector<std::string> warnings;
  LodReport lod;
  double bake_s = 0;
  std::vector<int> subdiv_levels;  // mesh inputs: the level each was tessellated to
  json camera_source = "framed";   // where the camera came from, for the stats JSON
  json predicted;                  // scene inputs: the memory predicted before the load
};

// "4G", "512M", "1.5T", "1000000": bytes, the suffixes powers of 1024 (as ulimit and Slurm's
// --mem), or nullopt.
std::optional<std::uint64_t> ParseBytes(const std::string& text) {
  try {
    std::size_t used = 0;
    const double value = std::stod(text, &used);
    std::string suffix = text.substr(used);
    if (!suffix.empty() && (suffix.back() == 'B' || suffix.back() == 'b')) suffix.pop_back();
    if (suffix.size() == 2 && suffix[1] == 'i') suffix.pop_back();  // KiB, MiB, GiB, TiB
    double scale = 1;
    if (suffix.size() == 1) {
      const std::string units = "KMGT";
      const std::size_t at = units.find(static_cast<char>(std::toupper(suffix[0])));
      if (at == std::string::npos) return std::nullopt;
      scale = std::pow(1024.0, static_cast<double>(at + 1));
    } else if (!suffix.empty()) {
      return std::nullopt;
    }
    const double bytes = value * scale;
    if (!(bytes >= 1) || !(bytes < 1.8e19)) return std::nullopt;
    return static_cast<std::uint64_t>(bytes);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

// Refuses, before anything is tessellated or baked, a render whose resident memory would not fit
// `budget`: the process as it is now (the scene loaded), the triangles and their BVH, the bakes
// in flight and the image, but not the SVO files, which are mapped and paged on demand. One line
// says what it needs, what there is and the smallest lambda that fits. Returns the prediction
// for the stats JSON.
json CheckMemory(const scene::Scene& s, const scene::BakePlan& plan,
                 const scene::PrepareOptions& prepare, std::uint64_t image_bytes,
                 std::uint64_t budget, const std::string& budget_source, const std::string& input) {
  const std::uint64_t process = baker::CurrentRssBytes();
  const scene::RenderMemoryEstimate e = scene::EstimateRenderMemory(s, plan, prepare, process);
  const std::uint64_t needs = e.resident_bytes() + image_bytes;
  const json predicted = {{"resident_bytes", needs},
                          {"process_bytes", process},
                          {"cage_bytes", e.cage_bytes},
                          {"triangles", e.triangles},
                          {"triangle_bytes", e.triangle_bytes},
                          {"bake_bytes", e.bake_bytes},
                          {"bakes", e.bakes},
                          {"svo_bytes", e.svo_bytes},
                          {"image_bytes", image_bytes},
                          {"budget_bytes", budget},
                          {"budget", budget_source}};
  if (needs <= budget) return predicted;
  const std::optional<double> lambda =
      scene::SmallestFittingLambda(s, prepare, budget, image_bytes, process);
  char lambda_text[64], fits_text[64];
  std::snprintf(lambda_text, sizeof lambda_text, "%g", prepare.lod.lambda);
  std::snprintf(fits_text, sizeof fits_text, "%.3g", lambda.value_or(0));
  throw baker::InputError(
      input + ": at lambda " + lambda_text + " this render needs about " +
      baker::FormatBytes(needs) + " (the scene loaded " + baker::FormatBytes(process) +
      (e.cage_bytes ? ", its cages imported again " + baker::FormatBytes(e.cage_bytes) : "") +
      ", " + std::to_string(e.triangles) + " triangles " + baker::FormatBytes(e.triangle_bytes) +
      ", " + std::to_string(e.bakes) + " bakes " + baker::FormatBytes(e.bake_bytes) +
      "; SVO files " + baker::FormatBytes(e.svo_bytes) + " more, mapped on demand) and " +
      budget_source + " allows " + baker::FormatBytes(budget) +
      (lambda ? std::string("; --lambda ") + fits_text + " fits"
              : std::string("; no lambda fits (what stays triangles at any lambda is too large)")));
}

json GroupsJson(const scene::PreparedScene& p) {
  json groups = json::array();
  for (const scene::GroupReport& g : p.groups)
    groups.push_back(
        {{"name", g.name},
         {"instances", g.instances},
         {"triangles_replaced", g.triangles_replaced},
         {"vres", g.vres},
         {"lambda", g.lambda},
         {"bake_vres", g.bake_vres},
         {"voxel_extent", g.voxel_extent},
         {"offscreen", g.offscreen},
         {"forced", g.forced},
         {"key", g.key},
         {"file", g.file.string()},
         {"file_bytes", g.file_bytes},
         {"cache_hit", g.cache_hit},
         {"kept_as_triangles", g.kept_as_triangles},
         {"kind", scene::GroupKindName(g.kind)},
         {"lowpoly_file", g.lowpoly_file.string()},
         {"lowpoly_cache_hit", g.lowpoly_cache_hit},
         {"lowpoly_triangles", g.lowpoly_triangles},
         {"lowpoly_error", g.lowpoly_error},
         {"bake_skipped", g.bake_skipped},
         {"bake_s", g.bake_s},
         {"colour_index", g.kind == scene::GroupKind::kLowpoly ? g.lowpoly_index : g.svo_index}});
  return groups;
}

// A scene file: load, pick the camera, select and bake the LOD groups, build the RenderScene.
Loaded LoadSceneInput(const Options& o, runtime::RenderSettings& settings, runtime::Camera& camera,
                      ProgressBar& bar) {
  // At lambda 0 every cage renders as triangles; otherwise most go into SVOs, cached after the
  // first render, and their cages need not stay in memory.
  const bool all_triangles = o.view.lambda && *o.view.lambda == 0;
  scene::SceneLoadOptions load;
  load.cages = all_triangles ? scene::SceneLoadOptions::Cages::kHeld
                             : scene::SceneLoadOptions::Cages::kOnDemand;
  scene::Scene s = scene::LoadScene(o.inputs[0], load);
  Loaded out;
  const SceneView view = ResolveSceneView(o.view, s, o.inputs[0]);
  const scene::PrepareOptions& prepare = view.prepare;
  out.camera_source = view.camera_source;
  out.camera = s.camera;
  out.environment = s.environment;
  out.sun = s.sun;
  settings.width = prepare.width;
  settings.height = prepare.height;
  camera = prepare.camera;
  // What the process may hold in all: --memory-budget, else its cgroup's limit or what it holds
  // already plus what the machine has available, whichever is smaller.
  const auto given = ParseBytes(o.memory_budget);  // checked by the caller
  const std::uint64_t cgroup = baker::CgroupMemoryLimitBytes();
  const std::uint64_t machine = baker::MemAvailableBytes() + baker::CurrentRssBytes();
  const auto plan_start = std::chrono::steady_clock::now();
  const scene::BakePlan plan = scene::PlanGroupBakes(s, prepare);
  const double plan_s = Seconds(plan_start);
  out.predicted = CheckMemory(
      s, plan, prepare,
      static_cast<std::uint64_t>(kImageBytesPerPixel * settings.width * settings.height),
      given ? *given : std::min(cgroup, machine),
      given ? "--memory-budget" : (cgroup < machine ? "the cgroup's limit" : "this machine"),
      o.inputs[0]);
  scene::PreparedScene p = scene::PrepareScene(
      s, prepare, [&](const char* stage, double f) { bar.Update(stage, f); }, &plan);
  p.select_s = plan_s;  // the selection and keys ran for the memory check
  bar.Finish();
  out.scene = std::move(p.render);
  out.warnings = std::move(p.warnings);
  out.bake_s = p.bake_s;
  const auto lods = static_cast<std::size_t>(
      std::count_if(p.groups.begin(), p.groups.end(),
                    [](const scene::GroupReport& g) { return !g.kept_as_triangles; }));
  out.lod = {.scene = true,
             .groups = lods,
             .groups_kept_as_triangles = p.groups.size() - lods,
             .groups_lowpoly = p.lowpoly_groups,
             .lowpoly_triangles = p.lowpoly_triangles,
             .hybrid = prepare.hybrid,
             .lowpoly_voxel_error = prepare.lowpoly_voxel_error,
             .triangles_replaced = p.triangles_replaced,
             .triangles_rendered = p.triangles,
             .instances = p.instances,
             .lambda = prepare.lod.lambda,
             .vmax = prepare.lod.vmax,
             .offscreen_multiplier = prepare.lod.offscreen_multiplier,
             .max_svo_fraction = prepare.max_svo_fraction,
             .cache_dir = (o.view.cache.empty() ? scene::DefaultCacheDir()
                                                : std::filesystem::path(o.view.cache))
                              .string(),
             .cache_hits = p.cache_hits,
             .cache_misses = p.cache_misses,
             .bakes_skipped = p.bakes_skipped,
             .select_s = p.select_s,
             .bake_s = p.bake_s,
             .tessellate_s = p.tessellate_s,
             .build_s = p.build_s,
             .group_list = GroupsJson(p)};
  return out;
}

// --normal-divergence: the rendered scene against the ground truth, the mesh tessellated for this
// camera to micro-edges of a quarter pixel (at most level 6), so that each pixel sees the normals
// of about 16 facets of the displaced surface (the paper's ground truth is its five times
// subdivided mesh).
runtime::NormalDivergence MeasureDivergence(const Options& o, const runtime::RenderScene& scene,
                                            const runtime::Camera& camera,
                                            const runtime::RenderSettings& settings) {
  runtime::RenderScene reference;
  SceneInputStats stats;
  ReadInputs read = ReadRenderInputs({o.normal_divergence}, reference, stats);
  AddRenderMeshes(read, camera, settings.width, settings.height, -1, reference, stats,
                  {.micro_edge_pixels = 0.25, .max_level = 6});
  reference.Commit();
  return runtime::MeasureNormalDivergence(scene, reference, camera, settings.width, settings.height,
                                          o.divergence_rays, settings.seed);
}

// The command line as render reads it, once checked.
struct RenderArguments {
  bool is_scene = false;        // one scene file, not meshes and .svo files
  int subdiv_level = -1;        // mesh inputs: --subdiv, -1 auto
  std::vector<float> env, sun;  // --env-color r,g,b and --sun dx,dy,dz,r,g,b, or empty
};

// The first problem of the arguments, as one line, or "" when none: values out of range, options
// that contradict each other or the kind of input. Sizes the machine cannot afford are refused at
// once, not after minutes or never: the image (its linear and sRGB copies), and sample counts no
// render finishes.
std::string ArgumentProblem(const Options& o, const runtime::RenderSettings& settings,
                            RenderArguments* args) {
  if (settings.width <= 0 || settings.height <= 0 || settings.spp <= 0 ||
      settings.max_bounces < 0) {
    return "--width, --height and --spp must be positive, --bounces >= 0";
  }
  if (settings.spp > kMaxSpp || settings.max_bounces > kMaxBounces) {
    return "--spp must be at most " + std::to_string(kMaxSpp) + " and --bounces at most " +
           std::to_string(kMaxBounces);
  }
  if (const double image_bytes = kImageBytesPerPixel * settings.width * settings.height;
      image_bytes > static_cast<double>(baker::AvailableMemoryBytes())) {
    return "a " + std::to_string(settings.width) + "x" + std::to_string(settings.height) +
           " image needs " + baker::FormatBytes(static_cast<std::uint64_t>(image_bytes)) +
           ", more than this process may use (" +
           baker::FormatBytes(baker::AvailableMemoryBytes()) + ")";
  }
  if (const std::string problem = SceneViewProblem(o.view); !problem.empty()) {
    return problem;
  }
  const auto env = o.env_color.empty() ? std::optional<std::vector<float>>(std::vector<float>{})
                                       : ParseFloats(o.env_color, 3);
  const auto sun = o.sun.empty() ? std::optional<std::vector<float>>(std::vector<float>{})
                                 : ParseFloats(o.sun, 6);
  if (!env || !sun) {
    return "--env-color needs r,g,b; --sun dx,dy,dz,r,g,b";
  }
  // The values the scene loader refuses, refused here too.
  const auto finite_non_negative = [](const std::vector<float>& v, std::size_t from) {
    return std::all_of(v.begin() + static_cast<std::ptrdiff_t>(from), v.end(),
                       [](float x) { return x >= 0 && std::isfinite(x); });
  };
  const bool sun_direction_ok =
      sun->empty() ||
      (std::isfinite((*sun)[0]) && std::isfinite((*sun)[1]) && std::isfinite((*sun)[2]) &&
       (*sun)[0] * (*sun)[0] + (*sun)[1] * (*sun)[1] + (*sun)[2] * (*sun)[2] > 0);
  if (!finite_non_negative(*env, 0) || !sun_direction_ok ||
      !finite_non_negative(*sun, std::min<std::size_t>(3, sun->size())) ||
      !(o.env_intensity >= 0 && std::isfinite(o.env_intensity)) || !std::isfinite(o.env_rotation)) {
    return "--env-color and --env-intensity must be finite and >= 0, --sun's direction finite "
           "and not zero and its irradiance finite and >= 0, --env-rotation finite";
  }
  if (!o.env_map.empty() && !o.env_color.empty()) {
    return "give --env or --env-color, not both";
  }
  const bool is_scene = args->is_scene = std::any_of(
      o.inputs.begin(), o.inputs.end(), [](const std::string& i) { return scene::IsSceneFile(i); });
  if (is_scene && o.inputs.size() != 1) {
    return "a scene file (.json, .gltf, .glb) must be the only input";
  }
  args->subdiv_level = *ParseSubdivLevel(o.subdiv);  // checked by CLI11
  if (!o.normal_divergence_map.empty() && o.normal_divergence.empty()) {
    return "--normal-divergence-map needs --normal-divergence REFERENCE";
  }
  if (!is_scene && !o.view.camera_node.empty()) {
    return "--camera-node needs a glTF scene input";
  }
  if (is_scene && o.subdiv != "auto") {
    return "--subdiv is for mesh inputs; a scene's meshes say their own \"subdiv\"";
  }
  if (!o.memory_budget.empty() && !ParseBytes(o.memory_budget)) {
    return "--memory-budget must be a positive number of bytes (4G, 512M, ...), not '" +
           o.memory_budget + "'";
  }
  if (!is_scene &&
      (o.view.lambda || o.view.vmax || o.view.offscreen_multiplier || !o.view.cache.empty() ||
       !o.memory_budget.empty() || o.view.hybrid || o.view.lowpoly_error)) {
    return "--lambda, --vmax, --offscreen-multiplier, --cache, --memory-budget, --hybrid and "
           "--lowpoly-error need a scene input";
  }
  args->env = *env;
  args->sun = *sun;
  return "";
}

// The first output that cannot be written, or "" when none: never one of the inputs, never a
// device node or a directory, an image format OpenImageIO writes. Checked before the work.
std::string OutputsProblem(const Options& o) {
  std::filesystem::path png = o.output;
  png.replace_extension(".png");
  if (png == std::filesystem::path(o.output)) png.clear();  // -o x.png: one file
  std::vector<std::filesystem::path> inputs(o.inputs.begin(), o.inputs.end());
  inputs.push_back(o.env_map);
  inputs.push_back(o.normal_divergence);
  const std::vector<std::filesystem::path> outputs = {o.output, png, o.stats_json, o.show_groups,
                                                      o.normal_divergence_map};
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    if (outputs[i].empty()) continue;
    std::vector<std::filesystem::path> others(outputs.begin(), outputs.begin() + i);
    std::string problem = OutputProblem(outputs[i], inputs, others);
    if (problem.empty() && i != 2 && !HasImageWriter(outputs[i]))
      problem = outputs[i].string() + ": no image writer for this extension (.exr, .png, ...)";
    if (!problem.empty()) {
      return problem;
    }
  }
  return "";
}

// Mesh and .svo inputs as triangles and SVOs, each mesh tessellated for the camera, which frames
// them unless --camera places it.
Loaded LoadMeshInputs(const Options& o, const runtime::RenderSettings& settings, int subdiv_level,
                      runtime::Camera& camera) {
  Loaded loaded;
  loaded.scene = std::make_unique<runtime::RenderScene>();
  SceneInputStats inputs;
  ReadInputs read = ReadRenderInputs(o.inputs, *loaded.scene, inputs);
  camera = ChooseCamera(o.view, std::nullopt, read.bounds_min, read.bounds_max);
  if (!o.view.camera.empty()) loaded.camera_source = "--camera";
  CheckCamera(camera, o.view.camera.empty() ? "the framed camera" : "--camera");
  AddRenderMeshes(read, camera, settings.width, settings.height, subdiv_level, *loaded.scene,
                  inputs);
  loaded.scene->Commit();
  loaded.warnings = std::move(inputs.warnings);
  loaded.lod.groups = inputs.svos;
  loaded.subdiv_levels = std::move(inputs.subdiv_levels);
  return loaded;
}

// Lights: the command line's over the scene's. Throws std::runtime_error for a map that cannot be
// read.
runtime::Environment ChooseEnvironment(const Options& o, const std::vector<float>& env_color,
                                       const std::optional<scene::EnvironmentSpec>& own) {
  const QuietStderr quiet;  // libpng's own lines; the exception's message says it
  if (!o.env_map.empty())
    return runtime::Environment::FromFile(o.env_map, o.env_intensity, o.env_rotation);
  if (!env_color.empty())
    return runtime::Environment::Constant({env_color[0], env_color[1], env_color[2]});
  if (own && !own->map.empty())
    return runtime::Environment::FromFile(own->map, own->intensity, own->rotation_degrees);
  if (own) return runtime::Environment::Constant(own->color);
  return {};
}

runtime::Sun ChooseSun(const std::vector<float>& sun, const std::optional<runtime::Sun>& own) {
  if (!sun.empty()) return {{sun[0], sun[1], sun[2]}, {sun[3], sun[4], sun[5]}};
  return own ? *own : runtime::Sun{};
}

// The stats JSON (--stats-json): rays, times, memory, the LOD selection, the camera and the image.
json StatsJson(const Options& o, const runtime::RenderSettings& settings, const Loaded& loaded,
               const runtime::Camera& camera, const runtime::Image& image,
               const runtime::RenderStats& stats, const runtime::SceneMemory& memory,
               const std::optional<runtime::NormalDivergence>& divergence,
               const std::filesystem::path& png, double load_s, double total_s) {
  json report = {
      {"rays", stats.rays},
      {"time",
       {{"load_s", load_s - loaded.bake_s},
        {"bake_s", loaded.bake_s},
        {"render_s", stats.render_s},
        {"first_pixel_s", load_s},  // load, selection, bakes and BVH: all before it
        {"total_s", total_s}}},
      {"memory",
       {{"triangle_bytes", memory.triangle_bytes},
        {"svo_bytes", memory.svo_bytes},
        {"material_bytes", memory.material_bytes},
        {"peak_rss_bytes", baker::PeakRssBytes()},
        {"predicted", loaded.predicted}}},
      {"lod", LodJson(loaded.lod)},
      {"mesh_subdiv_levels", loaded.subdiv_levels},
      {"camera",
       {{"source", loaded.camera_source},
        {"eye", {camera.eye.x, camera.eye.y, camera.eye.z}},
        {"target", {camera.target.x, camera.target.y, camera.target.z}},
        {"up", {camera.up.x, camera.up.y, camera.up.z}},
        {"vertical_fov_degrees", camera.vertical_fov_degrees}}},
      {"image",
       {{"exr", o.output},
        {"png", png.string()},
        {"width", image.width},
        {"height", image.height},
        {"spp", settings.spp}}},
  };
  if (divergence)
    report["normal_divergence"] = {
        {"reference", o.normal_divergence}, {"rays_per_pixel", o.divergence_rays},
        {"mean_jsd", divergence->mean_jsd}, {"mean_jsd_floor", divergence->mean_jsd_floor},
        {"pixels", divergence->pixels},     {"map", o.normal_divergence_map}};
  return report;
}

}  // namespace

Command RegisterRender(CLI::App& app) {
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("render", "Path-trace a scene, meshes and .svo files");
  sub->add_option("inputs", o->inputs,
                  "one scene (.json, .gltf, .glb), or meshes (as triangles) and .svo files")
      ->required();
  sub->add_option("-o,--output", o->output,
                  "linear image (.exr); an sRGB .png is written beside it")
      ->required();
  sub->add_option("--subdiv", o->subdiv,
                  "mesh inputs: subdivision level, or auto (default): micro-edges of about a "
                  "pixel at the mesh's nearest point, never finer than the mesh is")
      ->check(SubdivLevelValidator());
  sub->add_option("--spp", o->settings.spp, "samples per pixel (default 16)");
  sub->add_option("--bounces", o->settings.max_bounces, "indirect bounces (default 8)");
  AddSceneViewOptions(*sub, o->view);
  sub->add_option("--env-color", o->env_color,
                  "constant environment radiance r,g,b (default: the scene's, or 1,1,1)");
  sub->add_option("--env", o->env_map, "an HDR lat-long environment map (importance sampled)");
  sub->add_option("--env-intensity", o->env_intensity, "multiplies --env (default 1)");
  sub->add_option("--env-rotation", o->env_rotation, "turns --env about +Y, degrees");
  sub->add_option("--sun", o->sun,
                  "a distant sun: dx,dy,dz,r,g,b (direction towards it, irradiance)");
  sub->add_option("--seed", o->settings.seed, "sample sequence seed (default 0)");
  sub->add_flag("--no-lod", o->no_lod, "descend SVOs to their voxels (no footprint LOD)");
  sub->add_option("--threads", o->threads, "worker threads (default: all cores)");
  sub->add_option("--stats-json", o->stats_json,
                  "write rays, times, memory and LOD groups as JSON");
  sub->add_option("--memory-budget", o->memory_budget,
                  "a scene is refused at once, with the lambda that fits, when its triangles, "
                  "bakes and image would need more (default: the cgroup's limit, else "
                  "MemAvailable); K, M, G, T are powers of 1024");
  sub->add_option("--show-groups", o->show_groups,
                  "also write an image with each LOD group in its own colour, triangles grey");
  sub->add_option("--normal-divergence", o->normal_divergence,
                  "a ground-truth mesh: also measure, per pixel, the Jensen-Shannon divergence "
                  "of the normals the rays find in the inputs and in it (the paper's Figure 5)")
      ->check(CLI::ExistingFile);
  sub->add_option("--normal-divergence-map", o->normal_divergence_map,
                  "the divergence's heat map image (blue 0, green 0.5, red 1)");
  sub->add_option("--divergence-rays", o->divergence_rays,
                  "camera rays per pixel for --normal-divergence (default 512, the paper's)")
      ->check(CLI::Range(1, 65536));

  return {
      sub, [o]() -> int {
        const auto start = std::chrono::steady_clock::now();
        std::optional<oneapi::tbb::global_control> threads;
        if (o->threads > 0)
          threads.emplace(oneapi::tbb::global_control::max_allowed_parallelism,
                          static_cast<std::size_t>(o->threads));
        runtime::RenderSettings settings = o->settings;
        settings.footprint_lod = !o->no_lod;
        settings.width = o->view.width;
        settings.height = o->view.height;
        RenderArguments args;
        std::string problem = ArgumentProblem(*o, settings, &args);
        if (problem.empty()) problem = OutputsProblem(*o);
        if (!problem.empty()) {
          PrintError(problem.c_str());
          return kExitBadInput;
        }
        const bool is_scene = args.is_scene;
        const int subdiv_level = args.subdiv_level;
        const std::vector<float>& env = args.env;
        const std::vector<float>& sun = args.sun;
        Loaded loaded;
        std::optional<runtime::NormalDivergence> divergence;
        runtime::Camera camera;
        ProgressBar bar;
        try {
          if (is_scene) {
            loaded = LoadSceneInput(*o, settings, camera, bar);
          } else {
            loaded = LoadMeshInputs(*o, settings, subdiv_level, camera);
          }
          if (!o->normal_divergence.empty())
            divergence = MeasureDivergence(*o, *loaded.scene, camera, settings);
        } catch (const baker::InputError& e) {
          PrintError(e.what());
          return kExitBadInput;
        } catch (const format::FormatError& e) {
          PrintError(e.what());
          return kExitBadInput;
        } catch (const format::IoError& e) {
          // An unreadable .svo input is bad input; for a scene it is the bake cache failing.
          PrintError(e.what());
          return is_scene ? kExitIoError : kExitBadInput;
        }
        for (const std::string& w : loaded.warnings)
          std::fprintf(stderr, "svolod: warning: %s\n", w.c_str());

        runtime::Environment environment;
        try {
          environment = ChooseEnvironment(*o, env, loaded.environment);
        } catch (const std::runtime_error& e) {
          PrintError(e.what());
          return kExitBadInput;
        }
        const runtime::Sun sun_light = ChooseSun(sun, loaded.sun);
        const double load_s = Seconds(start);

        runtime::RenderStats stats;
        const runtime::Image image =
            runtime::RenderImage(*loaded.scene, camera, environment, sun_light, settings, &stats,
                                 [&](double f) { bar.Update("render", f); });
        bar.Finish();
        std::filesystem::path png = o->output;
        png.replace_extension(".png");
        // Every output is staged and renamed into place together at the end: a failure on any
        // leaves none of them.
        StagedOutputs outputs;
        try {
          // -o x.png: the PNG is the output, sRGB.
          if (png != std::filesystem::path(o->output))
            outputs.Stage(o->output, [&](const auto& path) { WriteLinearImage(path, image); });
          outputs.Stage(png, [&](const auto& path) { WriteSrgbImage(path, image); });
          if (!o->show_groups.empty())
            outputs.Stage(o->show_groups, [&](const auto& path) {
              WriteSrgbImage(path, runtime::RenderGroupView(*loaded.scene, camera, settings.width,
                                                            settings.height));
            });
          if (divergence && !o->normal_divergence_map.empty())
            outputs.Stage(o->normal_divergence_map, [&](const auto& path) {
              WriteSrgbImage(path, runtime::NormalDivergenceHeatMap(*divergence));
            });
        } catch (const format::IoError& e) {
          PrintError(e.what());
          return kExitIoError;
        }
        const runtime::SceneMemory memory = loaded.scene->memory();
        const json report = StatsJson(*o, settings, loaded, camera, image, stats, memory,
                                      divergence, png, load_s, Seconds(start));
        try {
          if (!o->stats_json.empty()) {
            const std::string text = report.dump(2) + "\n";
            outputs.Stage(o->stats_json,
                          [&](const auto& path) { format::WriteFileAtomically(path, text); });
          }
          outputs.Commit();
        } catch (const format::IoError& e) {
          PrintError(e.what());
          return kExitIoError;
        }
        if (is_scene)
          std::printf(
              "lod: lambda %g, %zu group(s) (%zu of them low-poly) replace %llu triangles (%llu "
              "rendered as triangles); %zu baked, %zu from the cache, %zu not baked (no memory "
              "to save), bake %.2f s\n",
              loaded.lod.lambda, loaded.lod.groups, loaded.lod.groups_lowpoly,
              static_cast<unsigned long long>(loaded.lod.triangles_replaced),
              static_cast<unsigned long long>(loaded.lod.triangles_rendered),
              loaded.lod.cache_misses, loaded.lod.cache_hits, loaded.lod.bakes_skipped,
              loaded.bake_s);
        std::printf("memory: geometry %.1f MiB (triangles %.1f, SVOs %.1f), materials %.2f MiB\n",
                    static_cast<double>(memory.triangle_bytes + memory.svo_bytes) / 1048576.0,
                    static_cast<double>(memory.triangle_bytes) / 1048576.0,
                    static_cast<double>(memory.svo_bytes) / 1048576.0,
                    static_cast<double>(memory.material_bytes) / 1048576.0);
        std::printf("rendered %s and %s: %dx%d, %d spp, %.3g rays in %.2f s (%.3g rays/s)\n",
                    o->output.c_str(), png.c_str(), image.width, image.height, settings.spp,
                    static_cast<double>(stats.rays), stats.render_s,
                    static_cast<double>(stats.rays) / std::max(stats.render_s, 1e-9));
        if (!o->show_groups.empty()) std::printf("groups: %s\n", o->show_groups.c_str());
        if (divergence)
          std::printf(
              "normal divergence: mean JSD %.4f against %s (floor %.4f), %zu pixels x %d rays\n",
              divergence->mean_jsd, o->normal_divergence.c_str(), divergence->mean_jsd_floor,
              divergence->pixels, o->divergence_rays);
        return kExitOk;
      }};
}

}  // namespace svolod::tools
