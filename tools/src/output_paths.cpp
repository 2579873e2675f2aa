#include "output_paths.h"

namespace svolod::tools {

namespace {

// The same file: equivalent when both exist, else the same normalized absolute path.
bool SameFile(const std::filesystem::path& a, const std::filesystem::path& b) {
  std::error_code error;
  if (std::filesystem::exists(a, error) && std::filesystem::exists(b, error))
    return std::filesystem::equivalent(a, b, error);
  return std::filesystem::absolute(a, error).lexically_normal() ==
         std::filesystem::absolute(b, error).lexically_normal();
}

}  // namespace

std::string OutputProblem(const std::filesystem::path& output,
                          const std::vector<std::filesystem::path>& inputs,
                          const std::vector<std::filesystem::path>& others) {
  for (const std::filesystem::path& input : inputs)
    if (!input.empty() && SameFile(output, input))
      return output.string() + ": is the input " + input.string() + "; refusing to overwrite it";
  for (const std::filesystem::path& other : others)
    if (!other.empty() && SameFile(output, other))
      return output.string() + ": named for two outputs of this command";
  std::error_code error;
  const auto status = std::filesystem::symlink_status(output, error);
  if (!error && std::filesystem::exists(status) && !std::filesystem::is_regular_file(status) &&
      !std::filesystem::is_symlink(status))
    return output.string() + ": exists and is not a regular file; refusing to replace it";
  if (std::filesystem::is_symlink(status) && std::filesystem::exists(output, error) &&
      !std::filesystem::is_regular_file(output, error))
    return output.string() +
           ": links to something that is not a regular file; refusing to replace it";
  return "";
}

}  // namespace svolod::tools
