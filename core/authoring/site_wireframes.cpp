#include "core/authoring/site_wireframes.h"

#include <algorithm>
#include <cassert>
#include <iterator>

namespace vantage {

SiteWireframes::SiteWireframes(const SiteDocument& document,
                               const std::vector<std::string>& modelPaths)
    : document_(document) {
  for (const std::string& p : modelPaths) {
    try {
      models_.push_back(loadWireframe(p));
    } catch (const std::exception& e) {
      problems_.push_back(e.what());
    }
  }
  for (const Wireframe& w : models_) {
    for (const WireframeSegment& seg : w.segments) {
      for (const Vec3& p : {seg.aW, seg.bW}) {
        const bool known = std::any_of(vertices_.begin(), vertices_.end(),
                                       [&](const auto& v) { return (v.pointW - p).norm() < 1e-3; });
        if (!known) vertices_.push_back({p, static_cast<int>(vertices_.size())});
      }
    }
  }
}

std::vector<Polyline2> SiteWireframes::polylinesAt(const Mat3& R_VW) const {
  std::vector<Polyline2> out;
  const Site& site = document_.site();
  const PinholeCamera camera(site.camera);
  for (const Wireframe& w : models_) {
    std::vector<Polyline2> p = projectWireframe(w, camera, R_VW, site.viewpointW);
    out.insert(out.end(), std::make_move_iterator(p.begin()), std::make_move_iterator(p.end()));
  }
  return out;
}

std::optional<Vec2> SiteWireframes::vertexPixel(int pointId, const Mat3& R_VW) const {
  assert(pointId >= 0 && static_cast<size_t>(pointId) < vertices_.size());
  const Site& site = document_.site();
  const Projection p =
      PinholeCamera(site.camera)
          .project(R_VW * (vertices_[static_cast<size_t>(pointId)].pointW - site.viewpointW));
  if (p.status == ProjectionStatus::kBehindCamera) return std::nullopt;
  return p.pixel;
}

}  // namespace vantage
