// A frame's orientation from building edges traced on earlier frames (Trace mode,
// docs/authoring-tool.md): each traced edge lies on a great circle of the viewing sphere
// whose plane normal is known in W; the same edge, fitted in this frame through an
// approximate orientation R0, gives the circle's normal as the camera sees it. The rotation
// that carries the traced normals onto the seen ones is the frame's orientation (Wahba's
// problem, solved by SVD), so that a view turned away from where tracing started is drawn
// and clicked at the orientation the traced edges say, not at the sensor's, whose tilt and
// mounting errors would otherwise be traced into the model.
#pragma once

#include <string>
#include <vector>

#include "core/math/rotation.h"

namespace vantage {

// One edge: its circle's unit normal as traced (W) and as fitted in this frame, expressed
// in W through R0 (fitted normal n0: the camera sees R0 * n0). Both on the same side.
struct CircleObservation {
  Vec3 tracedW = Vec3::UnitY();
  Vec3 seenW = Vec3::UnitY();
  double weight = 1.0;  // > 0, e.g. the fit's edge points
};

struct ViewRegistrationOptions {
  // The circles' normals span two directions when some pair is at least this far apart;
  // else the rotation about their common normal is not observed and stays R0's.
  double minSpreadDeg = 10.0;
  double maxCorrectionDeg = 3.0;  // a larger correction is not believed: R0 stands
  double maxRmsDeg = 0.15;        // the circles must agree after the correction
};

struct ViewRegistration {
  bool ok = false;
  std::string why;               // "" when ok
  Mat3 R_VW = Mat3::Identity();  // the frame's orientation (R0 when not ok)
  double correctionDeg = 0;      // angle between R_VW and R0
  double rmsDeg = 0;             // of the circles' normals after the correction
  int circles = 0;               // observations used (after any left out)
  int axes = 0;                  // rotation axes observed: 3, or 2 with circles alike
};

// R_VW minimising sum w |R_VW tracedW - R0 seenW|^2 over the observations; with circles
// alike (one, or all within minSpreadDeg), the smallest correction of R0 that does. While
// they disagree (rms above maxRmsDeg) and more than 2 are left, the one that agrees least
// is left out (an edge fitted to another one nearby).
ViewRegistration registerView(const Mat3& R0_VW, const std::vector<CircleObservation>& circles,
                              const ViewRegistrationOptions& options = {});

}  // namespace vantage
