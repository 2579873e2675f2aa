// glibc's mmap threshold for the svolod executables, fixed at 4 MiB (large_block.h): every block
// that large is mapped on its own and unmapped when freed. By default glibc raises the threshold
// (up to 32 MiB) each time it frees a mapped block, so a bake's later large arrays come from the
// malloc arenas instead, and freed memory at the top of a TBB thread's arena stays resident:
// malloc_trim does not shrink those arenas' tops, and they trim themselves only past a threshold
// raised alongside. Arrays a stage freed then stood under the next stage's peak: the sampling
// stage's chunks were still resident when the filter started (bench_bake's memory budgets).
//
// Linked into executables only, as huge_page_new.cpp: a process's malloc policy is the program's
// choice, not an embedded library's. A fixed threshold costs a fresh mapping per large block,
// whose first touches fault; huge_page_new.cpp advises those blocks onto huge pages.
#include <cstdlib>  // defines __GLIBC__ on glibc, which the test below needs

#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__)
#include <malloc.h>

#include "large_block.h"

namespace {

[[gnu::constructor]] void FixMmapThreshold() {
  mallopt(M_MMAP_THRESHOLD, static_cast<int>(svolod::tools::kLargeBlockBytes));
}

}  // namespace
#endif
