#include "farm_internal.h"

#include <fcntl.h>
#include <unistd.h>

#include <ctime>

namespace svolod::farm {

std::string UtcNow() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

std::string HostName() {
  char name[256] = {};
  if (gethostname(name, sizeof name - 1) != 0) return "";
  return name;
}

LineAppender::LineAppender(const std::filesystem::path& path)
    : fd_(open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0666)) {}

LineAppender::~LineAppender() {
  if (fd_ >= 0) close(fd_);
}

bool LineAppender::Append(const std::string& line) {
  if (fd_ < 0) return false;
  const std::string text = line + "\n";
  if (write(fd_, text.data(), text.size()) == static_cast<ssize_t>(text.size())) return true;
  close(fd_);
  fd_ = -1;
  return false;
}

}  // namespace svolod::farm
