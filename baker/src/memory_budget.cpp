#include "svolod/baker/memory_budget.h"

#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <limits>
#include <string>

namespace svolod::baker {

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

// The process's cgroup v2 directory ("0::/user.slice/..."), or "" without one.
std::string CgroupV2Dir() {
  std::ifstream in("/proc/self/cgroup");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("0::", 0) == 0) return "/sys/fs/cgroup" + line.substr(3);
  return "";
}

}  // namespace

std::uint64_t AvailableMemoryBytes() {
  std::uint64_t available = std::numeric_limits<std::uint64_t>::max();
  if (const std::string dir = CgroupV2Dir(); !dir.empty())
    available = std::min(available, ReadLimit(dir + "/memory.max"));
  available = std::min(available, ReadLimit("/sys/fs/cgroup/memory/memory.limit_in_bytes"));
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  unsigned long long kib = 0;
  std::string unit;
  while (meminfo >> key >> kib >> unit)
    if (key == "MemAvailable:") available = std::min<std::uint64_t>(available, kib * 1024ull);
  return available;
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
