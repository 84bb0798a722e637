// Camera intrinsics from the calibration files other tools write:
//   - OpenCV's, as cv::FileStorage writes them in YAML or JSON (its calibration sample's
//     camera_matrix, distortion_coefficients, image_width, image_height);
//   - Kalibr's camchain YAML (cam0: camera_model pinhole, intrinsics [fu fv pu pv],
//     distortion_model radtan, distortion_coeffs [k1 k2 r1 r2], resolution [w h]).
// Both describe OpenCV's camera frame and distortion model, which are Vantage's unchanged
// (docs/conventions.md, "Camera and image"), so the numbers are taken as they are.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

#include "core/sensor/camera.h"

namespace vantage {

// A calibration file that cannot be used. what() names the file and the field:
// "calib.yaml: camera_matrix.data[0] (fx): not a finite number (.Nan)".
class CameraImportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class CameraFileFormat { kOpenCvYaml, kOpenCvJson, kKalibrYaml };

// "OpenCV YAML", "OpenCV JSON", "Kalibr camchain (cam0)": for messages.
const char* cameraFileFormatName(CameraFileFormat format);

struct ImportedCamera {
  CameraIntrinsics intrinsics;  // passes check()
  CameraFileFormat format = CameraFileFormat::kOpenCvYaml;
};

// A calibration file is a few kilobytes; anything larger than this is not one.
inline constexpr size_t kMaxCameraFileBytes = size_t{1} << 20;

// Reads a calibration file: JSON when its first non-blank character is '{', else YAML,
// Kalibr's when it has a cam0 map, else OpenCV's. Throws CameraImportError naming the file
// and the field (missing, not a number, not finite, a model Vantage does not have, a camera
// that fails CameraIntrinsics::check()).
ImportedCamera importCameraFile(const std::string& path);

// The same for text in memory; `name` stands for the file in messages.
ImportedCamera parseCameraFile(std::string_view text, const std::string& name);

}  // namespace vantage
