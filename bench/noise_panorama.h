// A synthetic textured panorama for the benchmarks: blurred uniform noise, 2048 x 1024, so
// that every view has corners and templates everywhere and no data file is needed.
#pragma once

#include <memory>
#include <opencv2/imgproc.hpp>

#include "core/sensor/panorama.h"

namespace vantage::bench {

inline std::shared_ptr<const Panorama> noisePanorama(uint64_t seed, double blurSigmaPx) {
  cv::Mat noise(1024, 2048, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), blurSigmaPx);
  cv::normalize(noise, noise, 0, 255, cv::NORM_MINMAX);
  return std::make_shared<Panorama>(Panorama::fromImage(noise, "noise"));
}

}  // namespace vantage::bench
