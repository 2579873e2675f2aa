// The size from which the executables treat an allocation as large (internal to tools/).
#pragma once

#include <cstddef>

namespace svolod::tools {

// Blocks of this size and more are mapped on their own (mmap_threshold.cpp) and advised onto
// huge pages (huge_page_new.cpp). One constant for both: the advice takes effect only on memory
// not yet touched, which a freshly mapped block is.
inline constexpr std::size_t kLargeBlockBytes = std::size_t{4} << 20;

}  // namespace svolod::tools
