#include "core/replay/replay_frame.h"

namespace vantage {

ReplayFrame recordFrame(const CheckPoints& checkPoints, int64_t tNs,
                        const std::optional<FrameResult>& result, const DriftCorrection& current,
                        const std::optional<Mat3>& sensorR_VW,
                        const std::optional<Mat3>& trueR_VW) {
  ReplayFrame r;
  r.tNs = tNs;
  r.hasSensor = sensorR_VW.has_value();
  if (result && result->tNs == tNs) {
    r.correction = result->after;
    r.visible = result->visible;
    r.reliable = result->reliable;
    r.used = result->used;
    r.updated = result->updated;
    r.visualInliers = result->visualInliers;
    r.costUs = result->costUs;
  } else {
    r.correction = current;
  }
  if (sensorR_VW) {
    r.sensorR_VW = *sensorR_VW;
    r.correctedR_VW = r.correction.apply(*sensorR_VW);
  }
  if (trueR_VW && sensorR_VW) {
    r.hasTruth = true;
    r.trueR_VW = *trueR_VW;
    const FrameErrors e = checkPoints.measure(r.trueR_VW, r.sensorR_VW, r.correction);
    r.checkPoints = static_cast<int>(e.points.size());
    r.uncorrected = e.uncorrected;
    r.corrected = e.corrected;
    r.uncorrectedAzimuthErrorDeg =
        angleDiffDeg(toEuler(r.sensorR_VW).azimuthDeg, toEuler(r.trueR_VW).azimuthDeg);
  }
  return r;
}

}  // namespace vantage
