// The authoring tool without its window: a small facade over the parts of an open site,
// one concept each (core/authoring/):
//   files()        DocumentFiles: project and site paths, the site document, save, save-as,
//                  the validated export, autosave and recovery
//   source()       SourceFeed: the source on its worker thread and its playback, the shown
//                  frame and the sensor around it, the simulator's truth, the manual head
//   wireframes()   SiteWireframes: the models, their vertices, their projection
//   calibration()  CalibrationWorkflow: paper 5.2, theta_VW^0, capture, realign, theta_SV
//   assistant()    AssistantObservations: correspondences and the fit of the mounting
//   alignment()    AlignmentScore: the wireframe against the frame's edges, live, and the
//                  views kept as the head looks around
//   autoRefine()   AutoRefine: theta_SV (or the mounting) fitted to those views' edges
//   landmarks()    LandmarkEditor: paper 3.2-3.3, landmarks mode, edits, suggestions, coverage
//   verification() VerificationRun: the runtime's compensator on the shown frames
//   setup()        SiteSetup: the Site panel's edits (camera, simulator, matcher, models,
//                  viewpoint, a bare site's source), keeping source and models in step
//   trace()        TraceEditor: Trace mode, polylines clicked on the frame, snapped to its
//                  edges, saved as a glTF model of the spot
// and, living across opens, the recent files, the messages for the operator and the
// question before unsaved work is lost (unsavedWork()). open() builds the parts afresh.
// Actions either succeed or say why (Result, core/authoring/action_result.h); the GUI's
// views show this state and call these actions; tests drive the same actions without a
// display.
#pragma once

#include <cassert>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/authoring/action_result.h"
#include "core/authoring/alignment_score.h"
#include "core/authoring/assistant_observations.h"
#include "core/authoring/auto_refine.h"
#include "core/authoring/calibration_workflow.h"
#include "core/authoring/document_files.h"
#include "core/authoring/landmark_editor.h"
#include "core/authoring/new_spot.h"
#include "core/authoring/operator_messages.h"
#include "core/authoring/recent_files.h"
#include "core/authoring/remembered_folders.h"
#include "core/authoring/site_setup.h"
#include "core/authoring/site_wireframes.h"
#include "core/authoring/source_feed.h"
#include "core/authoring/trace_editor.h"
#include "core/authoring/unsaved_work_guard.h"
#include "core/authoring/verification_run.h"

namespace vantage {

struct AuthoringSessionOptions {
  double autosaveIntervalSec = 5.0;  // unsaved work goes to the recovery file this often
  double captureWindowSec = 0.2;     // R_ST^0 is the average of the samples over this window
  double sensorHistorySec = 10.0;    // samples kept for lookups at the displayed frame
  bool startPaused = false;          // the source starts paused (tests step it)
  bool pacedSource = true;           // false: frames as fast as the source gives them
  std::string recentFilesPath = RecentFiles::defaultStorePath();  // "" keeps them in memory
  // Where the file browsers' last folders are kept; "" keeps them in memory.
  std::string rememberedFoldersPath = RememberedFolders::defaultStorePath();
  // The operator's opt-in (vantage --allow-camera-pipeline): a live camera that is exactly
  // this GStreamer pipeline or URL is opened; any other one is refused as always.
  std::string allowedCameraPipeline;
};

class AuthoringSession {
 public:
  explicit AuthoringSession(const AuthoringSessionOptions& options = {});
  ~AuthoringSession();
  AuthoringSession(const AuthoringSession&) = delete;
  AuthoringSession& operator=(const AuthoringSession&) = delete;

  // Opens a project file, or a site file (then run on the default simulator settings), with
  // fresh parts. On failure the reason names the file and the session is unchanged. Does not
  // ask about unsaved work (unsavedWork().requestOpen does). An image or a recording folder
  // is not opened: it offers a new viewing spot from it instead (newSpotOffer()).
  Status open(const std::string& path);
  bool isOpen() const { return parts_ != nullptr; }
  // Counts the opens that succeeded: views ask a question once per opened file.
  uint64_t openCount() const { return openCount_; }
  std::string title() const;  // "demo - site.json * - Vantage"; "Vantage" when none is open

  // Takes the newest frame from the source, feeds the verification and writes the recovery
  // file when due. Never blocks on the source. nowSec: a monotonic clock in seconds.
  void update(double nowSec);
  // Blocks until the source has produced a newer frame, then update()s; for tests and
  // command-line drivers only. False when the source ended or failed.
  bool waitForFrame(double nowSec);

