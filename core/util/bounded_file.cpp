#include "core/util/bounded_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>

namespace vantage {

namespace {

// An open descriptor of a regular file no larger than maxBytes; O_NONBLOCK so that opening
// a FIFO returns at once instead of waiting for a writer.
struct BoundedFd {
  int fd = -1;
  uint64_t size = 0;
  BoundedFd(const std::string& path, size_t maxBytes) {
    fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
    if (fd < 0) throw FileReadError(path, std::string("cannot open: ") + std::strerror(errno));
    struct stat st {};
    if (::fstat(fd, &st) != 0) {
      const int e = errno;
      ::close(fd);
      throw FileReadError(path, std::string("cannot stat: ") + std::strerror(e));
    }
    if (!S_ISREG(st.st_mode)) {
      ::close(fd);
      throw FileReadError(path, "not a regular file");
    }
    size = static_cast<uint64_t>(st.st_size);
    if (size > maxBytes) {
      ::close(fd);
      throw FileReadError(path, tooBig(size, maxBytes));
    }
  }
  ~BoundedFd() {
    if (fd >= 0) ::close(fd);
  }
  static std::string tooBig(uint64_t bytes, size_t maxBytes) {
    return "the file is " + std::to_string(bytes) + " bytes, more than the limit of " +
           std::to_string(maxBytes);
  }
};

}  // namespace

std::string readFileBounded(const std::string& path, size_t maxBytes) {
  BoundedFd file(path, maxBytes);
  std::string text(static_cast<size_t>(file.size), '\0');
  size_t got = 0;
  for (;;) {
    if (got == text.size()) {
      if (text.size() > maxBytes)
        throw FileReadError(path, BoundedFd::tooBig(text.size(), maxBytes));
      text.resize(std::min(text.size() + 65536, maxBytes + 1));  // it grew while being read
    }
    const ssize_t n = ::read(file.fd, text.data() + got, text.size() - got);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw FileReadError(path, std::string("cannot read: ") + std::strerror(errno));
    }
    if (n == 0) break;
    got += static_cast<size_t>(n);
  }
  text.resize(got);
  return text;
}

std::string readFilePrefix(const std::string& path, size_t maxFileBytes, size_t prefixBytes) {
  BoundedFd file(path, maxFileBytes);
  std::string text(static_cast<size_t>(std::min<uint64_t>(file.size, prefixBytes)), '\0');
  size_t got = 0;
  while (got < text.size()) {
    const ssize_t n = ::read(file.fd, text.data() + got, text.size() - got);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw FileReadError(path, std::string("cannot read: ") + std::strerror(errno));
    }
    if (n == 0) break;
    got += static_cast<size_t>(n);
  }
  text.resize(got);
  return text;
}

void checkRegularFile(const std::string& path, size_t maxBytes) { BoundedFd file(path, maxBytes); }

}  // namespace vantage
