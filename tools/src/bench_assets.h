// The built-in assets of `svolod bench`: procedural, written in seconds, no downloads, one per
// case where LOD methods are known to differ (the evaluation and LOD-value issues): a smooth
// closed surface, a displaced subdivision cage, a many-part assembly, a plant of thin leaf
// sheets, and wires thinner than a voxel.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace svolod::tools {

struct BenchAsset {
  std::string name;
  std::filesystem::path mesh;  // a mesh file the importers read
};

// Writes the assets into `dir` (OBJ, MTL and a height map); `quick` makes them smaller.
std::vector<BenchAsset> WriteBuiltinBenchAssets(const std::filesystem::path& dir, bool quick);

}  // namespace svolod::tools
