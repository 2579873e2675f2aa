// svolod example-city DIR [--blocks-x N --blocks-z N --seed S --width W --height H]: writes the
// built-in procedural city (svolod/example_city/example_city.h) for `svolod render DIR/city.json`.
// Idempotent: files whose bytes would not change are left alone, so the bake cache keeps hitting.
#include <cstdio>
#include <stdexcept>
#include <string>

#include "commands.h"
#include "exit_codes.h"
#include "svolod/example_city/example_city.h"
#include "svolod/format/error.h"

namespace svolod::tools {

Command RegisterExampleCity(CLI::App& app) {
  struct Options {
    std::string dir, preset;
    example_city::ExampleCityOptions city;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("example-city", "Write the built-in procedural city scene");
  sub->add_option("dir", o->dir, "output directory (city.json, meshes/, textures/)")->required();
  sub->add_option("--blocks-x", o->city.blocks_x, "city blocks across the street (default 4)");
  sub->add_option("--blocks-z", o->city.blocks_z, "city blocks along the street (default 6)");
  sub->add_option("--tiles-x", o->city.tiles_x,
                  "the city repeated this many times across, instanced (default 1)");
  sub->add_option("--tiles-z", o->city.tiles_z,
                  "the city repeated this many times along the street, instanced (default 1)");
  sub->add_option("--preset", o->preset,
                  "large: 24 x 20 blocks (over 100M triangles at lambda 0); huge: that city "
                  "tiled 3 x 3, instanced (over 1 billion); over --blocks and --tiles")
      ->check(CLI::IsMember({"large", "huge"}));
  sub->add_option("--seed", o->city.seed, "generator seed (default 1)");
  sub->add_option("--width", o->city.width, "camera image width (default 960)");
  sub->add_option("--height", o->city.height, "camera image height (default 540)");
  return {
      sub, [o]() -> int {
        if (!o->preset.empty()) {
          o->city.blocks_x = 24, o->city.blocks_z = 20;
          o->city.tiles_x = o->city.tiles_z = o->preset == "huge" ? 3 : 1;
        }
        try {
          const example_city::ExampleCityReport r = example_city::WriteExampleCity(o->dir, o->city);
          std::printf("wrote %s: %zu nodes, %zu instances, %zu mesh files (%zu changed)\n",
                      r.scene_file.c_str(), r.nodes, r.instances, r.mesh_files, r.files_written);
        } catch (const std::invalid_argument& e) {
          PrintError(e.what());
          return kExitBadInput;
        } catch (const format::IoError& e) {
          PrintError(e.what());
          return kExitIoError;
        }
        return kExitOk;
      }};
}

}  // namespace svolod::tools
