// One frame of a replay, the per-frame step shared by vantage-track (Replay) and the tool's
// verification (LiveVerification): what the DriftCompensator did on the frame, its
// sensor-only and corrected orientation and, with truth, the registration error with and
// without correction at the frame's check points (core/replay/check_points.h).
#pragma once

#include <cstdint>
#include <optional>

#include "core/replay/check_points.h"
#include "core/runtime/drift_corrector.h"

namespace vantage {

struct ReplayFrame {
  int64_t frameIndex = 0;
  int64_t tNs = 0;
  bool hasSensor = false;  // false before the source's first sensor sample
  Mat3 sensorR_VW = Mat3::Identity();
  Mat3 correctedR_VW = Mat3::Identity();
  DriftCorrection correction;  // after this frame
  int visible = 0, reliable = 0, used = 0;
  bool updated = false;
  int visualInliers = 0;  // the visual gyro's agreeing tracks on the frame, else 0
  double costUs = 0.0;    // the correction step (DriftCorrector::processFrame); 0 without sensor
  // With truth (and sensor):
  bool hasTruth = false;
  Mat3 trueR_VW = Mat3::Identity();
  int checkPoints = 0;  // used for the errors below (0: every grid point was excluded)
  RegistrationError uncorrected, corrected;
  double uncorrectedAzimuthErrorDeg = 0.0;  // sensor-only minus true azimuth, wrapped
};

// The record of the frame at tNs once the compensator has processed it: from `result` when
// it is that frame's (else nothing matched and the correction is `current`, the
// compensator's), the sensor-only orientation the matcher used for the frame (nullopt before
// the first sensor sample) and, with truth, the errors at the frame's check points.
// frameIndex is left 0 for the caller to set.
ReplayFrame recordFrame(const CheckPoints& checkPoints, int64_t tNs,
                        const std::optional<FrameResult>& result, const DriftCorrection& current,
                        const std::optional<Mat3>& sensorR_VW, const std::optional<Mat3>& trueR_VW);

}  // namespace vantage
