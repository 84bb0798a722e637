#include "core/vision/traced_wireframe.h"

namespace vantage {

Wireframe tracedWireframe(const std::string& name, const std::vector<TracedLine>& lines,
                          const Vec3& viewpointW) {
  Wireframe w;
  w.name = name;
  for (const TracedLine& line : lines) {
    const std::vector<Vec3>& d = line.directionsW;
    auto at = [&line](size_t i) {
      return i < line.distancesM.size() ? line.distancesM[i] : line.distanceM;
    };
    for (size_t i = 0; i + 1 < d.size(); ++i) {
      w.segments.push_back(
          {viewpointW + d[i].normalized() * at(i), viewpointW + d[i + 1].normalized() * at(i + 1)});
    }
  }
  return w;
}

}  // namespace vantage
