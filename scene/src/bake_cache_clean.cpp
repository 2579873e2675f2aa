// svolod cache clean: stale temporaries, orphaned records, corrupt entries, and eviction by last
// use (the .verified record's modification time, which every hit renews; a low-poly's own) down
// to a size or age.
#include <algorithm>
#include <cctype>
#include <chrono>
#include <vector>

#include "svolod/format/atomic_file.h"
#include "svolod/format/error.h"
#include "svolod/format/reader.h"
#include "svolod/scene/bake_cache.h"
#include "svolod/scene/lowpoly_group.h"

namespace svolod::scene {
namespace {

bool IsCacheKey(const std::string& stem) {
  return stem.size() == 32 && std::all_of(stem.begin(), stem.end(), [](unsigned char c) {
           return std::isdigit(c) || (c >= 'a' && c <= 'f');
         });
}

struct Entry {
  std::string key;
  std::uint64_t bytes = 0;
  std::filesystem::file_time_type last_use;
  bool lowpoly = false;  // <key>.lowpoly (hybrid selection), else <key>.svo
};

std::filesystem::path WithExtension(const std::filesystem::path& dir, const std::string& key,
                                    const char* extension) {
  return dir / (key + extension);
}

// Lists the entries; counts (and unless dry_run removes) records whose entry is gone.
std::vector<Entry> ListEntries(const std::filesystem::path& dir, bool dry_run,
                               CacheCleanReport& report) {
  std::error_code error;
  std::filesystem::directory_iterator it(dir, error);
  if (error)
    throw format::IoError(dir.string() + ": cannot list the bake cache (" + error.message() + ")");
  std::vector<Entry> entries;
  for (const auto& file : it) {
    const std::string stem = file.path().stem().string();
    const std::string extension = file.path().extension().string();
    if (!IsCacheKey(stem) || !file.is_regular_file(error)) continue;
    if (extension == ".svo" || extension == ".lowpoly") {
      std::error_code size_error, time_error, record_error;
      Entry e{stem, file.file_size(size_error), file.last_write_time(time_error),
              extension == ".lowpoly"};
      if (size_error || time_error) continue;  // gone meanwhile, or unreadable: not ours to judge
      const auto record = WithExtension(dir, stem, ".verified");
      if (const auto used = std::filesystem::last_write_time(record, record_error); !record_error)
        e.last_use = std::max(e.last_use, used);
      entries.push_back(e);
    } else if (std::error_code exists_error;
               extension == ".verified" &&
               !std::filesystem::exists(WithExtension(dir, stem, ".svo"), exists_error) &&
               !exists_error) {
      ++report.orphan_records;
      if (!dry_run) std::filesystem::remove(file.path(), error);
    }
  }
  return entries;
}

bool VerifiesCompletely(const std::filesystem::path& dir, const Entry& e) {
  try {
    if (e.lowpoly) {
      const std::filesystem::path path = WithExtension(dir, e.key, ".lowpoly");
      CheckLowpoly(ReadLowpolyFile(path), path);
    } else {
      format::SvoFile::Open(WithExtension(dir, e.key, ".svo")).Verify();
    }
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

void RemoveEntry(const std::filesystem::path& dir, const Entry& e, bool dry_run) {
  if (dry_run) return;
  std::error_code error;
  if (e.lowpoly) {
    std::filesystem::remove(WithExtension(dir, e.key, ".lowpoly"), error);
    return;
  }
  std::filesystem::remove(WithExtension(dir, e.key, ".svo"), error);
  std::filesystem::remove(WithExtension(dir, e.key, ".verified"), error);
}

}  // namespace

CacheCleanReport CleanBakeCache(const std::filesystem::path& dir,
                                const CacheCleanOptions& options) {
  CacheCleanReport report;
  std::error_code error;
  if (!std::filesystem::is_directory(dir, error))
    throw format::IoError(dir.string() + ": not a bake cache directory");
  report.stale_temporaries = format::RemoveStaleTemporaries(dir, options.dry_run);
  std::vector<Entry> entries = ListEntries(dir, options.dry_run, report);
  report.entries = entries.size();
  for (const Entry& e : entries) report.bytes += e.bytes;

  std::vector<Entry> kept;
  for (const Entry& e : entries) {
    // All of it, whatever its record says: bit rot keeps the size, the time and the section
    // checksums a record holds, and only a full verification sees it.
    if (options.verify && !VerifiesCompletely(dir, e)) {
      ++report.corrupt;
      RemoveEntry(dir, e, options.dry_run);
      continue;
    }
    kept.push_back(e);
  }

  // Least recently used first.
  std::sort(kept.begin(), kept.end(),
            [](const Entry& a, const Entry& b) { return a.last_use < b.last_use; });
  const auto now = std::filesystem::file_time_type::clock::now();
  std::uint64_t bytes = 0;
  for (const Entry& e : kept) bytes += e.bytes;
  std::size_t evicted = 0;
  for (const Entry& e : kept) {
    const double unused_days = std::chrono::duration<double>(now - e.last_use).count() / 86400;
    const bool too_old = options.older_than_days >= 0 && unused_days > options.older_than_days;
    if (!too_old && bytes <= options.max_bytes) break;
    RemoveEntry(dir, e, options.dry_run);
    bytes -= e.bytes;
    ++evicted;
  }
  report.evicted = evicted;
  report.entries_left = kept.size() - evicted;
  report.bytes_left = bytes;
  return report;
}

}  // namespace svolod::scene
