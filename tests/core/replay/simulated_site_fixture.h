// A site built from the simulator's truth for the replay tests: calibrated with the true
// mounting, its landmarks captured from a drift-free view at the start pose.
#pragma once

#include "core/sim/simulator.h"
#include "core/site/site.h"
#include "tests/core/scene_fixture.h"

namespace vantage::test {

inline Site siteFor(const Simulator& sim, int landmarks = 6) {
  Site site;
  site.name = "test spot";
  site.camera = sim.camera();
  const EulerZXY sv = toEuler(sim.R_VS().transpose());
  site.calibration.phiSVDeg = sv.rollDeg;
  site.calibration.psiSVDeg = sv.pitchDeg;
  site.calibration.thetaSVDeg = sv.azimuthDeg;
  site.calibration.thetaTWDeg = sim.thetaTWDeg();
  site.calibrationInfo.calibrated = true;
  const PanoramaCamera view(sim.options().panorama, sim.camera());
  site.landmarks = pickLandmarks(view, sim.trueR_VW(0), landmarks);
  return site;
}

}  // namespace vantage::test
