#include "core/util/confined_path.h"

#include <system_error>

#include "core/util/message_text.h"

namespace vantage {

namespace fs = std::filesystem;

namespace {}  // namespace

bool isInsideFolder(const fs::path& folderCanonical, const fs::path& candidate) {
  std::error_code ec;
  const fs::path resolved = fs::weakly_canonical(candidate, ec);
  if (ec) return false;
  auto f = folderCanonical.begin();
  auto c = resolved.begin();
  for (; f != folderCanonical.end(); ++f, ++c) {
    if (f->empty() && std::next(f) == folderCanonical.end()) break;  // trailing separator
    if (c == resolved.end() || *f != *c) return false;
  }
  return c != resolved.end();
}

std::optional<std::string> pathLeavesFolder(const fs::path& folderCanonical,
                                            const std::string& relative,
                                            const std::string& folderName) {
  std::error_code ec;
  fs::path prefix = folderCanonical;
  for (const fs::path& part : fs::path(relative)) {
    prefix /= part;
    const fs::file_status link = fs::symlink_status(prefix, ec);
    if (ec || !fs::exists(link)) break;  // the rest does not exist (yet)
    if (fs::is_symlink(link) && !fs::exists(fs::status(prefix, ec))) {
      return "must stay inside " + folderName + ", but " + quote(relative) +
             " goes through a dangling symbolic link";
    }
  }
  const fs::path target = fs::weakly_canonical(folderCanonical / relative, ec);
  if (ec) return "cannot be resolved: " + ec.message();
  if (!isInsideFolder(folderCanonical, target)) {
    return "must stay inside " + folderName + ", but " + quote(relative) + " resolves to " +
           quote(target.string());
  }
  return std::nullopt;
}

}  // namespace vantage
