// JSON inputs (scene files, material files, glTF) held to a nesting limit before any parser sees
// them: recursive parsers follow nesting until the stack runs out (a .gltf of 50,000 nested '['
// crashed tinygltf's), and no real file nests more than a few dozen levels.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

namespace svolod::baker {

inline constexpr std::size_t kMaxJsonDepth = 256;

// The deepest nesting of arrays and objects in `text`, brackets inside strings not counted.
std::size_t JsonNestingDepth(std::string_view text);

// A JSON file's text. Throws InputError naming the file when it is missing, not a regular file
// (a directory), unreadable, or nested deeper than kMaxJsonDepth.
std::string ReadJsonFile(const std::filesystem::path& path);

}  // namespace svolod::baker
