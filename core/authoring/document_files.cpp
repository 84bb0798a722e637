#include "core/authoring/document_files.h"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/site/site_file.h"
#include "core/util/bounded_file.h"

namespace vantage {

namespace fs = std::filesystem;

namespace {

// A project file says so in its "format"; anything else is read as a site file (whose
// loader then names what is wrong with it). Project files are small: a larger file, or one
// that is not a regular file, is not one.
bool looksLikeProject(const std::string& path) {
  constexpr size_t kLargestProjectBytes = 1 << 20;
  std::string text;
  try {
    text = readFileBounded(path, kLargestProjectBytes);
  } catch (const FileReadError&) {
    return false;
  }
  const nlohmann::json doc = nlohmann::json::parse(text, nullptr, false);
  return doc.is_object() && doc.contains("format") && doc["format"] == "vantage-project";
}

std::string relativeTo(const std::string& path, const std::string& baseFile) {
  std::error_code ec;
  const fs::path rel = fs::relative(fs::absolute(path), fs::absolute(baseFile).parent_path(), ec);
  return ec || rel.empty() ? fs::absolute(path).string() : rel.generic_string();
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
  f.site = loadSite(f.sitePath);
  return f;
}

DocumentFiles::DocumentFiles(OpenedFiles files, RecentFiles& recent)
    : recent_(recent),
      project_(std::move(files.project)),
      projectPath_(std::move(files.projectPath)),
      sitePath_(std::move(files.sitePath)),
      document_(std::move(files.site)) {
  autosavedRevision_ = document_.revision();
  recovery_ = findRecovery(sitePath_, &recoveryProblem_);
  recent_.add(basePath());
}

std::vector<std::string> DocumentFiles::modelPaths() const {
  std::vector<std::string> paths;
  if (!projectPath_.empty()) {
    for (const std::string& m : project_.modelPaths)
      paths.push_back(resolveProjectPath(projectPath_, m));
  }
  for (const ModelRef& m : site().models)
    paths.push_back((fs::path(sitePath_).parent_path() / m.path).string());
  return paths;
}

std::string DocumentFiles::title() const {
  const std::string name =
      project_.name.empty() ? fs::path(sitePath_).stem().string() : project_.name;
  return name + " - " + fs::path(sitePath_).filename().string() + (dirty() ? " *" : "") +
         " - Vantage";
}

Status DocumentFiles::save() {
  const Status written = attempt([&] {
    saveSite(site(), sitePath_);
    if (!projectPath_.empty() && projectChanged_) saveProject(project_, projectPath_);
  });
  if (!written) return written;
  document_.markSaved();
  projectChanged_ = false;
  discardRecovery(sitePath_);
  recoveryWritten_ = false;
  autosavedRevision_ = document_.revision();
  return Done{};
}

Status DocumentFiles::saveSiteAs(const std::string& sitePath) {
  const std::string absolute = fs::absolute(sitePath).lexically_normal().string();
  const Status written = attempt([&] { saveSite(site(), absolute); });
  if (!written) return written;
  const std::string old = sitePath_;
  sitePath_ = absolute;
  if (!projectPath_.empty()) {
    project_.sitePath = relativeTo(absolute, projectPath_);
    const Status project = attempt([&] { saveProject(project_, projectPath_); });
    if (!project) return project;
  } else {
    recent_.add(absolute);
  }
  document_.markSaved();
  projectChanged_ = false;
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
  return attempt([&] { saveSite(site(), target); });
}

void DocumentFiles::setSourceSettings(const SourceSettings& settings) {
  project_.source = settings;
  projectChanged_ = !projectPath_.empty();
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
