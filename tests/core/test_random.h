// Seeded random draws shared by the core tests.
#pragma once

#include <random>

#include "core/math/rotation.h"

namespace vantage::test {

class Random {
 public:
  explicit Random(unsigned seed) : rng_(seed) {}
  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng_);
  }
  // A rotation drawn uniformly over SO(3).
  Mat3 rotation() {
    std::normal_distribution<double> n(0.0, 1.0);
    Quat q(n(rng_), n(rng_), n(rng_), n(rng_));
    return q.normalized().toRotationMatrix();
  }
  EulerZXY euler(double maxPitchDeg = 89.0) {
    return {uniform(-180, 180), uniform(-maxPitchDeg, maxPitchDeg), uniform(-180, 180)};
  }
  std::mt19937& engine() { return rng_; }

 private:
  std::mt19937 rng_;
};

}  // namespace vantage::test
