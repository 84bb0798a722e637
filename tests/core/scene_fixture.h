// A real viewing spot for tests: the Portland rooftop panorama (city.exr, CC0, extracted by
// scripts/setup.sh), the paper's camera, and landmarks picked on a grid by template quality.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "core/sensor/panorama.h"
#include "core/vision/landmark.h"

namespace vantage::test {

inline std::shared_ptr<const Panorama> cityPanorama() {
  static std::shared_ptr<const Panorama> pano =
      std::make_shared<Panorama>(Panorama::load(std::string(VANTAGE_DATA_DIR) + "/city.exr"));
  return pano;
}

// Captures landmarks at R_VW from a rendered view: the best `count` grid points by
// texture x uniqueness, at least `spacingPx` apart, none with a weak-quality warning.
inline std::vector<Landmark> pickLandmarks(const PanoramaCamera& view, const Mat3& R_VW, int count,
                                           int firstId = 0, const CaptureOptions& options = {},
                                           double spacingPx = 70.0) {
  const cv::Mat frame = view.render(R_VW);
  const PinholeCamera camera(view.intrinsics());
  struct Candidate {
    Landmark lm;
    Vec2 px;
    double score;
  };
  std::vector<Candidate> candidates;
  for (int y = 60; y < frame.rows - 60; y += 20) {
    for (int x = 60; x < frame.cols - 60; x += 20) {
      const Vec2 px(x, y);
      auto lm = captureLandmark(frame, camera, R_VW, landmarkDirection(camera, px, R_VW), options);
      if (!lm || lm->quality.weakTexture || lm->quality.weakUniqueness) continue;
      candidates.push_back({*lm, px, lm->quality.texture * lm->quality.uniqueness});
    }
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
  std::vector<Landmark> picked;
  std::vector<Vec2> pickedPx;
  for (const Candidate& c : candidates) {
    if (static_cast<int>(picked.size()) == count) break;
    bool farEnough = true;
    for (const Vec2& p : pickedPx) farEnough = farEnough && (p - c.px).norm() >= spacingPx;
    if (!farEnough) continue;
    picked.push_back(c.lm);
    picked.back().id = firstId + static_cast<int>(picked.size()) - 1;
    pickedPx.push_back(c.px);
  }
  return picked;
}

}  // namespace vantage::test
