#include "scene_view.h"

#include <algorithm>
#include <sstream>

#include "svolod/baker/error.h"
#include "svolod/baker/sample.h"

namespace svolod::tools {

void AddSceneViewOptions(CLI::App& sub, SceneViewOptions& o) {
  sub.add_option("--width", o.width, "image width (default 640)")->each([&o](const std::string&) {
    o.width_given = true;
  });
  sub.add_option("--height", o.height, "image height (default 480)")
      ->each([&o](const std::string&) { o.height_given = true; });
  sub.add_option("--camera", o.camera,
                 "eye,target,up,fov: ten numbers (default: the scene's, or frame the input)");
  sub.add_option("--camera-node", o.camera_node,
                 "a glTF scene's camera: a node's name, or an index into its cameras array "
                 "(default: the first camera node)");
  sub.add_option("--aperture", o.aperture, "thin-lens radius in scene units (0: pinhole)");
  sub.add_option("--focus-distance", o.focus_distance,
                 "distance to the plane in focus (default: eye to target)");
  // Scene LOD (the paper's Section 4).
  sub.add_option("--lambda", o.lambda,
                 "LOD tolerance, voxel extent in pixels (default: the scene's, or 1; 0 renders "
                 "everything as triangles, the ground truth)");
  sub.add_option("--offscreen-multiplier", o.offscreen_multiplier,
                 "multiplies lambda outside the view frustum (default 4)");
  sub.add_option("--vmax", o.vmax, "largest SVO resolution (default 256)");
  sub.add_option("--max-svo-fraction", o.max_svo_fraction,
                 "a group renders as its SVO only when that takes at most this fraction of its "
                 "triangles' memory (default: the scene's, or 0.5; 1: only smaller)");
  sub.add_flag("--hybrid", o.hybrid,
               "a group may also render as a meshoptimizer low-poly of its triangles, where that "
               "takes less memory than its SVO within --lowpoly-error (default: SVO or triangles, "
               "as the paper's)");
  sub.add_option("--lowpoly-error", o.lowpoly_error,
                 "hybrid selection: a group's low-poly may deviate by this many of its voxel "
                 "extents (meshoptimizer's error estimate; default 0.25)");
  sub.add_option("--cache", o.cache,
                 "bake cache directory (default $SVOLOD_CACHE, $XDG_CACHE_HOME/svolod or "
                 "~/.cache/svolod)");
  sub.add_option("--distribution", o.distribution,
                 "normal distribution of group bakes: vmf, ellipse or gauss (default vmf)");
  sub.add_option("--sampling", o.sampling,
                 "group bakes: first-hit (the paper, default) or all-hits (surfaces no axis "
                 "sees first, such as the ground under an overhang)")
      ->check(CLI::IsMember({"first-hit", "all-hits"}));
}

std::string SceneViewProblem(const SceneViewOptions& o) {
  if (o.width <= 0 || o.height <= 0) return "--width and --height must be positive";
  if ((o.lambda && !(*o.lambda >= 0)) || (o.vmax && !(*o.vmax >= 1)) ||
      (o.offscreen_multiplier && !(*o.offscreen_multiplier >= 1)) ||
      (o.max_svo_fraction && !(*o.max_svo_fraction > 0)) ||
      (o.lowpoly_error && !(*o.lowpoly_error > 0 && *o.lowpoly_error < 1e6)))
    return "--lambda must be >= 0, --vmax >= 1, --offscreen-multiplier >= 1, "
           "--max-svo-fraction > 0, --lowpoly-error > 0";
  if (o.vmax && !(*o.vmax <= 65536)) return "--vmax must be at most 65536 (as a scene's lod.vmax)";
  if (o.lowpoly_error && !o.hybrid) return "--lowpoly-error needs --hybrid";
  if (!o.camera.empty() && !ParseFloats(o.camera, 10)) return "--camera needs ten numbers";
  format::Distribution d;
  if (!format::ParseDistribution(o.distribution, &d))
    return "--distribution must be vmf, ellipse or gauss, not '" + o.distribution + "'";
  return "";
}

std::optional<std::vector<float>> ParseFloats(const std::string& text, std::size_t count) {
  std::vector<float> values;
  std::stringstream s(text);
  std::string item;
  while (std::getline(s, item, ',')) {
    try {
      std::size_t used = 0;
      values.push_back(std::stof(item, &used));
      if (used != item.size()) return std::nullopt;
    } catch (const std::exception&) {
      return std::nullopt;
    }
  }
  if (values.size() != count) return std::nullopt;
  return values;
}

runtime::Camera ChooseCamera(const SceneViewOptions& o, const std::optional<scene::CameraSpec>& own,
                             Vec3f lo, Vec3f hi) {
  runtime::Camera camera = runtime::FrameBounds(lo, hi);
  if (own) camera = own->camera;
  if (const auto c = ParseFloats(o.camera, 10)) {
    camera.eye = {(*c)[0], (*c)[1], (*c)[2]}, camera.target = {(*c)[3], (*c)[4], (*c)[5]};
    camera.up = {(*c)[6], (*c)[7], (*c)[8]}, camera.vertical_fov_degrees = (*c)[9];
  }
  if (o.aperture >= 0) camera.aperture_radius = o.aperture;
  if (o.focus_distance >= 0) camera.focus_distance = o.focus_distance;
  return camera;
}

void CheckCamera(const runtime::Camera& camera, const std::string& where) {
  if (const std::string problem = runtime::CameraProblem(camera); !problem.empty())
    throw baker::InputError(where + ": " + problem);
}

SceneView ResolveSceneView(const SceneViewOptions& o, scene::Scene& s, const std::string& input) {
  SceneView view;
  if (!o.camera_node.empty()) {
    const scene::NamedCamera& c = scene::FindCamera(s, o.camera_node);
    s.camera = c.spec;
    view.camera_source = {{"node", c.node_name}, {"camera", c.camera}, {"name", c.camera_name}};
  } else if (!s.cameras.empty()) {
    const scene::NamedCamera& c = s.cameras.front();
    view.camera_source = {{"node", c.node_name}, {"camera", c.camera}, {"name", c.camera_name}};
    if (s.cameras.size() > 1) {
      std::string list;
      for (const scene::NamedCamera& n : s.cameras)
        list += (list.empty() ? "'" : ", '") + n.node_name + "' (" + std::to_string(n.camera) + ")";
      s.warnings.push_back(input + ": " + std::to_string(s.cameras.size()) +
                           " cameras, rendering the first, '" + c.node_name +
                           "' (--camera-node NAME|INDEX picks another): " + list);
    }
  } else if (s.camera) {
    view.camera_source = "scene";
  }
  if (!o.camera.empty()) view.camera_source = "--camera";
  scene::PrepareOptions& prepare = view.prepare;
  prepare.width = o.width;
  prepare.height = o.height;
  if (s.camera) {
    if (!o.width_given && s.camera->width > 0) prepare.width = s.camera->width;
    if (!o.height_given && s.camera->height > 0) prepare.height = s.camera->height;
  }
  // The scene's bounds, to frame a camera when neither the scene nor --camera gives one.
  double lo[3] = {1e30, 1e30, 1e30}, hi[3] = {-1e30, -1e30, -1e30};
  for (const scene::Instance& i : scene::FlattenInstances(s))
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], i.world_bounds.min[a]);
      hi[a] = std::max(hi[a], i.world_bounds.max[a]);
    }
  if (!(lo[0] <= hi[0])) throw baker::InputError(input + ": the scene instances no mesh");
  const auto vec = [](const double* v) {
    return Vec3f{static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])};
  };
  prepare.camera = ChooseCamera(o, s.camera, vec(lo), vec(hi));
  CheckCamera(prepare.camera, o.camera.empty() ? input + ": camera" : "--camera");

  prepare.lod.lambda = o.lambda.value_or(s.lod.lambda);
  prepare.lod.vmax = o.vmax.value_or(s.lod.vmax);
  prepare.lod.offscreen_multiplier = o.offscreen_multiplier.value_or(s.lod.offscreen_multiplier);
  prepare.max_svo_fraction = o.max_svo_fraction.value_or(s.lod.max_svo_fraction);
  prepare.hybrid = o.hybrid;
  prepare.lowpoly_voxel_error = o.lowpoly_error.value_or(scene::kDefaultLowpolyVoxelError);
  prepare.cache_dir = o.cache;
  baker::ParseSamplingMode(o.sampling, &prepare.bake.sampling);           // checked by CLI11
  format::ParseDistribution(o.distribution, &prepare.bake.distribution);  // SceneViewProblem
  return view;
}

}  // namespace svolod::tools
