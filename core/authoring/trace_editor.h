// Trace mode (docs/authoring-tool.md, "Trace mode"): a wireframe model of the buildings at a
// spot that has none, traced on the shown frame. Each click is a world direction (through
// the camera at the view's orientation: calibrated, or the manual head's); clicks make
// polylines along building edges; each segment snaps to the image edge under it
// (core/vision/great_circle_edge.h, as vantage-trace refine does on a panorama) on the
// frame it is traced on, and later frames are registered to the snapped segments
// (core/vision/view_registration.h); the polylines at their distances make a glTF model saved into
// the spot's folder and added to its models. Every edit is a command on the site document's
// undo stack, so Ctrl+Z undoes a traced vertex as it undoes a landmark.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/authoring/action_result.h"
#include "core/authoring/calibration_workflow.h"
#include "core/authoring/document_files.h"
#include "core/authoring/site_setup.h"
#include "core/authoring/source_feed.h"
#include "core/vision/great_circle_edge.h"
#include "core/vision/view_registration.h"
#include "core/vision/wireframe.h"

namespace vantage {

// Where a traced edge lies in depth (the overlay from the viewpoint does not depend on it):
// at one distance from the viewpoint, on the ground (a level plane the eye is distanceM
// above: a kerb, the foot of a wall), or on a facade (an upright plane distanceM away,
// facing the viewpoint across the polyline's middle: a window row, a roof line).
enum class TraceSurface { kDistance, kGround, kFacade };

// One traced polyline: the directions clicked, from the viewpoint.
struct TracePolyline {
  std::vector<Vec3> verticesW;  // unit directions, W frame, as clicked or dragged
  double distanceM = 100.0;     // kDistance: from the viewpoint; kGround: the eye's height
                                // above the ground; kFacade: the facade's distance
  TraceSurface surface = TraceSurface::kDistance;
  bool operator==(const TracePolyline& o) const {
    return verticesW == o.verticesW && distanceM == o.distanceM && surface == o.surface;
  }
};

// Each direction's distance from the viewpoint on `surface` (W frame, y up), or why one
// cannot lie on it: on the ground, a direction must look 1 deg or more below the horizon; on
// a facade, within 80 deg of its normal.
Result<std::vector<double>> distancesOnSurfaceM(const std::vector<Vec3>& directionsW,
                                                TraceSurface surface, double distanceM);

// What the undo stack swaps: every polyline, and which one the clicks extend.
struct TraceState {
  std::vector<TracePolyline> polylines;
  int open = -1;  // index of the polyline being drawn; -1: the next click starts one
  bool operator==(const TraceState& o) const { return polylines == o.polylines && open == o.open; }
};

// A traced vertex: polyline index and vertex index in it.
using TraceVertex = std::pair<int, int>;

// One segment as the image view draws it at an orientation.
struct TraceSegmentDrawing {
  int polyline = 0, segment = 0;
  std::vector<Vec2> tracedPx;   // as clicked, along its great circle
  std::vector<Vec2> snappedPx;  // between the snapped vertices (fitted or not)
  bool fitted = false;
  std::string why;  // why not fitted, "" when fitted
};

class TraceEditor {
 public:
  static constexpr double kDefaultDistanceM = 100.0;  // vantage-trace's default

  // The arguments must outlive this object.
  TraceEditor(DocumentFiles& files, const SourceFeed& feed, const CalibrationWorkflow& calibration,
              SiteSetup& setup);

  // Trace mode: clicks in the image trace instead of calibrating or adding landmarks.
  bool mode() const { return mode_; }
  void setMode(bool on) { mode_ = on; }

  // The orientation clicks are taken at and the trace is drawn at: a typed one when set,
  // else the calibrated sensor at the shown frame, else the simulator's manual head; why
  // none is there otherwise. Once
  // segments traced on earlier frames are seen again, the shown frame is registered to them
  // (their circles fitted in it, registerView) and this is the registered orientation, so
  // that the sensor's tilt and mounting errors at a turned view do not go into the model.
  Result<Mat3> viewR_VW() const;
  // The shown frame's registration to the traced segments (update() makes it); nullptr
  // before update() ran on this frame or when it had nothing to register to.
  const ViewRegistration* registration() const;
  // An orientation typed in (roll, pitch, azimuth, deg: R_VW = fromEuler) that the shown
  // frame is taken to be at, for a camera with no sensor or before calibrating (a still
  // frame: a photograph, a paused recording); nullopt: back to the sensor's. Refused unless
  // finite with |pitch| < 90. A view setting, not an edit of the trace.
  const std::optional<EulerZXY>& typedOrientation() const { return typed_; }
  Status setTypedOrientation(const std::optional<EulerZXY>& typed);

  const TraceState& state() const { return state_; }
  // The distance new polylines get (metres, > 0).
  double newDistanceM() const { return newDistanceM_; }
  Status setNewDistanceM(double distanceM);
  // The snap's settings: searchPx 5 by default (a click on the frame is less sure than one
  // on vantage-trace's enlarged crops, 3). A change refits at the next update().
  const GreatCircleFitOptions& fitOptions() const { return fitOptions_; }
  Status setFitOptions(const GreatCircleFitOptions& options);

