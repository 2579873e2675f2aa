// Output paths checked before any work: a command never overwrites one of its own inputs, and
// never replaces what is not a regular file (its atomic rename would put a regular file in place
// of a device node such as /dev/null, or fail on a directory after the work is done).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace svolod::tools {

// The problem with writing `output`, as one line naming it, or "" when there is none: it is the
// same file as one of `inputs` (through any path or link), it exists and is not a regular file,
// or it is the same file as another of `others` (outputs of the same command).
std::string OutputProblem(const std::filesystem::path& output,
                          const std::vector<std::filesystem::path>& inputs,
                          const std::vector<std::filesystem::path>& others = {});

}  // namespace svolod::tools
