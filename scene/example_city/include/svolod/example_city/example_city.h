// The built-in example scene: a procedural city in the scene format of scene/SCHEMA.md, written
// without any download, in the spirit of the paper's city (Prus et al. 2015, Figure 8). It is
// heavy on purpose (several million triangles once tessellated) and laid out so that
// view-dependent LOD matters: a street-level camera sees near objects large and distant blocks
// small, and buildings behind and beside the camera shadow and light the view under a low sun.
//
//   city -> block_<x>_<z> -> building_<k>                     unique cages, one OBJ each
//                         -> street_<side> -> light_<k>, tree_<k>, bench_<k>, car_<k>
//        -> traffic -> car_<k>                                shared, instanced car cages
//        -> streets (ground, markings), monument (a displaced rock up close)
//
// Usage:
//   svolod::example_city::ExampleCityOptions options;  // 4 x 6 blocks, seed 1
//   auto report = svolod::example_city::WriteExampleCity("out/city", options);
//   // then: svolod render out/city/city.json
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>

namespace svolod::example_city {

struct ExampleCityOptions {
  int blocks_x = 4, blocks_z = 6;  // city blocks along x and along the main street (z), >= 1
  // The whole city repeated as tiles_x by tiles_z tiles, side by side on their grounds: the tiles'
  // nodes instance the first tile's meshes, as a real city of repeated districts would, so the
  // files stay those of one tile however many triangles the scene holds. The camera stays in
  // the first tile, which the others surround.
  int tiles_x = 1, tiles_z = 1;
  std::uint64_t seed = 1;         // deterministic: same options -> byte-identical files
  int width = 960, height = 540;  // camera image size written into the scene, >= 1
};

struct ExampleCityReport {
  std::filesystem::path scene_file;  // <dir>/city.json
  std::size_t nodes = 0;             // every node of the hierarchy, groups included
  std::size_t mesh_files = 0;        // OBJ files under meshes/
  std::size_t instances = 0;         // nodes that instance a mesh
  std::size_t files_written = 0;     // files whose bytes changed (0 when re-run unchanged)
};

// Writes <dir>/city.json, <dir>/meshes/*.obj and <dir>/textures/*.png (creating the directories).
// Every file is written atomically (format::WriteFileAtomically) and only when its bytes differ
// from what is there, so re-running is idempotent and a content-addressed bake cache keeps
// hitting. Files of an earlier run with other options that this run does not write are left.
// Throws std::invalid_argument for options out of range and format::IoError when it cannot
// read or write a file.
ExampleCityReport WriteExampleCity(const std::filesystem::path& dir,
                                   const ExampleCityOptions& options);

}  // namespace svolod::example_city
