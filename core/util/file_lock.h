// An advisory lock beside a file, so that two writers of one document (two vantage-site
// processes, say) do not both load it, edit it and save, the second silently undoing the
// first: a writer holds the lock from before it reads the file until after it saved it.
//
// The lock is flock(2) on "<path>.lock" (the document itself cannot carry it: an atomic
// save renames a new file over it). The lock file holds the holder's process id for the
// messages and is left in place afterwards (removing it would race with a waiting writer).
// Advisory: it keeps out only writers that take it too.
#pragma once

#include <chrono>
#include <stdexcept>
#include <string>

namespace vantage {

// The lock could not be taken: what() names the lock file and, when known, the holder.
class FileLockError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// "<path>.lock".
std::string lockPathFor(const std::string& path);

// Holds the lock on lockPathFor(path) for its lifetime (movable, not copyable).
class FileLock {
 public:
  // Takes the lock, waiting up to `wait` for another holder to let go. Throws
  // FileLockError when it is still held then ("... is being written by another process
  // (pid 4242, holding site.json.lock); try again when it has finished"), or when the lock
  // file cannot be opened (a symbolic link there is refused, not followed).
  FileLock(const std::string& path, std::chrono::milliseconds wait);
  ~FileLock();
  FileLock(FileLock&& other) noexcept;
  FileLock& operator=(FileLock&& other) = delete;
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

  const std::string& lockPath() const { return lockPath_; }

 private:
  int fd_ = -1;
  std::string lockPath_;
};

}  // namespace vantage
