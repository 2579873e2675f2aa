// The executables' memory policy (tools/src/mmap_threshold.cpp), linked into this test as into
// svolod and the benchmarks: what a bake's worker threads free leaves the process, whatever
// glibc's heuristics did before.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <thread>
#include <vector>

#include "support/process_memory.h"

namespace svolod {
namespace {

using test_support::ProcessStatusMiB;

#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__)
TEST(ExecutableMemory, ALargeBlockAWorkerThreadFreesLeavesTheProcess) {
  // Freeing a mapped 24 MiB block is what makes glibc's default raise its mmap threshold past
  // the next block, which then comes from the worker thread's arena and stays resident there
  // after it is freed (malloc_trim does not shrink that arena's top either).
  {
    std::vector<char> raise(std::size_t{24} << 20);
    std::memset(raise.data(), 1, raise.size());
  }
  const double before = ProcessStatusMiB("VmRSS");
  ASSERT_GT(before, 0);
  std::thread([] {
    std::vector<char> stage(std::size_t{12} << 20);
    std::memset(stage.data(), 1, stage.size());
  }).join();
  EXPECT_LT(ProcessStatusMiB("VmRSS") - before, 4.0) << "a freed 12 MiB block stayed resident";
}
#endif

}  // namespace
}  // namespace svolod
