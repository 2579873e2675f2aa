// A command's outputs as one unit: each is written to a temporary beside it, and only when all
// are written are they renamed into place. A failure on any (an unwritable --stats-json, a PNG
// path that is a directory) leaves none of them, and none of the temporaries.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace svolod::tools {

class StagedOutputs {
 public:
  StagedOutputs() = default;
  ~StagedOutputs();  // removes the temporaries of a set that was not committed
  StagedOutputs(const StagedOutputs&) = delete;
  StagedOutputs& operator=(const StagedOutputs&) = delete;

  // Calls write(temporary) for `path`; the temporary keeps the extension (OpenImageIO picks the
  // format by it). Throws format::IoError naming `path` when the write fails.
  void Stage(const std::filesystem::path& path,
             const std::function<void(const std::filesystem::path&)>& write);
  // Renames every staged temporary into place. Throws format::IoError naming the first that
  // cannot be.
  void Commit();

 private:
  struct Entry {
    std::filesystem::path path, temporary;
    int slot;  // format::TrackTemporary's, for signals
  };
  std::vector<Entry> entries_;
};

}  // namespace svolod::tools
