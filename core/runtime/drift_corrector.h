// Vision-based drift correction (paper sections 3.4 and 4), synchronous: one call per
// camera frame. DriftCompensator runs it on its own thread for the runtime.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/runtime/correction_filter.h"
#include "core/vision/landmark.h"
#include "core/vision/template_rotation.h"
#include "core/vision/visual_gyro.h"

namespace vantage {

enum class CorrectionMode {
  kPaper,  // eqs. (1)-(3): azimuth only
  kFull,   // azimuth, pitch and roll offsets from a least-squares fit of all matches
};

struct CompensatorOptions {
  int searchHalfWidthPx = 5;   // m: horizontal search +-m in the roll-removed target
  int searchHalfHeightPx = 3;  // n: vertical search +-n
  MatchOptions match;          // SSD or ZNCC, and the similarity threshold
  CorrectionMode mode = CorrectionMode::kPaper;
  int minReliable = 1;  // update only when at least this many landmarks are reliable
  // Outlier rejection: a landmark whose azimuth correction is further than
  // max(outlierMadFactor * 1.4826 * MAD, outlierFloorDeg) from the median is dropped.
  double outlierMadFactor = 3.0;
  double outlierFloorDeg = 0.05;
  // A single update larger than this is a jump (a mismatch): it is not applied.
  double maxStepDeg = 1.0;
  // Re-acquisition: after this many frames with landmarks in view but no update, search
  // +-reacquireHalfRangePx coarse-to-fine until enough landmarks agree again.
  bool reacquire = true;
  int lostAfterFrames = 10;
  int reacquireHalfRangePx = 50;
  double reacquireAgreementDeg = 0.3;  // reliable wide matches must agree within this
  // Full mode filters the offsets over time: between frames each may wander as a random
  // walk of this many deg per sqrt(s) (the sensor's drift, scale-factor and tilt errors),
  // and a match is taken as accurate to matchSigmaPx. A landmark whose innovation exceeds
  // innovationGateSigma is dropped, so a single landmark can update without a mismatch
  // pulling the view away.
  double azimuthWalkDegPerSqrtSec = 0.3;
  double tiltWalkDegPerSqrtSec = 0.1;
  double matchSigmaPx = 0.3;
  double innovationGateSigma = 6.0;
  // Full mode: the filter also estimates the sensor's azimuth gain (scale-factor) error and
  // drift rate (core/runtime/correction_filter.h), which carry the azimuth through sectors
  // with no landmark; the initial sigmas are of a MEMS-class sensor's errors. The azimuth
  // offset then wanders by the smaller walk: what the gain and the rate leave (measured in
  // docs/results.md, "How the defaults were chosen"; with the larger walk the gain came
  // out 2x the sensor's).
  bool azimuthModel = true;
  double modelledAzimuthWalkDegPerSqrtSec = 0.03;
  double gainSigma = 0.02;
  double rateSigmaDegPerSec = 0.02;
  double sensorNoiseDeg = 0.05;  // the sensor's white noise per reading and angle
  // Full mode: on frames where no landmark updates, the camera's own rotation since the last
  // frame (core/vision/visual_gyro.h), chained from the last frame that did, is weighed
  // against the filter's prediction by their variances, so that the correction follows the
  // sensor's tilt and noise through views without landmarks.
  bool visualGyro = true;
  VisualGyroOptions visualGyroOptions;
  // Full mode: each match also measures the template's in-plane rotation
  // (core/vision/template_rotation.h), so that one landmark observes roll as well as azimuth
  // and pitch. Its sigma is the fit's own, at least landmarkRollSigmaDeg (the template's
  // capture carries the roll error of its moment). A rotation beyond innovationGateSigma of
  // what the filter expects is left out; the landmark's direction is still used.
  // Off by default: measured, it helps with a MEMS-class sensor and can hurt with a
  // fibre-optic one (docs/results.md, "Roll from one landmark").
  bool landmarkRoll = false;
  double landmarkRollSigmaDeg = 0.2;

