// The authoring tool without its window: the open project and its site document, the
// source running on its worker thread, the calibration workflow of paper 5.2 (choose
// R_VW^0, align, capture R_ST^0, tune theta_SV), the calibration assistant's
// correspondences, autosave to a recovery file, recent files and the question before
// unsaved work is discarded. The GUI's views show this state and call these functions;
// tests drive the same functions without a display.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/authoring/project_file.h"
#include "core/authoring/recent_files.h"
#include "core/authoring/recovery_file.h"
#include "core/calibration/calibration_assistant.h"
#include "core/io/source_runner.h"
#include "core/replay/live_verification.h"
#include "core/sensor/sensor_track.h"
#include "core/sim/head_pose_provider.h"
#include "core/site/site_document.h"
#include "core/vision/landmark_selector.h"
#include "core/vision/wireframe.h"

namespace vantage {

struct AuthoringSessionOptions {
  double autosaveIntervalSec = 5.0;  // unsaved work goes to the recovery file this often
  double captureWindowSec = 0.2;     // R_ST^0 is the average of the samples over this window
  double sensorHistorySec = 10.0;    // samples kept for lookups at the displayed frame
  bool startPaused = false;          // the source starts paused (tests step it)
  bool pacedSource = true;           // false: frames as fast as the source gives them
  std::string recentFilesPath = RecentFiles::defaultStorePath();  // "" keeps them in memory
};

// One azimuth sector of the coverage strip.
struct CoverageSector {
  double fromDeg = 0.0, toDeg = 0.0;  // azimuth, [-180, 180)
  int landmarks = 0;                  // enabled landmarks in it
};

enum class WorkflowStage {
  kAligning,  // the wireframe is drawn at R_VW^0; Space captures R_ST^0
  kTuning,    // the wireframe follows the calibrated sensor; theta_SV is tuned
};

struct CaptureResult {
  bool ok = false;
  std::string why;  // when !ok
  SensorAverage average;
  SensorCalibration calibration;
};

// What a question about unsaved work is for.
enum class GuardedAction { kNone, kOpen, kQuit };
enum class UnsavedAnswer { kSave, kDiscard, kCancel };

// A wireframe vertex as the assistant uses it: a point with a known world direction.
struct WireframeVertex {
  Vec3 pointW = Vec3::Zero();
  int pointId = 0;
};

class AuthoringSession {
 public:
  explicit AuthoringSession(const AuthoringSessionOptions& options = {});
  ~AuthoringSession();
  AuthoringSession(const AuthoringSession&) = delete;
  AuthoringSession& operator=(const AuthoringSession&) = delete;

  // --- files
  // Opens a project file, or a site file (then run on the default simulator settings).
  // Throws ProjectFileError, SiteFileError or WireframeError with the file named; the
  // session is unchanged then. Does not ask about unsaved work (see requestOpen).
  void open(const std::string& path);
  bool isOpen() const { return document_ != nullptr; }
  // Writes the site (and the project when there is one). Throws on failure.
  void save();
  // Saves the site under a new path; an open project is pointed at it and saved too.
  void saveSiteAs(const std::string& sitePath);
  bool dirty() const;
  const std::string& projectPath() const { return projectPath_; }  // "" for a bare site
  const std::string& sitePath() const { return sitePath_; }
  std::string title() const;  // "demo - site.json *"
  const Project& project() const { return project_; }
  SiteDocument& document() { return *document_; }
  const Site& site() const { return document_->site(); }
  void undo();
  void redo();
  RecentFiles& recentFiles() { return recent_; }

  // --- unsaved work
  // Opens `path` or quits, after asking when there is unsaved work: then
  // pendingQuestion() is set until answer() is called.
  void requestOpen(const std::string& path);
  void requestQuit();
  GuardedAction pendingQuestion() const { return pending_; }
  const std::string& pendingPath() const { return pendingPath_; }
  void answer(UnsavedAnswer answer);
  bool quitApproved() const { return quitApproved_; }
  // A recovery file found when the site was opened, until restored or dismissed.
  const std::optional<RecoveredWork>& recovery() const { return recovery_; }
  void restoreRecovery();  // an undoable replacement of the site
  void dismissRecovery();  // deletes the recovery file
  // Messages for the operator (failed open, save errors...), oldest first; the view pops them.
  std::vector<std::string> takeMessages();
  void report(std::string message) { messages_.push_back(std::move(message)); }

