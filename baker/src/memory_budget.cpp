#include "svolod/baker/memory_budget.h"

#include <sys/resource.h>
#include <unistd.h>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <limits>
#include <string>

namespace svolod::baker {

namespace {

std::atomic<int> keep_freed_memory{0};

}  // namespace

KeepFreedMemory::KeepFreedMemory() {
  ++keep_freed_memory;
}
KeepFreedMemory::~KeepFreedMemory() {
  --keep_freed_memory;
}

void ReleaseFreedMemory() {
#if defined(__GLIBC__)
  if (keep_freed_memory.load(std::memory_order_relaxed) == 0) malloc_trim(0);
#endif
}

namespace {

// The first line of a file as a byte count, or nullopt ("max", missing, unreadable).
std::uint64_t ReadLimit(const std::string& path) {
  std::ifstream in(path);
  std::string text;
  if (!(in >> text)) return std::numeric_limits<std::uint64_t>::max();
  try {
    std::size_t used = 0;
    const unsigned long long value = std::stoull(text, &used);
    return used == text.size() ? value : std::numeric_limits<std::uint64_t>::max();
  } catch (const std::exception&) {
    return std::numeric_limits<std::uint64_t>::max();
  }
}

// The smallest `file` from `dir` up to `root`: a cgroup's memory is limited by its ancestors too.
std::uint64_t SmallestLimitUpTo(std::string dir, const std::string& root, const char* file) {
  std::uint64_t limit = std::numeric_limits<std::uint64_t>::max();
  while (dir.size() >= root.size()) {
    limit = std::min(limit, ReadLimit(dir + "/" + file));
    const std::size_t slash = dir.rfind('/');
    if (slash == std::string::npos || slash < root.size()) break;
    dir.resize(slash);
  }
  return std::min(limit, ReadLimit(root + "/" + file));
}

}  // namespace

std::uint64_t CgroupMemoryLimitBytes() {
  std::uint64_t limit = std::numeric_limits<std::uint64_t>::max();
  // "0::/path" for v2; "N:memory:/path" (or "N:...,memory,...:/path") for v1.
  std::ifstream in("/proc/self/cgroup");
  std::string line;
  while (std::getline(in, line)) {
    const std::size_t a = line.find(':'), b = line.find(':', a + 1);
    if (a == std::string::npos || b == std::string::npos) continue;
    const std::string controllers = "," + line.substr(a + 1, b - a - 1) + ",";
    const std::string path = line.substr(b + 1) == "/" ? "" : line.substr(b + 1);
    if (line.rfind("0::", 0) == 0)
      limit = std::min(limit,
                       SmallestLimitUpTo("/sys/fs/cgroup" + path, "/sys/fs/cgroup", "memory.max"));
    else if (controllers.find(",memory,") != std::string::npos)
      limit = std::min(limit, SmallestLimitUpTo("/sys/fs/cgroup/memory" + path,
                                                "/sys/fs/cgroup/memory", "memory.limit_in_bytes"));
  }
  return limit;
}

std::uint64_t MemAvailableBytes() {
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  unsigned long long kib = 0;
  std::string unit;
  while (meminfo >> key >> kib >> unit)
    if (key == "MemAvailable:") return kib * 1024ull;
  return std::numeric_limits<std::uint64_t>::max();
}

std::uint64_t AvailableMemoryBytes() {
  return std::min(CgroupMemoryLimitBytes(), MemAvailableBytes());
}

std::uint64_t CurrentRssBytes() {
  std::ifstream statm("/proc/self/statm");
  unsigned long long pages = 0, resident = 0;
  if (!(statm >> pages >> resident)) return 0;
  return resident * static_cast<std::uint64_t>(sysconf(_SC_PAGESIZE));
}

std::string FormatBytes(std::uint64_t bytes) {
  char text[32];
  const double b = static_cast<double>(bytes);
  if (b >= 1e12)
    std::snprintf(text, sizeof text, "%.3g TB", b / 1e12);
  else if (b >= 1e9)
    std::snprintf(text, sizeof text, "%.3g GB", b / 1e9);
  else
    std::snprintf(text, sizeof text, "%.3g MB", b / 1e6);
  return text;
}

std::uint64_t PeakRssBytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<std::uint64_t>(u.ru_maxrss) * 1024;  // Linux reports KiB
}

}  // namespace svolod::baker
