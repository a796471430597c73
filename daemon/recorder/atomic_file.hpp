// Durable writes for the recorder: a file written and fsync'ed, and a folder of such files moved
// into place with one rename, so a reader (or the next start after a crash) sees all or nothing.
#pragma once

#include <cstdio>
#include <filesystem>
#include <functional>

namespace afsd::recorder {

// Creates `path`, lets `fill` write it, flushes and fsyncs it. Throws std::runtime_error naming the
// file and errno's text when any step fails.
void write_file_synced(const std::filesystem::path& path, const std::function<void(std::FILE*)>& fill);

// fsyncs `from` (a folder), renames it to `to` and fsyncs the parent folder, so the new name
// survives a power loss.
void publish_directory(const std::filesystem::path& from, const std::filesystem::path& to);

// fsync of a folder (after a rename or a new file in it); throws like write_file_synced.
void sync_directory(const std::filesystem::path& dir);

}  // namespace afsd::recorder
