// Which version of a file is on disk: device, inode, size and modification time. An
// atomic save renames a new file over the old one, so any save by anyone changes it; a
// writer that keeps a document open compares the stamp before saving so as not to
// overwrite, unseen, what another program saved in between.
#pragma once

#include <sys/stat.h>

#include <cstdint>
#include <optional>
#include <string>

namespace vantage {

struct FileStamp {
  uint64_t device = 0, inode = 0;
  int64_t sizeBytes = 0;
  int64_t modifiedNs = 0;
  bool operator==(const FileStamp& o) const {
    return device == o.device && inode == o.inode && sizeBytes == o.sizeBytes &&
           modifiedNs == o.modifiedNs;
  }
  bool operator!=(const FileStamp& o) const { return !(*this == o); }
};

// The stamp of the file at `path` (symbolic links followed); nullopt when there is none.
inline std::optional<FileStamp> fileStampOf(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return std::nullopt;
  FileStamp s;
  s.device = static_cast<uint64_t>(st.st_dev);
  s.inode = static_cast<uint64_t>(st.st_ino);
  s.sizeBytes = static_cast<int64_t>(st.st_size);
  s.modifiedNs = static_cast<int64_t>(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec;
  return s;
}

}  // namespace vantage
