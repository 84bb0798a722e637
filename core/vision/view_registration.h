// A frame's orientation from building edges traced on earlier frames (Trace mode,
// docs/authoring-tool.md): each traced edge lies on a great circle of the viewing sphere
// whose plane normal is known in W; the same edge fitted in this frame through an
// approximate orientation R0 (the sensor's) gives where the frame sees it. The rotation
// that puts the seen arcs on the traced circles is the frame's orientation, so that a view
// turned away from where tracing started is drawn and clicked at the orientation the traced
// edges say, not at the sensor's, whose tilt and mounting errors would otherwise go into
// the model. Least squares over points along each seen arc (an arc's distance from its
// circle, in radians), corrected only about the axes the arcs pin well: one arc pins the
// turn across itself, its slope only loosely; edges that run alike leave the turn along
// them; those axes stay the sensor's. An arc that disagrees with the rest is left out.
#pragma once

#include <string>
#include <vector>

#include "core/math/rotation.h"

namespace vantage {

// One edge: its circle's unit normal as traced (W), and the arc the frame sees it on: the
// fitted circle's normal and the arc's ends, unit directions expressed in W through R0
// (the camera sees R0 * d).
struct CircleObservation {
  Vec3 tracedW = Vec3::UnitY();
  Vec3 seenNormalW = Vec3::UnitY();
  Vec3 seenFromW = Vec3::UnitX(), seenToW = Vec3::UnitZ();
  double rmsPx = 0.0;  // the fit's residual
};

struct ViewRegistrationOptions {
  double radPerPx = 1.0 / 500.0;  // the camera's angle per pixel
  double pointFloorPx = 0.3;      // no arc is trusted to better than this
  // An axis the arcs pin to better than this is corrected; the rest stay the sensor's (e.g.
  // the azimuth along roof lines, seen only in their slight convergence).
  double maxAxisSigmaDeg = 0.25;
  double maxCorrectionDeg = 3.0;  // a larger correction is not believed: R0 stands
  double maxArcRmsDeg = 0.1;      // an arc further than this from its circle turned by the
                                  // other arcs is left out while more than 2 remain; 2
                                  // this far from their joint fit are refused
};

struct ViewRegistration {
  bool ok = false;
  std::string why;               // "" when ok
  Mat3 R_VW = Mat3::Identity();  // the frame's orientation (R0 when not ok)
  double correctionDeg = 0;      // angle between R_VW and R0
  double rmsDeg = 0;             // of the arcs' points from their circles, after
  int circles = 0;               // arcs used (after any left out)
  int axes = 0;                  // rotation axes the arcs observe (the rest: the sensor's)
};

ViewRegistration registerView(const Mat3& R0_VW, const std::vector<CircleObservation>& circles,
                              const ViewRegistrationOptions& options = {});

}  // namespace vantage
