#include "core/util/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <random>
#include <system_error>
#include <vector>

namespace vantage {
namespace {

[[noreturn]] void fail(const std::string& what, const std::string& path, int err = errno) {
  throw std::system_error(err, std::generic_category(), what + " '" + path + "'");
}

// Closes a descriptor and removes a temporary file unless released.
class TempFile {
 public:
  TempFile(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  ~TempFile() {
    if (fd_ >= 0) ::close(fd_);
    if (!path_.empty()) ::unlink(path_.c_str());
  }
  int fd() const { return fd_; }
  const std::string& path() const { return path_; }
  void close() {
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) fail("cannot close", path_);
  }
  void release() { path_.clear(); }

 private:
  int fd_;
  std::string path_;
};

void splitPath(const std::string& path, std::string& dir, std::string& name) {
  const size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) {
    dir = ".";
    name = path;
  } else {
    dir = slash == 0 ? "/" : path.substr(0, slash);
    name = path.substr(slash + 1);
  }
}

// A fresh name "<dir>/.<name>.<tag>-XXXXXX" (random X) for a temporary file.
std::string tempName(const std::string& dir, const std::string& name, const char* tag) {
  static const char* kChars = "abcdefghijklmnopqrstuvwxyz0123456789";
  static thread_local std::mt19937 rng(std::random_device{}());
  std::uniform_int_distribution<int> pick(0, 35);
  std::string suffix(6, 'x');
  for (char& c : suffix) c = kChars[pick(rng)];
  return dir + "/." + name + "." + tag + "-" + suffix;
}

constexpr int kNameAttempts = 100;

// Creates a temporary file exclusively, with mode 0666 less the umask.
TempFile createTemp(const std::string& dir, const std::string& name, const char* tag) {
  for (int attempt = 0; attempt < kNameAttempts; ++attempt) {
    std::string tmp = tempName(dir, name, tag);
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) return TempFile(fd, std::move(tmp));
    if (errno != EEXIST) fail("cannot create a temporary file", tmp);
  }
  fail("cannot find a free temporary file name in", dir, EEXIST);
}

void writeAll(int fd, const char* data, size_t size, const std::string& path, size_t chunkBytes,
              const std::function<void(size_t, size_t)>& onProgress) {
  size_t written = 0;
  while (written < size) {
    const size_t want = std::min(chunkBytes, size - written);
    const ssize_t n = ::write(fd, data + written, want);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("cannot write", path);
    }
    written += static_cast<size_t>(n);
    if (onProgress) onProgress(written, size);
  }
}

void fsyncOrFail(int fd, const std::string& path) {
  while (::fsync(fd) != 0) {
    if (errno != EINTR) fail("cannot fsync", path);
  }
}

void fsyncDir(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) fail("cannot open the folder", dir);
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  // Some file systems cannot fsync a directory (EINVAL); the rename is then as durable as
  // they make it.
  if (rc != 0 && err != EINVAL) fail("cannot fsync the folder", dir, err);
}

// Copies the file at `from` into the open temporary file.
void copyInto(const std::string& from, TempFile& to) {
  const int in = ::open(from.c_str(), O_RDONLY | O_CLOEXEC);
  if (in < 0) fail("cannot open", from);
  std::vector<char> buffer(1 << 16);
  for (;;) {
    const ssize_t n = ::read(in, buffer.data(), buffer.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(in);
      fail("cannot read", from, err);
    }
    if (n == 0) break;
    try {
      writeAll(to.fd(), buffer.data(), static_cast<size_t>(n), to.path(), buffer.size(), {});
    } catch (...) {
      ::close(in);
      throw;
    }
  }
  ::close(in);
  fsyncOrFail(to.fd(), to.path());
}

// Makes "<path>.bak" the file now at `path`, replacing any older backup atomically: the
// backup is prepared under a temporary name and renamed over the old one.
void backUp(const std::string& path, const std::string& dir, const std::string& name) {
  const std::string bak = backupPathFor(path);
  // A hard link where the file system allows it: the backup is then the old file itself.
  for (int attempt = 0; attempt < kNameAttempts; ++attempt) {
    TempFile linked(-1, tempName(dir, name, "bak"));
    if (::link(path.c_str(), linked.path().c_str()) == 0) {
      if (::rename(linked.path().c_str(), bak.c_str()) != 0) fail("cannot rename the backup", bak);
      linked.release();
      return;
    }
    const int err = errno;
    linked.release();  // not ours: it was never created, or belongs to someone else
    if (err == EEXIST) continue;
    if (err != EPERM && err != EXDEV && err != EOPNOTSUPP && err != EMLINK && err != ENOSYS) {
      fail("cannot link the backup of", path, err);
    }
    break;
  }
  TempFile copy = createTemp(dir, name, "bak");
  copyInto(path, copy);
  copy.close();
  if (::rename(copy.path().c_str(), bak.c_str()) != 0) fail("cannot rename the backup", bak);
  copy.release();
}

}  // namespace

std::string backupPathFor(const std::string& path) { return path + ".bak"; }

void writeFileAtomic(const std::string& path, std::string_view contents,
                     const AtomicWriteOptions& options) {
  std::string dir, name;
  splitPath(path, dir, name);
  if (name.empty()) fail("not a file name:", path, EISDIR);

  struct stat old {};
  const bool exists = ::lstat(path.c_str(), &old) == 0;
  if (exists && S_ISDIR(old.st_mode)) fail("cannot replace a folder", path, EISDIR);

  TempFile tmp = createTemp(dir, name, "tmp");
  if (exists && S_ISREG(old.st_mode) && ::fchmod(tmp.fd(), old.st_mode & 07777) != 0) {
    fail("cannot set the mode of", tmp.path());
  }
  writeAll(tmp.fd(), contents.data(), contents.size(), tmp.path(),
           std::max<size_t>(options.chunkBytes, 1), options.onProgress);
  fsyncOrFail(tmp.fd(), tmp.path());
  tmp.close();

  if (options.keepBackup && exists && S_ISREG(old.st_mode)) backUp(path, dir, name);

  if (::rename(tmp.path().c_str(), path.c_str()) != 0) fail("cannot rename over", path);
  tmp.release();
  fsyncDir(dir);
}

}  // namespace vantage
