// What this process may allocate, for refusing work the machine cannot afford before starting it
// (a bake at a vres no memory holds, a render of an image larger than memory) rather than after
// minutes of work, or never (the kernel's OOM killer).
#pragma once

#include <cstdint>
#include <string>

namespace svolod::baker {

// The smallest of the process's cgroup memory limit (CgroupMemoryLimitBytes) and the machine's
// MemAvailable (/proc/meminfo); a large value when none can be read.
std::uint64_t AvailableMemoryBytes();

// The smallest memory limit of the cgroups the process is in, its own and every ancestor's (v2
// memory.max, v1 memory.limit_in_bytes); UINT64_MAX when there is none.
std::uint64_t CgroupMemoryLimitBytes();

// /proc/meminfo's MemAvailable; UINT64_MAX when it cannot be read.
std::uint64_t MemAvailableBytes();

// The process's resident set now (/proc/self/statm); 0 when it cannot be read.
std::uint64_t CurrentRssBytes();

// getrusage's high-water mark of this process's resident set, in bytes: what `svolod bake --json`
// and a farm job report, and what a farm task's memory request is calibrated against.
std::uint64_t PeakRssBytes();

// Bytes as "1.2 GB", for messages.
std::string FormatBytes(std::uint64_t bytes);

// While one lives (in any thread), the baker keeps the memory its stages free for its next
// allocations instead of handing the heap's free pages back between stages (malloc_trim). For
// many small bakes in one process, as a scene's groups: each trim madvised pages away that the
// next group faulted back in, which cost the example city's cold lazy bake a fifth of its time.
// A single bake keeps the trims, which hold its peak to its largest stage.
class KeepFreedMemory {
 public:
  KeepFreedMemory();
  ~KeepFreedMemory();
  KeepFreedMemory(const KeepFreedMemory&) = delete;
  KeepFreedMemory& operator=(const KeepFreedMemory&) = delete;
};

// The heap's free pages back to the system (glibc's malloc_trim), unless a KeepFreedMemory lives.
// Between the stages of a bake, and between the BVH parts of one sampling stage: each stage's TBB
// threads allocate from their own malloc arenas, and glibc keeps what a stage frees resident in
// them, so without this the peak of a bake was the sum of its stages' peaks rather than the
// largest, and a sampling stage in BVH parts grew by a part's BVH with each part. And after a
// scene drops cages it loaded on demand.
void ReleaseFreedMemory();

}  // namespace svolod::baker
