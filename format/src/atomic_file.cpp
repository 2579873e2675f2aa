#include "svolod/format/atomic_file.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <set>
#include <string>

#include "svolod/format/error.h"

namespace svolod::format {

namespace {

[[noreturn]] void Throw(const std::filesystem::path& path, const std::string& what, int err) {
  throw IoError(path.string() + ": " + what + ": " + std::strerror(err));
}

// The tracked temporaries: fixed storage, so that a signal handler reads them without
// allocating. A slot is free (0), being filled (1) or holds a path (2).
constexpr int kTrackedSlots = 64;
constexpr std::size_t kTrackedPathBytes = 4096;
std::atomic<int> slot_state[kTrackedSlots];
char slot_path[kTrackedSlots][kTrackedPathBytes];

void RemoveTrackedAndReraise(int signal) {
  for (int i = 0; i < kTrackedSlots; ++i)
    if (slot_state[i].load() == 2) unlink(slot_path[i]);
  std::signal(signal, SIG_DFL);
  raise(signal);
}

std::string HostName() {
  char host[256] = {};
  if (gethostname(host, sizeof host - 1) != 0 || !*host) return "host";
  for (char& c : host)
    if (c == '.' || c == '/') c = '_';
  return host;
}

// RemoveStaleTemporaries once per directory and process, so that a directory of many outputs
// (a bake cache) is listed once, not at every write.
void RemoveStaleTemporariesOnce(const std::filesystem::path& dir) {
  static std::mutex mutex;
  static std::set<std::string> cleaned;
  std::error_code error;
  {
    const std::lock_guard<std::mutex> lock(mutex);
    if (!cleaned.insert(std::filesystem::absolute(dir, error).lexically_normal().string()).second)
      return;
  }
  RemoveStaleTemporaries(dir);
}

}  // namespace

std::size_t RemoveStaleTemporaries(const std::filesystem::path& dir, bool dry_run) {
  std::error_code error;
  std::size_t removed = 0;
  const std::string marker = ".tmp." + HostName() + ".";
  for (const auto& entry : std::filesystem::directory_iterator(dir, error)) {
    const std::string name = entry.path().filename().string();
    const auto at = name.rfind(marker);
    if (name.empty() || name[0] != '.' || at == std::string::npos) continue;
    const std::string rest = name.substr(at + marker.size());  // PID.XXXXXX
    const auto dot = rest.find('.');
    if (dot == std::string::npos) continue;
    char* end = nullptr;
    const long pid = std::strtol(rest.c_str(), &end, 10);
    if (end != rest.c_str() + dot || pid <= 0) continue;
    if (kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH &&
        (dry_run || std::filesystem::remove(entry.path(), error)))
      ++removed;
  }
  return removed;
}

int TrackTemporary(const std::filesystem::path& temporary) {
  const std::string p = temporary.string();
  if (p.size() >= kTrackedPathBytes) return -1;
  for (int i = 0; i < kTrackedSlots; ++i) {
    int expected = 0;
    if (!slot_state[i].compare_exchange_strong(expected, 1)) continue;
    std::memcpy(slot_path[i], p.c_str(), p.size() + 1);
    slot_state[i].store(2);
    return i;
  }
  return -1;
}

void UntrackTemporary(int slot) {
  if (slot >= 0 && slot < kTrackedSlots) slot_state[slot].store(0);
}

void RemoveTemporariesOnSignals() {
  for (const int signal : {SIGINT, SIGTERM, SIGHUP}) std::signal(signal, RemoveTrackedAndReraise);
}

void WriteFileAtomically(const std::filesystem::path& path, std::span<const std::byte> bytes,
                         const std::function<void()>& before_rename, Durability durability) {
  const bool durable = durability == Durability::kDurable;
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : ".";
  const std::string prefix = "." + path.filename().string() + ".tmp." + HostName() + ".";
  RemoveStaleTemporariesOnce(dir);
  std::string tmpl = (dir / (prefix + std::to_string(getpid()) + ".XXXXXX")).string();
  const int fd = mkstemp(tmpl.data());
  if (fd < 0) Throw(path, "cannot create a temporary file in " + dir.string(), errno);
  const int slot = TrackTemporary(tmpl);
  struct Untrack {
    int slot;
    ~Untrack() { UntrackTemporary(slot); }
  } untrack{slot};
  auto fail = [&](const char* what) {
    const int err = errno;
    close(fd);
    unlink(tmpl.c_str());
    Throw(path, what, err);
  };
  // mkstemp creates 0600; outputs are ordinary files, readable like any other the user writes.
  const mode_t mask = umask(0);
  umask(mask);
  if (fchmod(fd, 0666 & ~mask) != 0) fail("cannot set permissions");
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("write failed");
    }
    done += static_cast<std::size_t>(n);
  }
  if (durable && fsync(fd) != 0) fail("fsync failed");
  if (close(fd) != 0) {
    const int err = errno;
    unlink(tmpl.c_str());
    Throw(path, "close failed", err);
  }
  if (before_rename) before_rename();
  if (rename(tmpl.c_str(), path.c_str()) != 0) {
    const int err = errno;
    unlink(tmpl.c_str());
    Throw(path, "cannot rename the temporary file into place", err);
  }
  if (!durable) return;
  // Make the rename itself durable.
  const int dfd = open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (dfd >= 0) {
    fsync(dfd);
    close(dfd);
  }
}

void WriteFileAtomically(const std::filesystem::path& path, std::string_view text,
                         Durability durability) {
  WriteFileAtomically(path, {reinterpret_cast<const std::byte*>(text.data()), text.size()}, {},
                      durability);
}

}  // namespace svolod::format
