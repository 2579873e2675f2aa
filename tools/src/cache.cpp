// svolod cache clean [--cache DIR] [--verify] [--max-bytes B] [--older-than DAYS] [--dry-run]
// [--json]: keeps a bake cache (scene/bake_cache.h) healthy and bounded. Stale temporaries of
// killed writers and orphaned records always go; --verify removes corrupt entries; --max-bytes
// and --older-than evict the least recently used (a hit renews an entry).
#include <cstdio>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.h"
#include "exit_codes.h"
#include "svolod/baker/memory_budget.h"
#include "svolod/scene/bake_cache.h"

namespace svolod::tools {

Command RegisterCache(CLI::App& app) {
  struct Options {
    std::string cache;
    scene::CacheCleanOptions clean;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("cache", "Maintain a bake cache");
  sub->require_subcommand(1);
  CLI::App* clean = sub->add_subcommand(
      "clean",
      "Remove stale temporaries, orphaned records, corrupt and least recently used entries");
  clean->add_option("--cache", o->cache, "the cache directory (default: render's default cache)");
  clean->add_flag("--verify", o->clean.verify,
                  "verify every entry completely and remove the corrupt ones");
  clean
      ->add_option("--max-bytes", o->clean.max_bytes,
                   "evict the least recently used entries until the cache holds at most this")
      ->check(CLI::NonNegativeNumber);
  clean
      ->add_option("--older-than", o->clean.older_than_days,
                   "evict entries unused for more than this many days")
      ->check(CLI::NonNegativeNumber);
  clean->add_flag("--dry-run", o->clean.dry_run, "report what would be removed, remove nothing");
  clean->add_flag("--json", o->json, "print one JSON object");
  return {sub, [o]() -> int {
            const std::filesystem::path dir =
                o->cache.empty() ? scene::DefaultCacheDir() : std::filesystem::path(o->cache);
            if (std::error_code error; !std::filesystem::is_directory(dir, error)) {
              PrintError((dir.string() + ": not a bake cache directory").c_str());
              return kExitBadInput;
            }
            const scene::CacheCleanReport r = scene::CleanBakeCache(dir, o->clean);
            if (o->json) {
              const nlohmann::json j = {{"cache", dir.string()},
                                        {"dry_run", o->clean.dry_run},
                                        {"entries", r.entries},
                                        {"bytes", r.bytes},
                                        {"stale_temporaries", r.stale_temporaries},
                                        {"orphan_records", r.orphan_records},
                                        {"corrupt", r.corrupt},
                                        {"evicted", r.evicted},
                                        {"entries_left", r.entries_left},
                                        {"bytes_left", r.bytes_left}};
              std::printf("%s\n", j.dump().c_str());
            } else {
              std::printf(
                  "%s %s: %zu entries (%s); %zu stale temporaries, %zu orphaned records, %zu "
                  "corrupt, %zu evicted; %zu entries (%s) left\n",
                  o->clean.dry_run ? "would clean" : "cleaned", dir.string().c_str(), r.entries,
                  baker::FormatBytes(r.bytes).c_str(), r.stale_temporaries, r.orphan_records,
                  r.corrupt, r.evicted, r.entries_left, baker::FormatBytes(r.bytes_left).c_str());
            }
            return kExitOk;
          }};
}

}  // namespace svolod::tools
