// Writes a file so that readers see either the old content or the complete new one, never a
// partial file: write to a temporary file in the target's directory, fsync, rename over the
// target, fsync the directory. Every output of svolod goes through this.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <span>
#include <string_view>

namespace svolod::format {

// Throws IoError naming the path on any failure; the temporary file is removed then. The
// temporary is named .NAME.tmp.HOST.PID.XXXXXX; those left behind in a directory by processes of
// this host that no longer run (killed by SIGKILL) are removed by a process's first write there.
// `before_rename`, when given, runs once the temporary holds every byte and before it is renamed
// into place: the window a crash-safety test kills a writer in.
// kDurable fsyncs the file before the rename and the directory after it, so that a crash leaves
// the old content or the new, whole. kHint does neither, for records that only save work (a bake
// cache's verification records): one lost or emptied by a crash is a mismatch, and the work is
// done again; the two fsyncs took 0.27 ms of every group a scene bakes.
enum class Durability { kDurable, kHint };
void WriteFileAtomically(const std::filesystem::path& path, std::span<const std::byte> bytes,
                         const std::function<void()>& before_rename = {},
                         Durability durability = Durability::kDurable);
// The same for text (JSON, CSV, OBJ, scripts).
void WriteFileAtomically(const std::filesystem::path& path, std::string_view text,
                         Durability durability = Durability::kDurable);

// Removes the temporaries of WriteFileAtomically in `dir` whose writer, a process of this host,
// no longer runs (SIGKILL leaves them); returns how many (that would be removed, with dry_run).
std::size_t RemoveStaleTemporaries(const std::filesystem::path& dir, bool dry_run = false);

// Temporaries being written, removed by RemoveTemporariesOnSignals' handlers. At most a fixed
// number are tracked at once (the rest are still written atomically, only not removed on a
// signal). The slot returned by TrackTemporary (or -1) goes back with UntrackTemporary.
int TrackTemporary(const std::filesystem::path& temporary);
void UntrackTemporary(int slot);

// Installs handlers for SIGINT, SIGTERM and SIGHUP that remove the tracked temporaries and then
// end the process as the signal would have (an executable calls it once, first thing).
void RemoveTemporariesOnSignals();

}  // namespace svolod::format
