#include "quiet_stderr.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>

#include "svolod/format/error.h"

namespace svolod::tools {

QuietStderr::QuietStderr() {
  std::fflush(stderr);
  char name[] = "/tmp/svolod-stderr-XXXXXX";
  capture_ = mkstemp(name);
  if (capture_ < 0) return;
  unlink(name);  // gone when closed
  saved_ = dup(STDERR_FILENO);
  if (saved_ < 0 || dup2(capture_, STDERR_FILENO) < 0) {
    if (saved_ >= 0) close(saved_);
    close(capture_);
    saved_ = capture_ = -1;
  }
}

QuietStderr::~QuietStderr() {
  if (saved_ < 0) return;
  std::fflush(stderr);
  dup2(saved_, STDERR_FILENO);
  close(saved_);
  close(capture_);
}

std::string QuietStderr::Captured() const {
  if (capture_ < 0) return "";
  std::fflush(stderr);
  std::string text;
  char buffer[4096];
  for (off_t at = 0;;) {
    const ssize_t n = pread(capture_, buffer, sizeof buffer, at);
    if (n <= 0 || text.size() > 4096) break;
    text.append(buffer, static_cast<std::size_t>(n));
    at += n;
  }
  return format::OneLine(text);
}

}  // namespace svolod::tools
