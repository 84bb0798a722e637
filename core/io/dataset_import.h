// Importers that turn public datasets into Vantage recordings (docs/recording-format.md,
// "Importers"): EuRoC/ASL folders, and TUM pose files as the orientation stream of an
// existing recording. Every frame conversion is written into meta.json's "provenance".
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/io/recording.h"

namespace vantage {

// The camera frame V from OpenCV's camera frame C (x right, y down, z forward):
// R_VC = diag(1, -1, -1) (docs/conventions.md).
Mat3 R_VFromOpenCvCamera();
// A y-up frame from a z-up one (x kept, y = old z, z = -old y): the matrix
// [1 0 0; 0 0 1; 0 -1 0]. EuRoC's world and the usual TUM worlds are z up, ours are y up.
Mat3 R_YUpFromZUp();

// Where an EuRoC import takes the sensor stream (sensor.csv, R_ST) from.
enum class EurocOrientation {
  kAuto,         // kGyro when mav0/imu0 exists, else kGroundTruth when it exists, else kNone
  kGyro,         // imu0's gyro integrated (drifts like a real sensor; bias not removed)
  kGroundTruth,  // state_groundtruth_estimate0's orientation: a sensor without error
  kNone,         // no sensor stream: sensor.csv has only its header
};

struct EurocImportOptions {
  std::string camera = "cam0";  // the camera folder under mav0/
  FrameStorage storage = FrameStorage::kPngSequence;
  EurocOrientation orientation = EurocOrientation::kAuto;
  // Intrinsics to use instead of the camera's sensor.yaml (required when it is missing).
  std::optional<CameraIntrinsics> intrinsics;
  // Dataset quaternions may be off unit norm by this much (they are printed with few
  // digits); they are normalised. Beyond it the import fails naming file and line.
  double quatNormTolerance = 1e-3;
};

// What an import did. notes lists the assumptions it made (also in provenance.notes).
struct ImportReport {
  int64_t frames = 0;
  int64_t sensorSamples = 0;
  int64_t truthSamples = 0;
  std::string sensorFrom;  // what sensor.csv holds: "gyro", "ground_truth", "none", "tum", "base"
  std::vector<std::string> notes;
};

// Converts an EuRoC/ASL sequence (the folder holding mav0/, or mav0/ itself) into a new
// recording folder outDir (which must not exist or be empty). Frames come from
// mav0/<camera>/data.csv and data/*.png, intrinsics and T_BS from mav0/<camera>/sensor.yaml,
// truth.csv (R_VW) from mav0/state_groundtruth_estimate0/data.csv when present, sensor.csv
// as options.orientation says. Frames: S = the IMU frame, T = W = EuRoC's world turned y up,
// R_VS = R_VC R_BC^T R_BI (C the OpenCV camera, B the body, I the IMU). Errors in the input
// throw RecordingError naming the file (relative to srcDir), line and field.
ImportReport importEuroc(const std::string& srcDir, const std::string& outDir,
                         const EurocImportOptions& options = {});

// One line of a TUM trajectory file, as written there: the body B's position and
// orientation in the file's world U, q_UB mapping body coordinates into the world
// (p_U = R(q_UB) p_B + position), i.e. our R_UB.
struct TumPose {
  int64_t tNs = 0;
  Vec3 position = Vec3::Zero();  // metres
  Quat q_UB = Quat::Identity();  // normalised
};

// Reads "timestamp tx ty tz qx qy qz qw" lines (timestamp in seconds, converted exactly to
// ns; fields separated by spaces or tabs; '#' comments and blank lines skipped). Throws
// RecordingError naming file, line and field for a wrong field count, a non-number, a
// non-finite value, time not strictly increasing, or a quaternion off unit norm by more
// than quatNormTolerance.
std::vector<TumPose> readTumPoses(const std::string& file, double quatNormTolerance = 1e-3);

enum class TumTarget {
  kTruth,   // the poses become truth.csv (R_VW); the base's sensor.csv is kept
  kSensor,  // the poses become sensor.csv (R_ST); the base's truth.csv is kept
};

struct TumImportOptions {
  TumTarget target = TumTarget::kTruth;
  // Our body frame X (V for kTruth, S for kSensor) from the file's body frame B. Default:
  // B is an OpenCV camera (TUM RGB-D's poses are of the optical centre), R_VFromOpenCvCamera.
  Mat3 R_XB = R_VFromOpenCvCamera();
  // Our reference frame Y (W for kTruth, T for kSensor) from the file's world U. A TUM file
  // does not say which way is up; the default assumes z up, R_YUpFromZUp. Check yours.
  Mat3 R_YU = R_YUpFromZUp();
  int64_t timeOffsetNs = 0;  // added to the file's times to put them on the base's clock
  FrameStorage storage = FrameStorage::kPngSequence;  // of the new recording's frames
  double quatNormTolerance = 1e-3;
};

// A new recording outDir made of the base recording's frames, camera and other stream, with
// the TUM poses as its truth or sensor stream: R_XY = R_XB R_UB^T R_YU^T for each pose. PNG
// output copies the base's frames exactly (an .avi base is decoded once, losslessly stored);
// AVI output re-encodes. The base's simulation block is dropped (it no longer describes the
// streams). Throws RecordingError when no pose falls within the base's frame times (a clock
// mismatch: see timeOffsetNs).
ImportReport importTumPoses(const std::string& tumFile, const std::string& baseDir,
                            const std::string& outDir, const TumImportOptions& options = {});

}  // namespace vantage
