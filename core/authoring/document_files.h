// The files behind an open site: the project (or a bare site file), the site document and
// its undo stack, save, save-as, the validated export, and autosave to a recovery file with
// the offer to restore it. One object per opened file: opening another builds a new one.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/authoring/action_result.h"
#include "core/authoring/model_placement.h"
#include "core/authoring/project_file.h"
#include "core/authoring/recent_files.h"
#include "core/authoring/recovery_file.h"
#include "core/site/site_document.h"
#include "core/util/file_stamp.h"

namespace vantage {

// What open() reads before anything of the session changes.
struct OpenedFiles {
  // A bare site gets one named after it, on the source the site records it was authored on
  // (Site::authoredWith), else on the simulator with no panorama (the tool asks for one).
  Project project;
  std::string projectPath;  // absolute; "" for a bare site
  std::string sitePath;     // absolute
  Site site;
  std::optional<FileStamp> siteStamp;  // the site file's version that was read
};

// The source a bare site is run on: what it records it was authored on, else the simulator
// with no panorama named (its source then says so and the tool asks for one).
SourceSettings bareSiteSource(const Site& site);

class DocumentFiles {
 public:
  // Reads a project file, or a site file (anything whose "format" is not
  // "vantage-project"). Throws ProjectFileError or SiteFileError naming the file.
  static OpenedFiles read(const std::string& path);

  // Looks for a recovery file of the site and records the file in `recent`, which must
  // outlive this object.
  DocumentFiles(OpenedFiles files, RecentFiles& recent);

  const Project& project() const { return project_; }
  const std::string& projectPath() const { return projectPath_; }  // "" for a bare site
  const std::string& sitePath() const { return sitePath_; }
  // What the project's relative paths (source, models) resolve against.
  const std::string& basePath() const { return projectPath_.empty() ? sitePath_ : projectPath_; }
  // The wireframe model files to draw: the project's (placed as it says) and the site's.
  std::vector<PlacedModelFile> modelFiles() const;
  // A bare site: no project file, so source settings and models are not saved (the source
  // the operator chooses is recorded in the site, Site::authoredWith).
  bool bare() const { return projectPath_.empty(); }
  // Runs a command made on the project (core/authoring/project_commands.h) on the
  // document's undo stack: the only way the project's source and models change besides
  // setSourceSettings.
  template <typename Make>
  void executeOnProject(Make&& make) {
    document_.execute(make(project_));
  }
  SiteDocument& document() { return document_; }
  const SiteDocument& document() const { return document_; }
  const Site& site() const { return document_.site(); }
  // The site or the project's settings differ from the files.
  bool dirty() const { return document_.dirty() || projectChanged(); }
  std::string title() const;  // "demo - site.json * - Vantage"

  // Writes the site atomically (and the project when it differs from its file).
  Status save();
  // Saves the site under a new path; an open project is pointed at it and saved too.
  Status saveSiteAs(const std::string& sitePath);
  // Writes the site file to `path` (atomically) after checking it as the runtime will
  // (validateSite); when it is not valid nothing is written and the reason names every
  // problem with its JSON pointer. The document stays on its own path.
  Status exportSite(const std::string& path) const;
  // The source the project runs (saved with the project).
  void setSourceSettings(const SourceSettings& settings);

  // A recovery file found at open, until restored or dismissed; and what was wrong with
  // one that could not be read ("" when none).
  const std::optional<RecoveredWork>& recovery() const { return recovery_; }
  const std::string& recoveryProblem() const { return recoveryProblem_; }
  // An undoable replacement of the site (the session's restoreRecovery() also takes
  // theta_VW^0 from it).
  void restoreRecovery();
  void dismissRecovery();  // deletes the recovery file
  // The operator chose to lose the unsaved work: the recovery file goes too.
  void discardUnsavedWork();
  // Writes the recovery file when there is unsaved work and intervalSec has passed since
  // the last write (nowSec: a monotonic clock); removes it when undone back to the saved state.
  Status autosave(double nowSec, double intervalSec);

 private:
  RecentFiles& recent_;
  Project project_;
  std::string projectPath_, sitePath_;
  // The project differs from what was read or saved (always false for a bare site).
  bool projectChanged() const;

  std::optional<FileStamp> siteStamp_;  // the version on disk this document was read or saved as
  std::string savedProjectText_;        // serializeProject of the project as read or saved
  SiteDocument document_;
  std::optional<RecoveredWork> recovery_;
  std::string recoveryProblem_;
  double lastAutosaveS_ = -1.0;
  uint64_t autosavedRevision_ = 0;
  bool recoveryWritten_ = false;
};

}  // namespace vantage
