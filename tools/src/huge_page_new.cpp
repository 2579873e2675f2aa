// Global operator new for the svolod executables: large blocks are advised onto transparent huge
// pages. A bake fills arrays of hundreds of megabytes (tessellated meshes, samples, sort keys)
// once each, and with 4 KiB pages every first touch is a page fault: on a virtual machine a
// third of the tessellation and filter stages at vres 1024. Debian (like most distributions)
// ships THP in "madvise" mode, where only advised memory gets huge pages, and glibc advises its
// own blocks only when GLIBC_TUNABLES=glibc.malloc.hugetlb=1 is set before the process starts,
// which a farm job cannot be relied on to do. This does the same for operator new's large
// blocks (bench_bake measures what it saves).
//
// Linked into executables only (never into a library a renderer embeds: replacing operator new
// is the program's choice). libstdc++'s array, nothrow and sized forms all forward here, and
// its operator delete is free(), which releases what malloc gave.
#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>

#include "large_block.h"

#if defined(__linux__) && !defined(__SANITIZE_ADDRESS__)
#include <sys/mman.h>

namespace {

constexpr std::size_t kHugePage = std::size_t{2} << 20;
// Below this a block is likely carved from heap pages already faulted in. From it up, every
// block is freshly mapped (large_block.h), so advice given before the first touch takes effect;
// the block holds at least one whole huge page.
constexpr std::size_t kAdviseFrom = svolod::tools::kLargeBlockBytes;
static_assert(kAdviseFrom >= 2 * kHugePage);

// Advises the whole huge pages inside [p, p + size): a range of only this block.
void AdviseHugePages(void* p, std::size_t size) {
  const auto begin = reinterpret_cast<std::uintptr_t>(p);
  const std::uintptr_t first = (begin + kHugePage - 1) & ~(kHugePage - 1);
  const std::uintptr_t last = (begin + size) & ~(kHugePage - 1);
  // Advice only: where the kernel has THP off or refuses, the block keeps small pages, and
  // operator new leaves errno as malloc left it.
  if (last > first) {
    const int saved_errno = errno;
    madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
    errno = saved_errno;
  }
}

}  // namespace

void* operator new(std::size_t size) {
  for (;;) {
    if (void* p = std::malloc(size ? size : 1)) {
      if (size >= kAdviseFrom) AdviseHugePages(p, size);
      return p;
    }
    // As the standard's operator new: the new-handler may free memory, else bad_alloc.
    const std::new_handler handler = std::get_new_handler();
    if (!handler) throw std::bad_alloc();
    handler();
  }
}

void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
#endif
