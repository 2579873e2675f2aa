// What this process may allocate, for refusing work the machine cannot afford before starting it
// (a bake at a vres no memory holds, a render of an image larger than memory) rather than after
// minutes of work, or never (the kernel's OOM killer).
#pragma once

#include <cstdint>
#include <string>

namespace svolod::baker {

// The smallest of the process's cgroup memory limit (v2 memory.max, or v1
// memory.limit_in_bytes) and the machine's MemAvailable (/proc/meminfo); a large value when
// none can be read.
std::uint64_t AvailableMemoryBytes();

// getrusage's high-water mark of this process's resident set, in bytes: what `svolod bake --json`
// and a farm job report, and what a farm task's memory request is calibrated against.
std::uint64_t PeakRssBytes();

// Bytes as "1.2 GB", for messages.
std::string FormatBytes(std::uint64_t bytes);

}  // namespace svolod::baker