  // --- the source
  // Takes the newest frame from the worker and writes the recovery file when due. Never
  // blocks on the source. nowSec: a monotonic clock in seconds.
  void update(double nowSec);
  // Blocks until the worker has produced a newer frame, then update()s; for tests and
  // command-line drivers only. False when the source ended or failed.
  bool waitForFrame(double nowSec);
  SourceRunner* runner() { return runner_.get(); }
  std::string sourceError() const;
  // The frame being shown (empty before the first) and its time.
  const cv::Mat& frameImage() const { return frame_.step.image; }
  int64_t frameIndex() const { return frame_.step.frameIndex; }
  int64_t frameTNs() const { return frame_.step.frameTNs; }
  bool hasFrame() const { return frame_.serial > 0; }
  uint64_t frameSerial() const { return frame_.serial; }
  // The true R_VW of the shown frame when the source knows it.
  std::optional<Mat3> frameTruthR_VW() const;
  // Sensor output R_ST at the shown frame (interpolated), when there are samples.
  std::optional<Mat3> sensorAtFrame() const;
  int64_t sensorSamplesReceived() const { return samplesReceived_; }
  // Restarts the source with new settings (kept in the project; saved with it).
  void setSource(const SourceSettings& settings);
  // The simulated head: scripted (HeadMotion) or turned by the operator.
  bool manualHead() const { return project_.source.simulator.manualHead; }
  void setManualHead(bool manual);
  // Turns the manual head (no-op with a scripted head or another source).
  void turnHead(double dAzimuthDeg, double dPitchDeg);
  // The simulated sensor's true mounting while a simulator runs; nullopt otherwise.
  struct SimulatorTruth {
    Mat3 R_VS = Mat3::Identity();
    double thetaTWDeg = 0.0;
    double thetaSVDeg = 0.0;
  };
  std::optional<SimulatorTruth> simulatorTruth() const;

  // --- the calibration workflow (paper 5.2)
  WorkflowStage stage() const;
  double thetaVW0Deg() const { return thetaVW0Deg_; }
  void setThetaVW0Deg(double deg);
  // Picks theta_VW^0 so that the cue at `pixel` (seen with the wireframe at R_VW^0) is
  // centred horizontally.
  void centreCueAt(const Vec2& pixel);
  // Averages the sensor over the capture window ending at the shown frame and calibrates
  // (SensorCalibration::fromAlignment, keeping the current theta_SV): one undo step.
  CaptureResult capture();
  const std::optional<CaptureResult>& lastCapture() const { return lastCapture_; }
  // Back to aligning (the calibration stays until the next capture).
  void realign();
  void nudgeThetaSV(double deltaDeg);  // consecutive nudges merge into one undo step
  void setThetaSV(double deg);
  // The orientation the wireframe is drawn at: R_VW^0 while aligning, else the calibrated
  // sensor at the shown frame (R_VW^0 when there is no sensor sample yet).
  Mat3 overlayR_VW() const;
  // The sensor's calibrated orientation at the shown frame, when calibrated and sampled.
  std::optional<Mat3> calibratedR_VW() const;

  // --- wireframes
  const std::vector<Wireframe>& wireframes() const { return wireframes_; }
  const std::vector<std::string>& modelProblems() const { return modelProblems_; }
  std::vector<Polyline2> overlayPolylines() const;
  const std::vector<WireframeVertex>& vertices() const { return vertices_; }

  // --- the calibration assistant
  // Picks the wireframe vertex drawn nearest to `pixel` (within radiusPx) as the point of
  // the next observation; false when none is near.
  bool pickVertex(const Vec2& pixel, double radiusPx = 12.0);
  std::optional<int> pickedVertex() const { return pickedVertex_; }
  void clearPickedVertex() { pickedVertex_.reset(); }
  // Records where the picked vertex (or, with no vertex picked, the current landmark
  // point) is seen at `pixel` in the shown frame, with the sensor at that frame.
  bool addObservation(const Vec2& pixel);
  void newLandmarkPoint() { ++landmarkPointId_; }
  int landmarkPointId() const { return landmarkPointId_; }
  void removeLastObservation();
  void clearObservations();
  const std::vector<CalibrationObservation>& observations() const { return observations_; }
  const CalibrationFit& fit(CalibrationRefinement refinement);
  const std::optional<CalibrationFit>& lastFit() const { return lastFit_; }
  void applyFit();  // one undo step

