// Wireframe building models for the calibration overlay (paper 5.2): glTF 2.0 files in the
// site's world frame (y up, metres), reduced to 3-D line segments, and their projection
// into a camera at the viewpoint.
#pragma once
#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/sensor/camera.h"

namespace vantage {

// A model that cannot be read or used. what() names the file and, where there is one, the
// glTF object: "models/demo.gltf: meshes[2].primitives[0]: POSITION accessor missing".
class WireframeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct WireframeSegment {
  Vec3 aW = Vec3::Zero();  // world frame, metres
  Vec3 bW = Vec3::Zero();
};

struct Wireframe {
  std::string name;
  std::vector<WireframeSegment> segments;
};

// Loads a .gltf or .glb file. Line primitives (LINES, LINE_STRIP, LINE_LOOP) are taken as
// given; triangle primitives (TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN) are reduced to their
// feature edges (featureEdges). Node transforms of the default scene are applied.
Wireframe loadWireframe(const std::string& path, double featureAngleDeg = 30.0);

// The edges of a triangle mesh worth drawing: boundary edges (one face) and edges whose two
// faces' normals differ by more than featureAngleDeg. Coplanar interior edges are dropped.
std::vector<WireframeSegment> featureEdges(const std::vector<Vec3>& verticesW,
                                           const std::vector<std::array<int, 3>>& triangles,
                                           double featureAngleDeg = 30.0);

// Writes a wireframe as a glTF 2.0 file of LINES (one mesh, buffer embedded as a data URI),
// atomically (core/util/atomic_file.h).
void saveWireframeGltf(const Wireframe& wireframe, const std::string& path);

struct Polyline2 {
  std::vector<Vec2> pointsPx;
  int segmentIndex = -1;  // the wireframe segment it was drawn from (projectWireframe)
};

// The segments as seen by `camera` at viewpointW with orientation R_VW (P_C = R_VW (P_W -
// viewpointW)): clipped to the part in front of the camera, subdivided so that no piece is
// longer than maxStepPx (lens distortion bends straight lines), and cut to the image with a
// margin of marginPx. Segments entirely outside give nothing.
std::vector<Polyline2> projectWireframe(const Wireframe& wireframe, const PinholeCamera& camera,
                                        const Mat3& R_VW, const Vec3& viewpointW,
                                        double maxStepPx = 8.0, double marginPx = 64.0);

}  // namespace vantage
