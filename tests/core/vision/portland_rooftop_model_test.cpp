// The demo spot's model (models/portland-rooftop.gltf) sits on the building edges of the
// panorama it was traced from: drawn at the orientation a view was rendered at, its
// segments lie on the strongest nearby edges; drawn 1 deg off, they clearly do not.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <memory>

#include "core/vision/wireframe_alignment.h"

namespace vantage {
namespace {

const std::string kModel = std::string(VANTAGE_SOURCE_DIR) + "/models/portland-rooftop.gltf";
const std::string kCity = std::string(VANTAGE_DATA_DIR) + "/city.exr";

struct Offsets {
  double medianDeg = 0, p90Deg = 0;
  size_t samples = 0;
};

// Views every 40 deg of azimuth (not the ones vantage-trace check uses), pitched up toward
// the buildings, some rolled; the model drawn at the view's orientation turned by the
// given error.
Offsets measure(const Wireframe& model, const PanoramaCamera& renderer, double azimuthErrorDeg,
                double pitchErrorDeg) {
  const PinholeCamera camera(renderer.intrinsics());
  const double rollDeg[3] = {-6.0, 0.0, 8.0};
  const double pitchDeg[3] = {6.0, 14.0, 9.0};
  std::vector<double> all;
  for (int i = 0; i < 9; ++i) {
    const double azimuthDeg = -170.0 + 40.0 * i;
    const Mat3 truth = fromEuler(rollDeg[i % 3], pitchDeg[i % 3], azimuthDeg);
    const Mat3 drawn =
        fromEuler(rollDeg[i % 3], pitchDeg[i % 3] + pitchErrorDeg, azimuthDeg + azimuthErrorDeg);
    const auto off = edgeOffsetsPx(model, camera, drawn, Vec3::Zero(), renderer.render(truth));
    all.insert(all.end(), off.begin(), off.end());
  }
  Offsets out;
  out.samples = all.size();
  if (all.empty()) return out;
  std::sort(all.begin(), all.end());
  const double degPerPx = radToDeg(1.0 / renderer.intrinsics().fx);
  out.medianDeg = all[all.size() / 2] * degPerPx;
  out.p90Deg = all[(all.size() - 1) * 9 / 10] * degPerPx;
  return out;
}

TEST(PortlandRooftopModel, SitsOnTheBuildingEdges) {
  const Wireframe model = loadWireframe(kModel);
  ASSERT_GE(model.segments.size(), 15u);
  auto pano = std::make_shared<const Panorama>(Panorama::load(kCity));
  CameraIntrinsics k = CameraIntrinsics::paperCamera();
  k.distortion.k1 = -0.12;  // a real lens bends the lines; model and view must agree
  const PanoramaCamera renderer(pano, k);

  const Offsets right = measure(model, renderer, 0.0, 0.0);
  std::printf("true pose: median %.3f deg, p90 %.3f deg, %zu samples\n", right.medianDeg,
              right.p90Deg, right.samples);
  ASSERT_GT(right.samples, 500u);
  EXPECT_LE(right.medianDeg, 0.2);
  EXPECT_LE(right.p90Deg, 0.5);

  for (double errorDeg : {1.0, -1.0}) {
    const Offsets wrong = measure(model, renderer, errorDeg, 0.0);
    std::printf("azimuth %+.0f deg off: median %.3f deg, p90 %.3f deg\n", errorDeg, wrong.medianDeg,
                wrong.p90Deg);
    EXPECT_GE(wrong.medianDeg, 0.6);
  }
  // Most traced edges are vertical corners; a pitch error shows on the roof lines.
  const Offsets pitched = measure(model, renderer, 0.0, 1.0);
  std::printf("pitch +1 deg off: median %.3f deg, p90 %.3f deg\n", pitched.medianDeg,
              pitched.p90Deg);
  EXPECT_GE(pitched.p90Deg, 0.6);
}

}  // namespace
}  // namespace vantage
