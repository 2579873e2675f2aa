#include "svolod/scene/bake_cache.h"

#include <xxhash.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>
#include <vector>

#include "svolod/baker/error.h"
#include "svolod/format/atomic_file.h"
#include "svolod/format/error.h"
#include "svolod/format/reader.h"

namespace svolod::scene {

std::filesystem::path DefaultCacheDir() {
  if (const char* d = std::getenv("SVOLOD_CACHE"); d && *d) return d;
  if (const char* d = std::getenv("XDG_CACHE_HOME"); d && *d)
    return std::filesystem::path(d) / "svolod";
  if (const char* d = std::getenv("HOME"); d && *d)
    return std::filesystem::path(d) / ".cache" / "svolod";
  return "svolod-cache";
}

BakeCache::BakeCache(std::filesystem::path dir) : dir_(std::move(dir)) {
  std::error_code error;
  std::filesystem::create_directories(dir_, error);
  if (error || !std::filesystem::is_directory(dir_))
    throw format::IoError(dir_.string() + ": cannot create the bake cache directory (" +
                          error.message() + ")");
}

std::filesystem::path BakeCache::PathFor(const std::string& key) const {
  return dir_ / (key + ".svo");
}

std::filesystem::path BakeCache::LowpolyPathFor(const std::string& key) const {
  return dir_ / (key + ".lowpoly");
}

namespace {

// What identifies a verified entry: its size, modification time and section checksums. A change
// to any byte changes a checksum or (written in place) the time.
std::string VerifiedIdentity(const std::filesystem::path& path, const format::SvoFile& file) {
  std::error_code error;
  const auto mtime = std::filesystem::last_write_time(path, error);
  std::string id = "svolod verified 1 size " + std::to_string(file.header().file_size) + " mtime " +
                   std::to_string(mtime.time_since_epoch().count()) + " sections";
  for (const format::SectionInfo& s : file.sections())
    id += " " + std::to_string(s.kind) + ":" + std::to_string(s.checksum);
  return id + "\n";
}

std::string ReadSmallFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string text(4096, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  return text;
}

}  // namespace

std::optional<std::filesystem::path> BakeCache::Find(const std::string& key,
                                                     std::string* warning) const {
  const std::filesystem::path path = PathFor(key);
  std::filesystem::path record = path;
  record.replace_extension(".verified");
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) return std::nullopt;
  try {
    const format::SvoFile file = format::SvoFile::Open(path);
    const std::string identity = VerifiedIdentity(path, file);
    if (ReadSmallFile(record) == identity) {
      std::filesystem::last_write_time(record, std::filesystem::file_time_type::clock::now(),
                                       error);  // last use; a read-only cache keeps the old one
      return path;
    }
    file.Verify();
    try {
      format::WriteFileAtomically(record, identity, format::Durability::kHint);
    } catch (const format::IoError&) {
      // A read-only cache still serves verified hits; they are verified again next time.
    }
    return path;
  } catch (const std::exception& e) {
    std::filesystem::remove(record, error);
    if (warning) *warning = "bake cache: " + std::string(e.what()) + "; the group is baked again";
    return std::nullopt;
  }
}

std::filesystem::path BakeCache::Store(const std::string& key, std::span<const std::byte> bytes,
                                       const std::function<void()>& before_rename) const {
  const std::filesystem::path path = PathFor(key);
  // Verified from the bytes in memory before they are stored, and recorded as Find records a
  // hit: a bake never enters the cache corrupt, and its first hit reads the record instead of
  // every byte from disk again (the huge preset's first warm render spent 21 s verifying its
  // 56,882 fresh entries).
  const format::SvoFile file = format::SvoFile::FromBytes(bytes, path.string());
  file.Verify();
  format::WriteFileAtomically(path, bytes, before_rename);
  std::filesystem::path record = path;
  record.replace_extension(".verified");
  try {
    format::WriteFileAtomically(record, VerifiedIdentity(path, file), format::Durability::kHint);
  } catch (const format::IoError&) {
    // Unrecorded, the first hit verifies it again.
  }
  return path;
}

std::optional<std::string> BakeCache::FindRefusal(const std::string& key) const {
  const std::filesystem::path path = dir_ / (key + ".refused");
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) return std::nullopt;
  return ReadSmallFile(path);
}

void BakeCache::StoreRefusal(const std::string& key, const std::string& message) const {
  try {
    format::WriteFileAtomically(dir_ / (key + ".refused"), message);
  } catch (const format::IoError&) {
    // A read-only cache refuses the group again next time, and says so again.
  }
}

struct ContentHasher::Impl {
  XXH3_state_t* state = XXH3_createState();
  Impl() { XXH3_128bits_reset(state); }
  ~Impl() { XXH3_freeState(state); }
};

ContentHasher::ContentHasher() : impl_(std::make_unique<Impl>()) {}
ContentHasher::~ContentHasher() = default;

void ContentHasher::Bytes(const void* data, std::size_t size) {
  XXH3_128bits_update(impl_->state, data, size);
}
void ContentHasher::Text(std::string_view text) {
  Integer(text.size());
  Bytes(text.data(), text.size());
}
void ContentHasher::Number(double value) {
  if (value == 0) value = 0;  // -0 and +0 bake alike
  Bytes(&value, sizeof value);
}
void ContentHasher::Integer(std::uint64_t value) {
  Bytes(&value, sizeof value);
}
std::string ContentHasher::Hex() {
  const XXH128_hash_t h = XXH3_128bits_digest(impl_->state);
  char hex[33];
  std::snprintf(hex, sizeof hex, "%016llx%016llx", static_cast<unsigned long long>(h.high64),
                static_cast<unsigned long long>(h.low64));
  return hex;
}

std::string FileContentHash(const std::filesystem::path& path) {
  // Memoized by path, size and modification time, so an edited file is hashed again.
  static std::mutex mutex;
  static std::map<std::string, std::string> memo;
  std::error_code error;
  const auto size = std::filesystem::file_size(path, error);
  const auto mtime =
      error ? std::filesystem::file_time_type{} : std::filesystem::last_write_time(path, error);
  if (error) throw baker::InputError(path.string() + ": cannot read (" + error.message() + ")");
  const std::string memo_key = path.string() + "|" + std::to_string(size) + "|" +
                               std::to_string(mtime.time_since_epoch().count());
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (const auto it = memo.find(memo_key); it != memo.end()) return it->second;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw baker::InputError(path.string() + ": cannot read (for the bake cache's key)");
  ContentHasher hasher;
  std::vector<char> buffer(1 << 20);
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    hasher.Bytes(buffer.data(), static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) throw baker::InputError(path.string() + ": read error");
  std::string hex = hasher.Hex();
  std::lock_guard<std::mutex> lock(mutex);
  memo.emplace(memo_key, hex);
  return hex;
}

}  // namespace svolod::scene
