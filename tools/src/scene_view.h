// The options that say what a scene's LOD is selected for: the camera, the image size and the
// LOD parameters of the paper's Section 4. `render` and `farm plan` take the same options and
// resolve them with the same code, so that a farm bakes exactly the groups (and cache keys) that
// a render of that view looks for.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "svolod/runtime/path_tracer.h"
#include "svolod/scene/prepare.h"
#include "svolod/scene/scene.h"

namespace svolod::tools {

struct SceneViewOptions {
  std::string camera, camera_node;
  float aperture = -1, focus_distance = -1;
  int width = 640, height = 480;
  bool width_given = false, height_given = false;  // else a scene camera's own size wins
  std::optional<double> lambda, offscreen_multiplier, vmax, max_svo_fraction;
  bool hybrid = false;
  std::optional<double> lowpoly_error;  // PrepareOptions::lowpoly_voxel_error
  std::string cache;
  std::string distribution = "vmf";
  std::string sampling = "first-hit";
};

// Adds --width --height --camera --camera-node --aperture --focus-distance --lambda
// --offscreen-multiplier --vmax --max-svo-fraction --hybrid --lowpoly-error --cache
// --distribution --sampling. `o` must outlive the parse.
void AddSceneViewOptions(CLI::App& sub, SceneViewOptions& o);

// What is wrong with the values (one line naming the options), or empty.
std::string SceneViewProblem(const SceneViewOptions& o);

// "a,b,c,..." into exactly `count` floats, or nullopt.
std::optional<std::vector<float>> ParseFloats(const std::string& text, std::size_t count);

// The camera: --camera (ten numbers, already checked), else the scene's, else one framing the
// bounds; the lens from the command line over the scene's.
runtime::Camera ChooseCamera(const SceneViewOptions& o, const std::optional<scene::CameraSpec>& own,
                             Vec3f lo, Vec3f hi);

// Throws InputError "<where>: <problem>" for a camera the tracer cannot use.
void CheckCamera(const runtime::Camera& camera, const std::string& where);

struct SceneView {
  scene::PrepareOptions prepare;  // camera, width, height, lod, bake, max_svo_fraction, cache
  nlohmann::json camera_source = "framed";  // where the camera came from, for a stats JSON
};

// Resolves the options against a loaded scene, as a render does: the camera node (a warning in
// `s.warnings` when the scene has several), the scene camera's size unless --width/--height, the
// scene's LOD defaults under the options. Sets s.camera to the one chosen. Throws InputError
// naming `input` for a scene with nothing in it or a camera that cannot be used.
SceneView ResolveSceneView(const SceneViewOptions& o, scene::Scene& s, const std::string& input);

}  // namespace svolod::tools
