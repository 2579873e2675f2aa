// A content-addressed store of baked groups, so that an unchanged group is never baked twice and
// a changed asset re-bakes only the groups that contain it: <dir>/<key>.svo, where the key is a
// hash of everything the bake reads (scene/prepare.h builds it). Files are written atomically
// (temporary file, rename), so concurrent farm jobs sharing a directory at worst bake a group
// twice and never see a partial file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace svolod::scene {

// $SVOLOD_CACHE, else $XDG_CACHE_HOME/svolod, else $HOME/.cache/svolod, else ./svolod-cache.
std::filesystem::path DefaultCacheDir();

class BakeCache {
 public:
  // Creates the directory; throws format::IoError naming it when it cannot.
  explicit BakeCache(std::filesystem::path dir);
  const std::filesystem::path& dir() const { return dir_; }
  std::filesystem::path PathFor(const std::string& key) const;
  // A group's low-poly (lowpoly_group.h): <dir>/<key>.lowpoly, written atomically by Store's
  // rule, checked whole (CheckLowpoly) when read.
  std::filesystem::path LowpolyPathFor(const std::string& key) const;
  // The file for `key` when it is there and verified: every checksum, link and record value
  // (format::SvoFile::Verify), so a corrupt entry is never rendered. Verification is recorded
  // beside the entry (<key>.verified: its size, modification time and section checksums), and a
  // hit whose record still matches is not verified again, only marked used (the record's
  // modification time, which CleanBakeCache evicts by). A corrupt entry counts as a miss, is
  // baked again and replaced; `warning` (when given) then says so.
  std::optional<std::filesystem::path> Find(const std::string& key,
                                            std::string* warning = nullptr) const;
  // A group the baker refused (no extent, nothing any axis sees): a bake of the same inputs is
  // refused again, so the refusal is kept by key like a bake (<dir>/<key>.refused, its message),
  // and a render does not try it again. `cache clean` leaves these few bytes alone.
  std::optional<std::string> FindRefusal(const std::string& key) const;
  void StoreRefusal(const std::string& key, const std::string& message) const;
  // Verifies the bytes (format::SvoFile::Verify, throwing what it throws), writes them atomically
  // (format::WriteFileAtomically, whose before_rename it passes on) and records the verification
  // as Find does; returns the path.
  std::filesystem::path Store(const std::string& key, std::span<const std::byte> bytes,
                              const std::function<void()>& before_rename = {}) const;

 private:
  std::filesystem::path dir_;
};

// svolod cache clean: what a long-lived cache (a farm's store, a workstation's ~/.cache) needs
// besides lazy re-baking. Only the cache's own files are touched (<32 hex digits>.svo, their
// .verified records, <32 hex digits>.lowpoly, and WriteFileAtomically's temporaries); anything
// else in the directory is left alone.
struct CacheCleanOptions {
  bool verify = false;  // verify every entry as a hit would, and remove the corrupt ones
  std::uint64_t max_bytes = UINT64_MAX;  // then evict the least recently used beyond this
  double older_than_days = -1;           // and those unused for longer (negative: keep)
  bool dry_run = false;                  // count what would go, remove nothing
};

struct CacheCleanReport {
  std::size_t entries = 0;  // before
  std::uint64_t bytes = 0;
  std::size_t stale_temporaries = 0;  // of writers that no longer run
  std::size_t orphan_records = 0;     // .verified without its .svo
  std::size_t corrupt = 0;
  std::size_t evicted = 0;  // by age or by max_bytes
  std::size_t entries_left = 0;
  std::uint64_t bytes_left = 0;
};

// Throws format::IoError when `dir` is not a directory that can be listed.
CacheCleanReport CleanBakeCache(const std::filesystem::path& dir, const CacheCleanOptions& options);

// Builds cache keys: XXH3-128 over a stream of tagged values, printed as 32 hex digits.
class ContentHasher {
 public:
  ContentHasher();
  ~ContentHasher();
  ContentHasher(const ContentHasher&) = delete;
  ContentHasher& operator=(const ContentHasher&) = delete;
  void Bytes(const void* data, std::size_t size);
  void Text(std::string_view text);  // length-prefixed, so "ab","c" differs from "a","bc"
  void Number(double value);
  void Integer(std::uint64_t value);
  std::string Hex();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// XXH3-128 of a file's bytes, hex; memoized per path for the process (assets do not change
// while a scene loads). Throws baker::InputError naming the file when it cannot be read.
std::string FileContentHash(const std::filesystem::path& path);

}  // namespace svolod::scene
