#include "core/authoring/document_files.h"

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>

#include "core/site/site_file.h"
#include "core/util/bounded_file.h"
#include "core/util/bounded_json.h"
#include "core/util/file_lock.h"

namespace vantage {

namespace fs = std::filesystem;

namespace {

// How long a save waits for another writer of the file (vantage-site) to finish.
constexpr std::chrono::milliseconds kSaveLockWait{2000};

// A project file says so in its "format"; anything else is read as a site file (whose
// loader then names what is wrong with it). A file too large for a project that names the
// project format near its start is taken as one, so that the project reader says it is too
// large (a site file says "vantage-site" instead).
bool looksLikeProject(const std::string& path) {
  constexpr size_t kLargestProjectBytes = size_t{1} << 20;
  std::string text;
  try {
    text = readFileBounded(path, kLargestProjectBytes);
  } catch (const FileReadError&) {
    try {
      return readFilePrefix(path, SIZE_MAX, 4096).find("\"vantage-project\"") != std::string::npos;
    } catch (const FileReadError&) {
      return false;  // not a regular file: the site loader says so
    }
  }
  const std::optional<nlohmann::json> doc = parseJsonBounded(text, JsonLimits{}, nullptr);
  return doc && doc->is_object() && doc->contains("format") &&
         (*doc)["format"] == "vantage-project";
}

std::string relativeTo(const std::string& path, const std::string& baseFile) {
  std::error_code ec;
  const fs::path rel = fs::relative(fs::absolute(path), fs::absolute(baseFile).parent_path(), ec);
  return ec || rel.empty() ? fs::absolute(path).string() : rel.generic_string();
}

// The project as it would be saved; a project that cannot be written (a non-finite number)
// differs from any file.
std::string projectText(const Project& project) {
  try {
    return serializeProject(project);
  } catch (const ProjectFileError& e) {
    return std::string("unsavable: ") + e.what();
  }
}

// Runs a file operation; its typed error becomes the reason.
template <typename F>
Status attempt(F&& f) {
  try {
    f();
    return Done{};
  } catch (const std::exception& e) {
    return Failure{e.what()};
  }
}

}  // namespace

OpenedFiles DocumentFiles::read(const std::string& path) {
  OpenedFiles f;
  if (looksLikeProject(path)) {
    f.project = loadProject(path);
    f.projectPath = fs::absolute(path).lexically_normal().string();
    f.sitePath = resolveProjectPath(f.projectPath, f.project.sitePath);
  } else {
    f.sitePath = fs::absolute(path).lexically_normal().string();
    f.project.name = fs::path(f.sitePath).stem().string();
    f.project.sitePath = fs::path(f.sitePath).filename().string();
  }
  f.siteStamp = fileStampOf(f.sitePath);
  f.site = loadSite(f.sitePath);
  if (f.projectPath.empty()) f.project.source = bareSiteSource(f.site);
  return f;
}

SourceSettings bareSiteSource(const Site& site) {
  SourceSettings source;
  source.simulator.panorama.clear();  // never the demo's panorama without saying so
  if (!site.authoredWith) return source;
  if (site.authoredWith->kind == AuthoredWith::Kind::kRecording) {
    source.kind = SourceKind::kRecording;
    source.recordingPath = site.authoredWith->path;
  } else {
    source.simulator.panorama = site.authoredWith->path;
  }
  return source;
}

DocumentFiles::DocumentFiles(OpenedFiles files, RecentFiles& recent)
    : recent_(recent),
      project_(std::move(files.project)),
      projectPath_(std::move(files.projectPath)),
      sitePath_(std::move(files.sitePath)),
      siteStamp_(files.siteStamp),
      document_(std::move(files.site)) {
  if (!projectPath_.empty()) savedProjectText_ = projectText(project_);
  autosavedRevision_ = document_.revision();
  recovery_ = findRecovery(sitePath_, &recoveryProblem_);
  recent_.add(basePath());
}

std::vector<PlacedModelFile> DocumentFiles::modelFiles() const {
  std::vector<PlacedModelFile> files;
  for (const ProjectModel& m : project_.models)
    files.push_back({resolveProjectPath(basePath(), m.path), m.placement});
  for (const ModelRef& m : site().models)
    files.push_back({(fs::path(sitePath_).parent_path() / m.path).string(), {}});
  return files;
}

bool DocumentFiles::projectChanged() const {
  return !projectPath_.empty() && projectText(project_) != savedProjectText_;
}

std::string DocumentFiles::title() const {
  const std::string name =
      project_.name.empty() ? fs::path(sitePath_).stem().string() : project_.name;
  return name + " - " + fs::path(sitePath_).filename().string() + (dirty() ? " *" : "") +
         " - Vantage";
}

Status DocumentFiles::save() {
  const Status written = attempt([&] {
    // The lock keeps out vantage-site and other tools while the file is written; the stamp
    // catches a save by one of them since this document was read.
    const FileLock lock(sitePath_, kSaveLockWait);
    if (fileStampOf(sitePath_) != siteStamp_)
      throw std::runtime_error(
          sitePath_ +
          ": changed on disk by another program since it was opened here; not saved over "
          "it. Save site as... keeps this work under another name; reopening the file shows "
          "the other change");
    saveSite(site(), sitePath_);
    siteStamp_ = fileStampOf(sitePath_);
    if (projectChanged()) saveProject(project_, projectPath_);
  });
  if (!written) return written;
  document_.markSaved();
  if (!projectPath_.empty()) savedProjectText_ = projectText(project_);
  discardRecovery(sitePath_);
  recoveryWritten_ = false;
  autosavedRevision_ = document_.revision();
  return Done{};
}

Status DocumentFiles::saveSiteAs(const std::string& sitePath) {
  const std::string absolute = fs::absolute(sitePath).lexically_normal().string();
  const Status written = attempt([&] {
    const FileLock lock(absolute, kSaveLockWait);
    saveSite(site(), absolute);
    siteStamp_ = fileStampOf(absolute);
  });
  if (!written) return written;
  const std::string old = sitePath_;
  sitePath_ = absolute;
  if (!projectPath_.empty()) {
    project_.sitePath = relativeTo(absolute, projectPath_);
    const Status project = attempt([&] { saveProject(project_, projectPath_); });
    if (!project) return project;
    savedProjectText_ = projectText(project_);
  } else {
    recent_.add(absolute);
  }
  document_.markSaved();
  if (recoveryWritten_) discardRecovery(old);
  recoveryWritten_ = false;
  return Done{};
}

Status DocumentFiles::exportSite(const std::string& path) const {
  const std::string target = fs::absolute(path).lexically_normal().string();
  // The runtime's checks on the very bytes that will be saved, next to the target (model
  // paths are relative to its folder), before the target is touched.
  const std::string probe = target + ".validate.tmp";
  AtomicWriteOptions noBackup;
  noBackup.keepBackup = false;
  const Status probed = attempt([&] { saveSite(site(), probe, noBackup); });
  if (!probed) return probed;
  std::vector<SiteProblem> problems = validateSite(probe);
  std::error_code ec;
  fs::remove(probe, ec);
  if (!problems.empty()) return Failure{SiteFileError(target, std::move(problems)).what()};
  return attempt([&] {
    const FileLock lock(target, kSaveLockWait);
    saveSite(site(), target);
  });
}

void DocumentFiles::setSourceSettings(const SourceSettings& settings) {
  project_.source = settings;
}

void DocumentFiles::restoreRecovery() {
  if (!recovery_) return;
  document_.execute(
      commands::replaceSite(recovery_->site, "Restore unsaved work of " + recovery_->savedUtc));
  recovery_.reset();
}

void DocumentFiles::dismissRecovery() {
  if (!recovery_) return;
  discardRecovery(recovery_->documentPath);
  recovery_.reset();
}

void DocumentFiles::discardUnsavedWork() {
  discardRecovery(sitePath_);
  recoveryWritten_ = false;
}

Status DocumentFiles::autosave(double nowSec, double intervalSec) {
  if (lastAutosaveS_ < 0) lastAutosaveS_ = nowSec;
  if (nowSec - lastAutosaveS_ < intervalSec) return Done{};
  lastAutosaveS_ = nowSec;
  if (!document_.dirty()) {
    // Undone back to the saved state: the recovery file would only offer the saved site.
    if (recoveryWritten_) discardRecovery(sitePath_);
    recoveryWritten_ = false;
    return Done{};
  }
  if (document_.revision() == autosavedRevision_ && recoveryWritten_) return Done{};
  const Status written = attempt([&] { writeRecovery(sitePath_, site()); });
  if (!written) return written;
  recoveryWritten_ = true;
  autosavedRevision_ = document_.revision();
  return Done{};
}

}  // namespace vantage
