// The one check that a path named by a document (a site's model, a glTF buffer) stays inside
// the document's folder, symbolic links included: a file from someone else must not make the
// tools read "../../etc/passwd" or whatever a link points at.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace vantage {

// True when `candidate` (absolute, or relative to the working directory) resolves, through
// any symbolic links, to a path strictly below `folderCanonical` (a canonical folder).
bool isInsideFolder(const std::filesystem::path& folderCanonical,
                    const std::filesystem::path& candidate);

// Why the relative path `relative` leaves `folderCanonical` (folderName says which folder in
// the message, e.g. "the site's folder"), or nullopt when it stays inside. A dangling link on
// the way counts as leaving: the file it would name later could be anywhere.
std::optional<std::string> pathLeavesFolder(const std::filesystem::path& folderCanonical,
                                            const std::string& relative,
                                            const std::string& folderName);

}  // namespace vantage
