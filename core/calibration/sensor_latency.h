// The sensor's latency against the camera, from a recording (issue: "estimate the sensor's
// time offset against the camera ... cross-correlate the sensor's angular rate with the
// visual rotation rate", as Kalibr and online temporal calibration do).
//
// Between two frames a few apart the image moves by the head's turn; the sensor predicts
// that move from its orientations at the two frame times plus a lag L. The lag that makes the
// predicted moves agree best with the measured ones (phase correlation of the two frames) is
// the latency: sensor sample stamped t + L = orientation the camera had at t. Only changes
// of the turn rate tell lags apart (a steady turn moves the image the same for every L), so
// the recording needs the head to start and stop turning; a still head gives no estimate.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/io/recording.h"
#include "core/sensor/camera.h"
#include "core/sensor/sensor_calibration.h"

namespace vantage {

struct SensorLatencyOptions {
  int64_t fromFrame = 0;
  double seconds = 60.0;   // how much of the recording to use
  double searchMs = 60.0;  // lags tried: -searchMs .. +searchMs
  double stepMs = 0.5;     // grid step (after a 2 ms pass), refined by a parabola
  int downsample = 2;      // frames are shrunk by this factor for matching (1: full size)
  // Frames compared this many apart: a lag shows as the change of the turn rate over the
  // gap, so a longer gap shows it more, while the moves must stay well inside the frame.
  int pairGapFrames = 3;
  // The sensor's move is averaged over frame times shifted by -w..+w (5 steps): a noisy
  // sensor's per-sample noise (0.05 deg for the MEMS profile) would otherwise swamp the lag.
  double sensorSmoothMs = 10.0;
  double minShiftPx = 2.0;  // frame pairs whose image moved less carry no signal
  // Phase correlation is reliable for moves well inside the frame; faster pairs are left out.
  double maxShiftFraction = 0.2;
  double minResponse = 0.05;  // phase correlation peak below this: no clear move
  // Empty when valid, else what is wrong.
  std::string check() const;
};

struct SensorLatencyEstimate {
  bool ok = false;
  std::string why;  // when not ok: what was missing
  double latencyMs = 0.0;
  double sigmaMs = 0.0;  // from the spread over five blocks of the pairs (jackknife)
  int pairsUsed = 0;
  int pairsLookedAt = 0;
  double rmsAtBestPx = 0.0;           // measured vs predicted move at the estimate
  double rmsAtZeroPx = 0.0;           // ... and at no latency
  double scale = 1.0;                 // fitted gain of the sensor's moves (its scale-factor error)
  std::vector<double> lagsMs, rmsPx;  // the curve that was searched, in 2 ms steps
};

// Errors of the recording (unreadable frames) throw as FrameReader::read does.
SensorLatencyEstimate estimateSensorLatency(const Recording& recording,
                                            const CameraIntrinsics& camera,
                                            const SensorCalibration& calibration,
                                            const SensorLatencyOptions& options = {});

}  // namespace vantage
