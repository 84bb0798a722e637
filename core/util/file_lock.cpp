#include "core/util/file_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <thread>

namespace vantage {
namespace {

// The holder's process id as it wrote it, "" when there is none yet.
std::string holderOf(int fd) {
  char text[32] = {};
  const ssize_t n = ::pread(fd, text, sizeof text - 1, 0);
  if (n <= 0) return "";
  std::string pid(text, static_cast<size_t>(n));
  while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
  for (const char c : pid)
    if (c < '0' || c > '9') return "";
  return pid;
}

}  // namespace

std::string lockPathFor(const std::string& path) { return path + ".lock"; }

FileLock::FileLock(const std::string& path, std::chrono::milliseconds wait)
    : lockPath_(lockPathFor(path)) {
  fd_ = ::open(lockPath_.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0666);
  if (fd_ < 0) {
    const int err = errno;
    throw FileLockError("cannot lock " + path + " for writing: cannot open " + lockPath_ + ": " +
                        (err == ELOOP ? "it is a symbolic link" : std::strerror(err)));
  }
  const auto deadline = std::chrono::steady_clock::now() + wait;
  while (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    if (err == EINTR) continue;
    if (err != EWOULDBLOCK || std::chrono::steady_clock::now() >= deadline) {
      const std::string holder = holderOf(fd_);
      ::close(fd_);
      fd_ = -1;
      if (err != EWOULDBLOCK) {
        throw FileLockError("cannot lock " + path + " for writing: " + lockPath_ + ": " +
                            std::strerror(err));
      }
      throw FileLockError(path + " is being written by another process (" +
                          (holder.empty() ? std::string() : "pid " + holder + ", ") + "holding " +
                          lockPath_ + "); try again when it has finished");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) == 0) {
    const ssize_t written = ::pwrite(fd_, pid.data(), pid.size(), 0);
    (void)written;  // the pid is for messages only; the lock holds without it
  }
}

FileLock::~FileLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock
}

FileLock::FileLock(FileLock&& other) noexcept
    : fd_(other.fd_), lockPath_(std::move(other.lockPath_)) {
  other.fd_ = -1;
}

}  // namespace vantage
