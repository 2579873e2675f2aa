#include "staged_outputs.h"

#include <unistd.h>

#include "svolod/format/atomic_file.h"
#include "svolod/format/error.h"

namespace svolod::tools {

StagedOutputs::~StagedOutputs() {
  for (const Entry& e : entries_) {
    std::error_code error;
    std::filesystem::remove(e.temporary, error);
    format::UntrackTemporary(e.slot);
  }
}

void StagedOutputs::Stage(const std::filesystem::path& path,
                          const std::function<void(const std::filesystem::path&)>& write) {
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : ".";
  const std::filesystem::path temporary =
      dir / ("." + path.stem().string() + ".staged." + std::to_string(getpid()) + "." +
             std::to_string(entries_.size()) + path.extension().string());
  entries_.push_back({path, temporary, format::TrackTemporary(temporary)});
  try {
    write(temporary);
  } catch (const format::IoError& e) {
    // The message names the temporary; the user named the output.
    std::string message = e.what();
    const std::string t = temporary.string();
    for (auto at = message.find(t); at != std::string::npos; at = message.find(t))
      message.replace(at, t.size(), path.string());
    throw format::IoError(message);
  }
}

void StagedOutputs::Commit() {
  for (const Entry& e : entries_) {
    std::error_code error;
    std::filesystem::rename(e.temporary, e.path, error);
    if (error)
      throw format::IoError(e.path.string() + ": cannot rename the finished output into place (" +
                            error.message() + ")");
  }
  for (const Entry& e : entries_) format::UntrackTemporary(e.slot);
  entries_.clear();
}

}  // namespace svolod::tools
