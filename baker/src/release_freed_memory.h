// ReleaseFreedMemory: the heap's free pages back to the system (internal to the baker).
#pragma once

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <atomic>

namespace svolod::baker {

// Between the stages of a bake, and between the BVH parts of one sampling stage. Each stage's
// TBB threads allocate from their own malloc arenas, and glibc keeps what a stage frees
// resident in them, so without this the peak of a bake was the sum of its stages' peaks rather
// than the largest, and a sampling stage in BVH parts grew by a part's BVH with each part.
// Not while a KeepFreedMemory lives (memory_budget.h), within a stage either: a scene's group
// bakes are small, so keeping their freed pages for the next group costs the peak little and
// saves the page faults of taking them back.
extern std::atomic<int> keep_freed_memory;

inline void ReleaseFreedMemory() {
#if defined(__GLIBC__)
  if (keep_freed_memory.load(std::memory_order_relaxed) == 0) malloc_trim(0);
#endif
}

}  // namespace svolod::baker
