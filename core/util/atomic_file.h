// Crash-safe file replacement, for site files and any other document Vantage saves.
//
// writeFileAtomic writes the new contents to a temporary file in the target's folder,
// fsyncs it, renames it over the target and fsyncs the folder. At every instant the target
// path holds either the complete previous file or the complete new one, whether the process
// is killed or the machine loses power; after the call returns the new file is durable.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <string_view>

namespace vantage {

struct AtomicWriteOptions {
  // Keep the file being replaced as "<path>.bak" (a hard link, or a copy where the file
  // system has none). The backup itself is replaced atomically too, so a complete .bak
  // exists at every instant once the target has been saved over.
  bool keepBackup = true;
  // Bytes per write() call to the temporary file.
  size_t chunkBytes = size_t{1} << 16;
  // Test hook: called after each chunk reaches the temporary file, with the bytes written so
  // far and the total. Lets a test stop or kill the writer part-way through.
  std::function<void(size_t written, size_t total)> onProgress;
};

// The backup of `path` that writeFileAtomic keeps: "<path>.bak".
std::string backupPathFor(const std::string& path);

// Replaces the file at `path` with `contents` as described above. A new file gets mode
// 0666 less the umask, a replaced one keeps its mode. A symbolic link at `path` is replaced
// by the file, not followed. Throws std::system_error naming the step and the file; the
// target is then untouched and the temporary file removed. A writer killed part-way leaves
// its temporary file (".<name>.tmp-XXXXXX" in the same folder) behind, never a partial
// target.
void writeFileAtomic(const std::string& path, std::string_view contents,
                     const AtomicWriteOptions& options = {});

}  // namespace vantage
