// The Site panel's edits of the open spot (docs/authoring-tool.md, "Site panel"): the camera,
// the simulator's panorama, sensor profile and seed, the matcher settings, the models (added,
// removed, their units, up axis and placement) and the viewpoint; and, for a bare site, the
// source it runs on. Each change is a command on the site document's undo stack (the
// project's settings through core/authoring/project_commands.h), so undo and redo work and
// Save writes them. sync() keeps the source and the wireframes in step with the document
// after any change, undo and redo included.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/authoring/action_result.h"
#include "core/authoring/assistant_observations.h"
#include "core/authoring/calibration_workflow.h"
#include "core/authoring/document_files.h"
#include "core/authoring/landmark_editor.h"
#include "core/authoring/operator_messages.h"
#include "core/authoring/site_wireframes.h"
#include "core/authoring/source_feed.h"
#include "core/authoring/verification_run.h"

namespace vantage {

// What a change of the camera or of the template size N does to landmarks captured already
// (their templates were sampled through that camera at that size).
enum class LandmarkPolicy {
  kRefuse,     // nothing changes while there are landmarks; the reason says what to do
  kRecapture,  // one undo step: the change, and every landmark captured again from the
               // shown frame (of the new camera) at the calibrated orientation
};

// A model as the Site panel lists it: the project's (placed as it says) or the site file's
// own (as they are in the file).
struct SiteModelRow {
  std::string path;          // as stored (relative to the project or the site file)
  std::string absolutePath;  // as read
  bool inSiteFile = false;   // one of the site's `models` (no placement of its own)
  ModelPlacement placement;
  size_t segments = 0;  // what it draws; 0 when it did not load
  std::string problem;  // why it did not load, "" when it did
};

class SiteSetup {
 public:
  // The arguments must outlive this object.
  SiteSetup(DocumentFiles& files, SourceFeed& source, SiteWireframes& wireframes,
            const CalibrationWorkflow& calibration, const LandmarkEditor& landmarks,
            AssistantObservations& assistant, VerificationRun& verification,
            OperatorMessages& messages);

  // --- camera
  // What a camera change would do to the landmarks, said before it is made ("" when the
  // site has none): "3 landmarks were captured through this camera: ...".
  std::string cameraChangeEffect() const;
  // Sets the site's camera. With landmarks, kRefuse refuses (the reason is
  // cameraChangeEffect()) and kRecapture restarts the source with the new camera and, at its
  // first frame, sets the camera and recaptures every landmark in one undo step (those not
  // in that frame are disabled until recaptured, and named in a message). With a recording
  // as the source the camera must be the recording's.
  Status setCamera(const CameraIntrinsics& camera, LandmarkPolicy policy);
  // The camera of an OpenCV or Kalibr calibration file (core/io/camera_import.h), set as above.
  Status setCameraFromFile(const std::string& path, LandmarkPolicy policy);
  // The camera of a recapture waiting for its first frame; cancel goes back to the old one.
  const std::optional<CameraIntrinsics>& pendingCamera() const { return pendingCamera_; }
  void cancelCameraChange();
  // The camera of the project's recording (for "use the recording's camera").
  Result<CameraIntrinsics> recordingCamera() const;

  // --- matcher (N, m, n, score, thresholds, mode)
  // Sets the matcher settings. A new template size N with landmarks: kRefuse refuses,
  // kRecapture recaptures them at N from the shown frame in the same undo step, removing
  // those not in it (a template of another size cannot be kept), named in a message.
  Status setMatcher(const SiteMatcher& matcher, LandmarkPolicy policy);
  std::string templateSizeChangeEffect() const;

  // --- the simulator (saved in the project; a bare site records its panorama)
  Status setPanorama(const std::string& path);
  Status setSensorProfile(const std::string& profile);
  Status setSeed(uint64_t seed);

  // --- a bare site's source
  // A bare site that records no source: it runs on nothing until the operator chooses one.
  bool needsSource() const;
  // Runs a bare site on this panorama or recording (the path absolute or relative to the
  // working folder) and records it in the site (Site::authoredWith): one undo step. A
  // recording must be of the site's camera.
  Status chooseSource(AuthoredWith::Kind kind, const std::string& path);

  // --- models
  std::vector<SiteModelRow> models() const;
  // Adds a .gltf/.glb file: to the project (relative to it when inside its folder); a bare
  // site keeps it in the site file, which names only files inside the site's folder.
  Status addModel(const std::string& path);
  Status removeModel(size_t index);  // an index into models()
  // Draws the model file at absolutePath as it is now (written anew, e.g. by Trace mode).
  void reloadModel(const std::string& absolutePath);
  // Units, up axis and placement of a project model; consecutive calls for one model merge
  // into one undo step.
  Status setModelPlacement(size_t index, const ModelPlacement& placement);

  // --- the viewpoint, in W (metres); consecutive calls merge into one undo step
  Status setViewpoint(const Vec3& viewpointW);
  // The viewpoint in model `index`'s own coordinates (its units and axes), and set from them.
  std::optional<Vec3> viewpointInModel(size_t index) const;
  Status setViewpointInModel(size_t index, const Vec3& pFile);

  // Restarts the source when the project's source settings or the site's camera differ from
  // what it runs with (at the shown frame), draws the document's models when they changed,
  // and finishes a camera recapture at the first frame of the new camera. The session calls
  // it after every change and every frame.
  void sync();

 private:
  void finishCameraChange();
  void onGeometryChanged();

  DocumentFiles& files_;
  SourceFeed& source_;
  SiteWireframes& wireframes_;
  const CalibrationWorkflow& calibration_;
  const LandmarkEditor& landmarks_;
  AssistantObservations& assistant_;
  VerificationRun& verification_;
  OperatorMessages& messages_;
  std::optional<CameraIntrinsics> pendingCamera_;
  Vec3 drawnViewpointW_ = Vec3::Zero();
};

}  // namespace vantage
