// The one way a file named by a user or a document is read: regular files only (a FIFO,
// a device or a folder is refused without blocking on it), at most a given size, with the
// file named in every message.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>

namespace vantage {

// A file that cannot be read within the rules. what() is "PATH: REASON"; reason() is the
// REASON alone, for readers that name the file their own way.
class FileReadError : public std::runtime_error {
 public:
  FileReadError(const std::string& path, std::string reason)
      : std::runtime_error(path + ": " + reason), path_(path), reason_(std::move(reason)) {}
  const std::string& path() const { return path_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string path_, reason_;
};

// The whole file. Throws FileReadError when it cannot be opened, is not a regular file
// (after following symbolic links), or holds more than maxBytes ("the file is N bytes, more
// than the limit of M").
std::string readFileBounded(const std::string& path, size_t maxBytes);

// At most the first prefixBytes of a regular file of at most maxFileBytes (errors as
// readFileBounded): enough to read a header without reading the whole file.
std::string readFilePrefix(const std::string& path, size_t maxFileBytes, size_t prefixBytes);

// Throws FileReadError unless `path` names a regular file (after following symbolic links)
// of at most maxBytes; for readers that stream the file themselves.
void checkRegularFile(const std::string& path, size_t maxBytes);

}  // namespace vantage
