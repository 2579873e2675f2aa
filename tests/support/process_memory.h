// The process's memory as Linux reports it, for the tests and benchmarks that measure it.
#pragma once

#include <string>

namespace svolod::test_support {

// A field of /proc/self/status in MiB ("VmRSS": resident now; "VmHWM": the high-water mark,
// since the last reset through /proc/self/clear_refs); getrusage's peak, which never resets,
// where /proc has no such field.
double ProcessStatusMiB(const std::string& field);

}  // namespace svolod::test_support
