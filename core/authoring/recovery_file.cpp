#include "core/authoring/recovery_file.h"

#include <pwd.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <system_error>

#include "core/site/site_file.h"
#include "core/util/atomic_file.h"
#include "core/util/bounded_file.h"
#include "core/util/bounded_json.h"
#include "core/util/clock.h"
#include "core/util/sha256.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using ojson = nlohmann::ordered_json;

constexpr const char* kRecoveryFormatName = "vantage-recovery";
constexpr int kRecoveryFormatVersion = 1;
// The site inside may be as big as a site file, plus the wrapper.
constexpr size_t kMaxRecoveryBytes = site_limits::kMaxFileBytes + 65536;

// $XDG_STATE_HOME, or ~/.local/state (the XDG base directory rules: a relative value is
// ignored).
std::string stateHome() {
  const char* xdg = std::getenv("XDG_STATE_HOME");
  if (xdg && xdg[0] == '/') return xdg;
  const char* home = std::getenv("HOME");
  if (!home || !*home) {
    const passwd* pw = ::getpwuid(::getuid());
    home = pw ? pw->pw_dir : nullptr;
  }
  if (!home || !*home) {
    throw std::runtime_error(
        "no folder for recovery files: neither XDG_STATE_HOME nor HOME is set");
  }
  return std::string(home) + "/.local/state";
}

std::string recoveryFolder() { return stateHome() + "/vantage/recovery"; }

// The document's path as one string per file: absolute, with symbolic links of the
// existing part resolved, so two spellings of one document share a recovery file.
std::string absoluteDocumentPath(const std::string& documentPath) {
  if (documentPath.empty()) throw std::invalid_argument("recovery: no document path given");
  std::error_code ec;
  fs::path p = fs::weakly_canonical(fs::absolute(documentPath), ec);
  if (ec) p = fs::absolute(documentPath).lexically_normal();
  return p.string();
}

// mkdir -p with mode 0700 for the folders it creates (state data is private).
void createFolders(const std::string& folder) {
  fs::path sofar;
  for (const fs::path& part : fs::path(folder)) {
    sofar /= part;
    if (::mkdir(sofar.c_str(), 0700) != 0 && errno != EEXIST) {
      throw std::system_error(errno, std::generic_category(),
                              "cannot create the recovery folder '" + sofar.string() + "'");
    }
  }
}

// The recovery file's text, or the reason it cannot be read.
std::optional<std::string> readCapped(const std::string& path, std::string& why) {
  try {
    return readFileBounded(path, kMaxRecoveryBytes);
  } catch (const FileReadError& e) {
    why = e.reason();
    return std::nullopt;
  }
}

// The work in a recovery file's text, or why it is not usable.
std::optional<RecoveredWork> readRecovery(const std::string& text, const std::string& expected,
                                          std::string& why) {
  // The site's limits, one level deeper and a little larger for the wrapper around it.
  JsonLimits limits;
  limits.maxBytes = kMaxRecoveryBytes;
  limits.maxDepth = site_limits::kMaxNestingDepth + 1;
  limits.maxValues = site_limits::kMaxJsonValues + 100;
  limits.maxStringBytes = site_limits::kMaxStringBytes;
  JsonProblem problem;
  std::optional<json> parsed = parseJsonBounded(text, limits, &problem);
  if (!parsed) {
    why = problem.message;
    if (!problem.pointer.empty()) why += " (at " + problem.pointer + ")";
    return std::nullopt;
  }
  const json doc = std::move(*parsed);
  if (!doc.is_object()) {
    why = "expected an object";
    return std::nullopt;
  }
  auto stringAt = [&doc](const char* key) -> const std::string* {
    const auto it = doc.find(key);
    return it != doc.end() && it->is_string() ? &it->get_ref<const std::string&>() : nullptr;
  };
  const std::string* format = stringAt("format");
  if (!format || *format != kRecoveryFormatName) {
    why = std::string("/format: expected \"") + kRecoveryFormatName + "\"";
    return std::nullopt;
  }
  const auto version = doc.find("version");
  if (version == doc.end() || !version->is_number_integer() ||
      version->get<int64_t>() != kRecoveryFormatVersion) {
    why = "/version: expected " + std::to_string(kRecoveryFormatVersion) +
          " (written by another Vantage version?)";
    return std::nullopt;
  }
  RecoveredWork work;
  const std::string* document = stringAt("document");
  if (!document) {
    why = "/document: expected the document's path";
    return std::nullopt;
  }
  if (*document != expected) {
    why = "/document: the file belongs to '" + *document + "', not '" + expected + "'";
    return std::nullopt;
  }
  work.documentPath = *document;
  const std::string* saved = stringAt("saved_utc");
  if (!saved) {
    why = "/saved_utc: expected an ISO 8601 time";
    return std::nullopt;
  }
  work.savedUtc = *saved;
  const auto site = doc.find("site");
  if (site == doc.end() || !site->is_object()) {
    why = "/site: expected a site document";
    return std::nullopt;
  }
  try {
    work.site = parseSite(site->dump(), "");
  } catch (const SiteFileError& e) {
    why.clear();
    for (const SiteProblem& p : e.problems()) {
      if (!why.empty()) why += "; ";
      why += "/site" + p.pointer + ": " + p.message;
    }
    return std::nullopt;
  }
  return work;
}

}  // namespace

std::string recoveryPathFor(const std::string& documentPath) {
  return recoveryFolder() + "/" + sha256Hex(absoluteDocumentPath(documentPath)) + ".json";
}

void writeRecovery(const std::string& documentPath, const Site& site) {
  const std::string document = absoluteDocumentPath(documentPath);
  // serializeSite checks that the site loads back (SiteFileError otherwise).
  ojson wrapper = ojson::object();
  wrapper["format"] = kRecoveryFormatName;
  wrapper["version"] = kRecoveryFormatVersion;
  wrapper["document"] = document;
  wrapper["saved_utc"] = utcNow();
  wrapper["site"] = ojson::parse(serializeSite(site));
  const std::string path = recoveryPathFor(documentPath);
  createFolders(recoveryFolder());
  AtomicWriteOptions options;
  options.keepBackup = false;  // the next write replaces it within seconds anyway
  writeFileAtomic(path, wrapper.dump(1) + "\n", options);
}

std::optional<RecoveredWork> findRecovery(const std::string& documentPath, std::string* problem) {
  if (problem) problem->clear();
  const std::string path = recoveryPathFor(documentPath);
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 && errno == ENOENT) return std::nullopt;
  std::string why;
  std::optional<RecoveredWork> work;
  if (const std::optional<std::string> text = readCapped(path, why)) {
    work = readRecovery(*text, absoluteDocumentPath(documentPath), why);
  }
  if (!work) {
    if (problem) *problem = "recovery file " + path + ": " + why;
    return std::nullopt;
  }
  work->recoveryPath = path;
  return work;
}

void discardRecovery(const std::string& documentPath) {
  const std::string path = recoveryPathFor(documentPath);
  if (::unlink(path.c_str()) != 0 && errno != ENOENT) {
    throw std::system_error(errno, std::generic_category(),
                            "cannot remove the recovery file '" + path + "'");
  }
}

}  // namespace vantage
