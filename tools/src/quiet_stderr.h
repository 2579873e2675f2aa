// Libraries that print their errors themselves (libpng through OpenImageIO prints "libpng error:
// ..." lines) would break the one-line error contract: while a QuietStderr lives, the process's
// stderr goes to a temporary file, and what was printed is available as one line. For
// single-threaded stretches only (it swaps file descriptor 2 for the whole process).
#pragma once

#include <string>

namespace svolod::tools {

class QuietStderr {
 public:
  QuietStderr();
  ~QuietStderr();  // restores stderr
  QuietStderr(const QuietStderr&) = delete;
  QuietStderr& operator=(const QuietStderr&) = delete;
  // What was printed so far, folded onto one line ("" for nothing).
  std::string Captured() const;

 private:
  int saved_ = -1;    // the real stderr
  int capture_ = -1;  // the temporary file
};

}  // namespace svolod::tools
