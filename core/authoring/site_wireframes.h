// The wireframe models of the open site (the project's and the site's), their vertices as
// the calibration assistant's known points, and their projection at an orientation.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/site/site_document.h"
#include "core/vision/wireframe.h"

namespace vantage {

// A wireframe vertex as the assistant uses it: a point with a known world direction.
struct WireframeVertex {
  Vec3 pointW = Vec3::Zero();
  int pointId = 0;  // its index in vertices()
};

class SiteWireframes {
 public:
  // Loads the models; a model that does not load is listed in problems(). The site's camera
  // and viewpoint are read from `document`, which must outlive this object.
  SiteWireframes(const SiteDocument& document, const std::vector<std::string>& modelPaths);

  const std::vector<Wireframe>& models() const { return models_; }
  const std::vector<std::string>& problems() const { return problems_; }
  // The segments' end points, deduplicated to a millimetre.
  const std::vector<WireframeVertex>& vertices() const { return vertices_; }

  // The models drawn with the site's camera at its viewpoint with orientation R_VW.
  std::vector<Polyline2> polylinesAt(const Mat3& R_VW) const;
  // Where vertex `pointId` is drawn at R_VW; nullopt behind the camera.
  std::optional<Vec2> vertexPixel(int pointId, const Mat3& R_VW) const;

 private:
  const SiteDocument& document_;
  std::vector<Wireframe> models_;
  std::vector<std::string> problems_;
  std::vector<WireframeVertex> vertices_;
};

}  // namespace vantage