  // --- actions over several parts (menu, keys and buttons call these)
  // Saves (a trace saved as a model before goes to that model too); a failure becomes a
  // message for the operator. True when saved.
  bool trySave();
  void undo();
  void redo();
  // Restarts the source with new settings (kept in the project; saved with it); the
  // verification stops (its sensor history would go back in time).
  void setSource(const SourceSettings& settings);
  // The simulated head: scripted (HeadMotion) or turned by the operator, who takes over
  // where the head is now.
  void setManualHead(bool manual);
  // Restores the unsaved work found at open: an undoable replacement of the site.
  void restoreRecovery();
  // File > New viewing spot: writes the spot's project and site (writeNewSpot) and opens
  // the project, after asking about unsaved work when there is some.
  Result<SpotFiles> createSpot(const NewSpot& spot, bool replaceExisting);
  // What export says of the open site besides writing it: the site's own warnings
  // (siteWarnings) and, after a verification run, its landmarks on things that move.
  std::vector<SiteWarning> exportWarnings() const;

  // --- the parts of the open site; isOpen() only
  DocumentFiles& files() { return part(&Parts::files); }
  const DocumentFiles& files() const { return part(&Parts::files); }
  const Site& site() const { return files().site(); }
  SourceFeed& source() { return part(&Parts::source); }
  const SourceFeed& source() const { return part(&Parts::source); }
  const SiteWireframes& wireframes() const { return part(&Parts::wireframes); }
  CalibrationWorkflow& calibration() { return part(&Parts::calibration); }
  const CalibrationWorkflow& calibration() const { return part(&Parts::calibration); }
  AssistantObservations& assistant() { return part(&Parts::assistant); }
  const AssistantObservations& assistant() const { return part(&Parts::assistant); }
  AlignmentScore& alignment() { return part(&Parts::alignment); }
  const AlignmentScore& alignment() const { return part(&Parts::alignment); }
  AutoRefine& autoRefine() { return part(&Parts::autoRefine); }
  const AutoRefine& autoRefine() const { return part(&Parts::autoRefine); }
  LandmarkEditor& landmarks() { return part(&Parts::landmarks); }
  const LandmarkEditor& landmarks() const { return part(&Parts::landmarks); }
  VerificationRun& verification() { return part(&Parts::verification); }
  const VerificationRun& verification() const { return part(&Parts::verification); }
  SiteSetup& setup() { return part(&Parts::setup); }
  const SiteSetup& setup() const { return part(&Parts::setup); }
  TraceEditor& trace() { return part(&Parts::trace); }
  const TraceEditor& trace() const { return part(&Parts::trace); }

  // --- across opens
  UnsavedWorkGuard& unsavedWork() { return guard_; }
  OperatorMessages& messages() { return messages_; }
  RecentFiles& recentFiles() { return recent_; }
  RememberedFolders& folders() { return folders_; }
  // The new spot that the last open of an image or a recording folder offered, until taken
  // (the view shows it instead of a message).
  const std::optional<NewSpotOffer>& newSpotOffer() const { return offer_; }
  std::optional<NewSpotOffer> takeNewSpotOffer() { return std::exchange(offer_, std::nullopt); }

 private:
  // Everything of one open site, built together (in this order) and dropped together.
  struct Parts {
    Parts(OpenedFiles opened, RecentFiles& recent, OperatorMessages& messages,
          const AuthoringSessionOptions& options, std::shared_ptr<PanoramaCache> panoramas);
    DocumentFiles files;
    SiteWireframes wireframes;
    SourceFeed source;
    CalibrationWorkflow calibration;
    AssistantObservations assistant;
    AlignmentScore alignment;
    AutoRefine autoRefine;
    LandmarkEditor landmarks;
    VerificationRun verification;
    SiteSetup setup;
    TraceEditor trace;
  };
  template <typename T>
  T& part(T Parts::*member) const {
    assert(parts_);
    return (*parts_).*member;
  }
  void openReporting(const std::string& path);

  AuthoringSessionOptions options_;
  RecentFiles recent_;
  RememberedFolders folders_;
  OperatorMessages messages_;
  std::optional<NewSpotOffer> offer_;
  UnsavedWorkGuard guard_;
  std::shared_ptr<PanoramaCache> panoramas_;
  std::unique_ptr<Parts> parts_;
  uint64_t openCount_ = 0;
};

}  // namespace vantage
