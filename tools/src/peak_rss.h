// The process's peak resident memory, for the summaries of `svolod bake` and `svolod render`: a
// farm job sizes its memory request from it.
#pragma once

#include <sys/resource.h>

#include <cstdint>

namespace svolod::tools {

// getrusage's high-water mark of the resident set, in bytes (Linux reports KiB).
inline std::uint64_t PeakRssBytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<std::uint64_t>(u.ru_maxrss) * 1024;
}

}  // namespace svolod::tools
