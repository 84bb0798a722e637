// The ready projects' models (models/portland-rooftop.gltf for the demo, models/courtyard.gltf)
// sit on the building edges of the panoramas they were traced from: drawn at the orientation
// a view was rendered at, their segments lie on the strongest nearby edges; drawn 1 deg off,
// they clearly do not.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <memory>

#include "core/vision/wireframe_alignment.h"

namespace vantage {
namespace {

const std::string kModels = std::string(VANTAGE_SOURCE_DIR) + "/models/";
const std::string kData = std::string(VANTAGE_DATA_DIR) + "/";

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

struct Bounds {
  size_t minSegments;
  double medianDeg, p90Deg;
};

// The model drawn at the true pose, 1 deg off in azimuth either way, and 1 deg off in pitch.
void checkModel(const std::string& model, const std::string& panorama, const Bounds& bounds) {
  const Wireframe w = loadWireframe(kModels + model);
  ASSERT_GE(w.segments.size(), bounds.minSegments);
  auto pano = std::make_shared<const Panorama>(Panorama::load(kData + panorama));
  CameraIntrinsics k = CameraIntrinsics::paperCamera();
  k.distortion.k1 = -0.12;  // a real lens bends the lines; model and view must agree
  const PanoramaCamera renderer(pano, k);

  const Offsets right = measure(w, renderer, 0.0, 0.0);
  std::printf("%s, true pose: median %.3f deg, p90 %.3f deg, %zu samples\n", model.c_str(),
              right.medianDeg, right.p90Deg, right.samples);
  ASSERT_GT(right.samples, 500u);
  EXPECT_LE(right.medianDeg, bounds.medianDeg);
  EXPECT_LE(right.p90Deg, bounds.p90Deg);

  for (double errorDeg : {1.0, -1.0}) {
    const Offsets wrong = measure(w, renderer, errorDeg, 0.0);
    std::printf("azimuth %+.0f deg off: median %.3f deg, p90 %.3f deg\n", errorDeg, wrong.medianDeg,
                wrong.p90Deg);
    EXPECT_GE(wrong.medianDeg, 0.6);
  }
  // A pitch error shows on the roof lines.
  const Offsets pitched = measure(w, renderer, 0.0, 1.0);
  std::printf("pitch +1 deg off: median %.3f deg, p90 %.3f deg\n", pitched.medianDeg,
              pitched.p90Deg);
  EXPECT_GE(pitched.p90Deg, 0.6);
}

TEST(ReadyModels, PortlandRooftopSitsOnTheBuildingEdges) {
  checkModel("portland-rooftop.gltf", "city.exr", {15, 0.2, 0.5});
}

TEST(ReadyModels, CourtyardSitsOnTheBuildingEdges) {
  checkModel("courtyard.gltf", "courtyard.exr", {15, 0.2, 1.0});
}

}  // namespace
}  // namespace vantage
