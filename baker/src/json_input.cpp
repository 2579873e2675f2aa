#include "svolod/baker/json_input.h"

#include <algorithm>
#include <fstream>
#include <iterator>

#include "svolod/baker/error.h"

namespace svolod::baker {

std::size_t JsonNestingDepth(std::string_view text) {
  std::size_t depth = 0, deepest = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\')
        ++i;  // the escaped character
      else if (c == '"')
        in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return deepest;
}

std::string ReadJsonFile(const std::filesystem::path& path) {
  std::error_code error;
  const auto status = std::filesystem::status(path, error);
  if (!std::filesystem::exists(status)) throw InputError(path.string() + ": no such file");
  if (!std::filesystem::is_regular_file(status))
    throw InputError(path.string() + ": not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open");
  std::string text{std::istreambuf_iterator<char>(in), {}};
  if (in.bad()) throw InputError(path.string() + ": read error");
  if (const std::size_t depth = JsonNestingDepth(text); depth > kMaxJsonDepth)
    throw InputError(path.string() + ": JSON nested " + std::to_string(depth) +
                     " levels deep, beyond the " + std::to_string(kMaxJsonDepth) +
                     " any real file needs");
  return text;
}

}  // namespace svolod::baker