  // --- edits, one undo step each
  // Adds the direction seen at `pixel` of the shown frame to the open polyline, or starts
  // a polyline with it.
  Status click(const Vec2& pixel);
  // Enter or a double click: the open polyline is done (one of a single vertex is dropped).
  Status endPolyline();
  // Backspace: the last vertex of the open polyline, else of the last polyline; a polyline
  // left with no vertex goes.
  Status deleteLastVertex();
  // A drag: vertex v moves to the direction seen at `pixel`; consecutive moves of one vertex
  // are one undo step.
  Status moveVertex(const TraceVertex& v, const Vec2& pixel);
  // A polyline left with one vertex goes with it.
  Status deleteVertex(const TraceVertex& v);
  Status deletePolyline(int polyline);
  // Consecutive changes of one polyline's distance are one undo step.
  Status setDistanceM(int polyline, double distanceM);
  // The polyline's surface; distanceM becomes the ground's depth below the eye or the
  // facade's distance (one undo step). Refused, with why, when a vertex cannot lie on it.
  Status setSurface(int polyline, TraceSurface surface);
  Status clear();

  // --- selection (not part of the document)
  // The vertex drawn within nearPx of `pixel` at the view's orientation, the nearest.
  std::optional<TraceVertex> vertexNear(const Vec2& pixel, double nearPx) const;
  std::optional<TraceVertex> selected() const;
  void select(std::optional<TraceVertex> v) { selected_ = v; }

  // --- the snap
  // In Trace mode, on each new shown frame: registers the frame to the segments snapped on
  // earlier frames (at most kRegistrationFits of them fitted again here), then fits the
  // segments not snapped yet (new, edited, not seen or not fitted before, or after a change
  // of the snap's settings) at viewR_VW(), at most kFitsPerUpdate at a time so that the
  // frame loop stays quick (a fit of a 400 px segment takes about 0.4 ms on a 2-core VM). A
  // snapped segment keeps its fit: its edge is where it was traced, and later frames are
  // registered to it rather than it to them. The session calls it after every frame.
  static constexpr size_t kFitsPerUpdate = 12;
  static constexpr size_t kRegistrationFits = 8;
  void update();
  // The last fit of segment s of polyline p (from vertex s to s + 1).
  GreatCircleFit fitOf(int polyline, int segment) const;
  // Polyline p's vertices after the snap (snapPolyline of its fits).
  std::vector<Vec3> snapped(int polyline) const;
  size_t segmentCount() const;
  size_t fittedCount() const;
  // Every segment as drawn by the site's camera at R_VW.
  std::vector<TraceSegmentDrawing> drawingAt(const Mat3& R_VW) const;
  // Where vertex v is drawn at R_VW (as clicked); nullopt behind the camera.
  std::optional<Vec2> vertexPixel(const TraceVertex& v, const Mat3& R_VW) const;

  // --- the model
  // The snapped polylines of two vertices or more at their distances from the viewpoint
  // (on their surfaces), in W (core/vision/traced_wireframe.h); why not when a snapped vertex
  // cannot lie on its polyline's surface.
  Result<Wireframe> build(const std::string& name) const;
  // The file save() writes for `name`: <the spot's folder>/<name>.gltf.
  Result<std::string> modelPath(const std::string& name) const;
  // Writes build(name) atomically to modelPath(name) and adds it to the spot's models
  // (the Site panel's add, undoable), or reloads it when it is one of them already. A file
  // of that name is overwritten only when this trace wrote or loaded it (another model, or
  // one traced in an earlier session, is not lost). The path written.
  Result<std::string> save(const std::string& name);
  // Replaces the trace with the polylines of the model modelPath(name) (chains of segments
  // joined end to start; each vertex's direction from the viewpoint, the polyline at its
  // first vertex's distance), one undo step, so that a model traced earlier is edited and
  // saved again. The number of polylines.
  Result<size_t> load(const std::string& name);
  // The trace has polylines that differ from what was last saved or loaded (an empty one
  // has nothing to lose).
  bool unsaved() const;
  // The name last saved or loaded ("" before): Save (Ctrl+S) saves the model under it too.
  const std::string& savedName() const { return savedName_; }

 private:
  class Change;
  using SegmentKey = std::array<double, 6>;
  void apply(TraceState next, std::string description, std::string mergeKey = "");
  Result<Vec3> directionAt(const Vec2& pixel) const;
  Result<Mat3> sensorR_VW() const;  // typed, the calibrated sensor's or the manual head's
  void registerFrame(uint64_t serial);
  static SegmentKey keyOf(const Vec3& a, const Vec3& b);

  DocumentFiles& files_;
  const SourceFeed& feed_;
  const CalibrationWorkflow& calibration_;
  SiteSetup& setup_;
  TraceState state_;
  bool mode_ = false;
  double newDistanceM_ = kDefaultDistanceM;
  GreatCircleFitOptions fitOptions_ = defaultFitOptions();
  static GreatCircleFitOptions defaultFitOptions();
  std::optional<TraceVertex> selected_;
  // The fits by their segment's ends (a segment keeps its fit while unchanged), with the
  // serial of the frame each was fitted on (0: to be fitted again, e.g. new settings).
  struct SegmentFit {
    GreatCircleFit fit;
    uint64_t frameSerial = 0;
  };
  std::map<SegmentKey, SegmentFit> fits_;
  std::optional<EulerZXY> typed_;
  ViewRegistration registration_;
  uint64_t registeredSerial_ = 0;      // the frame registration_ is of; 0: none
  std::vector<std::string> ownPaths_;  // model files this trace wrote or loaded
  TraceState savedState_;              // as last saved or loaded
  std::string savedName_;
};

}  // namespace vantage
