// Crash recovery for the authoring tool: unsaved work is written every few seconds to a
// recovery file (atomically), offered when the same document is opened again, and removed
// when the document is saved or the work is discarded on purpose.
#pragma once
#include <optional>
#include <string>

#include "core/site/site.h"

namespace vantage {

struct RecoveredWork {
  std::string recoveryPath;
  std::string documentPath;  // the site or project file the work belongs to
  std::string savedUtc;      // ISO 8601, when the recovery file was written
  Site site;
};

// Where the recovery file of a document lives: under $XDG_STATE_HOME/vantage/recovery
// (default ~/.local/state/vantage/recovery), named after a hash of the absolute path.
std::string recoveryPathFor(const std::string& documentPath);

void writeRecovery(const std::string& documentPath, const Site& site);
// The recovery file of a document when there is a readable one; an unreadable one is
// reported in `problem` and left alone.
std::optional<RecoveredWork> findRecovery(const std::string& documentPath,
                                          std::string* problem = nullptr);
void discardRecovery(const std::string& documentPath);

}  // namespace vantage
