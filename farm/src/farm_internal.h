// What the farm's job runner, status reader and engines share.
#pragma once

#include <filesystem>
#include <string>

namespace svolod::farm {

// Now, as "2026-12-17T07:32:17Z", for the logs.
std::string UtcNow();

// This machine's name, as the logs record it and the status compares it ("" when unknown).
std::string HostName();

// A file appended to with one write a line (O_APPEND): two writers on two hosts interleave whole
// lines, never parts of them.
class LineAppender {
 public:
  explicit LineAppender(const std::filesystem::path& path);
  ~LineAppender();
  LineAppender(const LineAppender&) = delete;
  LineAppender& operator=(const LineAppender&) = delete;
  bool ok() const { return fd_ >= 0; }
  // Appends `line` and a newline; false, and the file closed, when the write fails.
  bool Append(const std::string& line);

 private:
  int fd_ = -1;
};

}  // namespace svolod::farm