  // Empty when valid, else what is wrong.
  std::string check() const;
  // The full mode's filter with these walks and sigmas.
  CorrectionFilterOptions filterOptions() const;
};

// Offsets added to the sensor's Euler angles of R_VW: the corrected orientation is
// (phi + roll, psi + pitch, theta + azimuth). Paper mode only moves azimuth (theta_d).
// Full mode's filter adds its gain: the azimuth offset then moves by azimuthGain times the
// sensor's turn from referenceSensorAzimuthDeg, its azimuth at the frame of the offsets, so
// that the correction follows the sensor's scale-factor error between frames too.
struct DriftCorrection {
  double azimuthDeg = 0.0;
  double pitchDeg = 0.0;
  double rollDeg = 0.0;
  double azimuthGain = 0.0;
  double referenceSensorAzimuthDeg = 0.0;
  Mat3 apply(const Mat3& R_VW_sensor) const;
};

// What became of a landmark on one frame, for the operator: used, or why not.
enum class ObservationState {
  kOutOfView,       // its target does not fit inside the image
  kBelowThreshold,  // the best similarity is under MatchOptions::minSimilarity
  kOnWindowBorder,  // the peak is on the search window's edge: the error exceeds the window
  kOutlier,         // its correction disagrees with the other landmarks' (median / MAD test)
  kRejectedJump,    // the update it asks for is a jump: beyond maxStepDeg (paper mode) or
                    // the innovation gate against the filter's prediction (full mode)
  kTooFew,          // reliable, but fewer than minReliable landmarks agreed: no update
  kUsed,            // in this frame's update
};

struct LandmarkObservation {
  int id = 0;
  ObservationState state = ObservationState::kOutOfView;
  bool visible = false;   // its target fits inside the image
  bool reliable = false;  // matched with enough similarity, not on the window border
  bool used = false;      // reliable and not rejected as an outlier
  bool wideSearch = false;
  Vec2 predictedPx = Vec2::Zero();
  Vec2 observedPx = Vec2::Zero();                      // valid when reliable
  Eigen::Matrix2d axes = Eigen::Matrix2d::Identity();  // target axes in the image
  cv::Size targetSize;
  MatchResult match;
  double dAzimuthDeg = 0.0;  // eq. (2) for this landmark
  // Full mode with CompensatorOptions::landmarkRoll: the template's in-plane rotation in the
  // target (RotationMatch::angleDeg), when the fit converged, and whether the update used it.
  bool rollObserved = false, rollUsed = false;
  double rollDeg = 0.0, rollSigmaDeg = 0.0;
  double residualPx = 0.0;  // observed vs projected with the updated correction
  // kOutlier: how far its correction is from the others' median, and the bound it exceeded.
  double outlierOffDeg = 0.0, outlierBoundDeg = 0.0;
  // kRejectedJump: the step asked for (paper mode) or the innovation in sigmas (full mode).
  double jumpStepDeg = 0.0, innovationSigma = 0.0;
};

struct FrameResult {
  int64_t tNs = 0;
  int visible = 0, reliable = 0, used = 0;
  bool updated = false;
  bool reacquiring = false;  // the wide search ran on this frame
  // Full mode with CompensatorOptions::visualGyro: the visual gyro gave this frame's
  // rotation (its chain moved the prediction, or the correction where no landmark updated),
  // and how many tracks agreed (0 otherwise).
  bool visualRotation = false;
  int visualInliers = 0;
  DriftCorrection before, after;
  double costUs = 0.0;  // wall time of this correction step
  std::vector<LandmarkObservation> landmarks;
};

class DriftCorrector {
 public:
  DriftCorrector(const CameraIntrinsics& camera, std::vector<Landmark> landmarks,
                 const CompensatorOptions& options);

  // One frame (CV_8UC1 of the camera's size) with the sensor's R_VW at its time (eq. 5).
  FrameResult processFrame(int64_t tNs, const cv::Mat& image, const Mat3& R_VW_sensor);

  const DriftCorrection& correction() const { return correction_; }
  // Tracks one more landmark from the next frame on (the correction is kept).
  void addLandmark(const Landmark& landmark);
  // Replaces the correction; full mode then treats it as unknown (its filter restarts).
  void setCorrection(const DriftCorrection& c);
  const std::vector<Landmark>& landmarks() const { return landmarks_; }
  const CompensatorOptions& options() const { return options_; }
  const PinholeCamera& camera() const { return camera_; }
  bool lost() const { return framesWithoutUpdate_ >= options_.lostAfterFrames; }

 private:
  struct Tracked {
    const Landmark* landmark;
    TangentFrame tangent;
    RotationTemplate rotation;  // prepared for the in-plane rotation fit
  };
  bool observe(const Tracked& t, const cv::Mat& image, const Mat3& R_pred, bool wide,
               LandmarkObservation& obs);
  void rebuildTracked();
  bool updatePaper(FrameResult& r, const Mat3& R_sensor, bool wide);
  bool updateFull(FrameResult& r, const Mat3& R_sensor, bool wide);
  // correction_ from the filter, referred to the sensor's azimuth of the current frame.
  void takeFilterCorrection();
  // Moves the chain by the visual gyro's rotation to this frame and the correction to the
  // chain's and the filter's estimates weighed together (fitPriorCovarianceRad2_ their
  // covariance). Without a rotation from the images the chain follows the sensor.
  void stepVisualGyro(FrameResult& r, const cv::Mat& image, const Mat3& R_sensor);

  PinholeCamera camera_;
  std::vector<Landmark> landmarks_;
  std::vector<Tracked> tracked_;
  CompensatorOptions options_;
  DriftCorrection correction_;
  CorrectionFilter filter_;  // full mode
  // The visual gyro's chain: the orientation from the last update on, and the variance of
  // each of its axes (rad^2); the fit's covariance of the last update starts it.
  std::optional<VisualGyro> gyro_;
  std::optional<Mat3> chainR_;
  Eigen::Vector3d chainVarianceRad2_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d lastFitCovarianceRad2_ = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d fitPriorCovarianceRad2_ = Eigen::Matrix3d::Identity();  // this frame's
  int previousUsed_ = 0;                 // landmarks the previous frame's update used (0: none)
  Mat3 lastSensorR_ = Mat3::Identity();  // the previous frame's sensor orientation
  std::optional<int64_t> lastTNs_;
  std::optional<double> lastSensorAzimuthDeg_;
  int framesWithoutUpdate_ = 0;
  cv::Mat target_;  // reused buffer
};

}  // namespace vantage