  // --- landmarks (paper 3.2-3.3); they are captured at the calibrated orientation
  // Landmarks mode: clicks in the image add landmarks and the arrows nudge the selected one.
  bool landmarkMode() const { return landmarkMode_; }
  void setLandmarkMode(bool on) { landmarkMode_ = on; }
  // The clicked pixel refined: the strongest Shi-Tomasi corner within snapRadiusPx, at
  // sub-pixel precision (cv::cornerSubPix); the click itself when none is near.
  Vec2 refineLandmarkPixel(const Vec2& pixel, double snapRadiusPx = 4.0) const;
  // Captures a landmark at `pixel` of the shown frame (refined when snap) and adds it: one
  // undo step. The id, or nullopt with the reason in *why (not calibrated, near the border...).
  std::optional<int> addLandmarkAt(const Vec2& pixel, bool snap = true, std::string* why = nullptr);
  std::optional<int> selectedLandmark() const { return selectedLandmark_; }
  void selectLandmark(std::optional<int> id) { selectedLandmark_ = id; }
  const Landmark* landmark(int id) const;
  // Where a landmark is seen in the shown frame at the calibrated orientation.
  std::optional<Vec2> landmarkPixel(int id) const;
  void removeLandmark(int id);
  void renameLandmark(int id, const std::string& label);
  void setLandmarkEnabled(int id, bool enabled);
  // Captures the template again from the shown frame where the landmark is seen now.
  bool recaptureLandmark(int id, std::string* why = nullptr);
  // Moves the landmark by deltaPx in the shown frame and recaptures it there; consecutive
  // nudges of one landmark are one undo step.
  bool nudgeLandmark(int id, const Vec2& deltaPx, std::string* why = nullptr);
  // Suggestions of the automatic selector on the shown frame (chosen to fill the azimuth
  // sectors the existing landmarks leave empty); accepted ones become landmarks.
  const std::vector<LandmarkCandidate>& suggestions() const { return suggestions_; }
  int suggestLandmarks(int count);
  std::optional<int> acceptSuggestion(size_t index);
  void rejectSuggestion(size_t index);
  void clearSuggestions() { suggestions_.clear(); }
  // Enabled landmarks per azimuth sector (sectors of 360 / count deg from -180).
  std::vector<CoverageSector> landmarkCoverage(int sectors) const;
  // The azimuth span of the current view: centre and half width in degrees.
  std::pair<double, double> viewAzimuthSpanDeg() const;

  // --- export
  // Writes the site file to `path` (atomically) after checking it as the runtime will
  // (validateSite); throws SiteFileError naming every problem when it is not valid (nothing
  // is written then). The document stays on its own path.
  void exportSite(const std::string& path);

  // --- live verification: the DriftCompensator on the shown frames
  // Starts tracking the site's enabled landmarks (restarted with the current site); false
  // with the reason when not calibrated or without landmarks.
  bool startVerification(std::string* why = nullptr);
  void stopVerification();
  LiveVerification* verification() { return verification_.get(); }
  const LiveVerification* verification() const { return verification_.get(); }
  // The corrected orientation at the shown frame while verifying.
  std::optional<Mat3> correctedR_VW() const;
  // The wireframe at any orientation (e.g. the corrected one).
  std::vector<Polyline2> overlayPolylinesAt(const Mat3& R_VW) const;

 private:
  struct PanoramaCache;
  void startSource();
  void stopSource();
  void performOpen(const std::string& path);
  void autosave(double nowSec);
  void acceptFrame(RunnerFrame frame);
  void loadWireframes();

  AuthoringSessionOptions options_;
  RecentFiles recent_;
  std::string projectPath_, sitePath_;
  Project project_;
  bool projectChanged_ = false;
  std::unique_ptr<SiteDocument> document_;
  std::vector<Wireframe> wireframes_;
  std::vector<std::string> modelProblems_;
  std::vector<WireframeVertex> vertices_;

  std::shared_ptr<PanoramaCache> panoramas_;
  std::shared_ptr<ManualHeadPose> manualHead_;
  std::unique_ptr<SourceRunner> runner_;
  struct TruthSlot;
  std::shared_ptr<TruthSlot> truth_;  // written by the worker when it builds a simulator
  RunnerFrame frame_;
  std::deque<SensorSample> history_;
  std::vector<SensorSample> historyView_;  // history_ as a vector for lookups
  int64_t samplesReceived_ = 0;

  double thetaVW0Deg_ = 0.0;
  bool realigning_ = false;
  std::optional<CaptureResult> lastCapture_;

  std::optional<int> pickedVertex_;
  int landmarkPointId_ = 1000000;
  std::vector<CalibrationObservation> observations_;
  std::optional<CalibrationFit> lastFit_;

  cv::Mat greyFrame() const;
  std::optional<Landmark> captureAt(const Vec2& pixel, std::string* why) const;
  bool landmarkMode_ = false;
  std::optional<int> selectedLandmark_;
  std::vector<LandmarkCandidate> suggestions_;
  std::unique_ptr<LiveVerification> verification_;

  GuardedAction pending_ = GuardedAction::kNone;
  std::string pendingPath_;
  bool quitApproved_ = false;
  std::optional<RecoveredWork> recovery_;
  std::vector<std::string> messages_;
  double lastAutosaveS_ = -1.0;
  uint64_t autosavedRevision_ = 0;
  bool recoveryWritten_ = false;
};

}  // namespace vantage
