#include "core/io/camera_import.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <string>

#include "tests/core/recording_fixture.h"

namespace vantage {
namespace {

using test::TempDir;
using test::writeText;

// The camera every test writes: a 1280x720 lens with OpenCV's five coefficients.
CameraIntrinsics knownCamera() {
  CameraIntrinsics k;
  k.width = 1280;
  k.height = 720;
  k.fx = 1012.25;
  k.fy = 1009.5;
  k.cx = 641.125;
  k.cy = 357.75;
  k.distortion = {-0.21, 0.043, 0.0011, -0.0007, 0.0125};
  return k;
}

// What OpenCV's calibration sample writes, through cv::FileStorage itself.
void writeOpenCv(const std::string& path, const CameraIntrinsics& k, cv::Mat distortion = {}) {
  cv::FileStorage fs(path, cv::FileStorage::WRITE);
  fs << "calibration_time"
     << "Mon Jan  1 10:00:00 2024";
  fs << "image_width" << k.width << "image_height" << k.height;
  const cv::Mat K = (cv::Mat_<double>(3, 3) << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  fs << "camera_matrix" << K;
  if (distortion.empty())
    distortion = (cv::Mat_<double>(5, 1) << k.distortion.k1, k.distortion.k2, k.distortion.p1,
                  k.distortion.p2, k.distortion.k3);
  fs << "distortion_coefficients" << distortion;
  fs << "avg_reprojection_error" << 0.31;
}

std::string kalibr(const std::string& model = "pinhole", const std::string& distortion = "radtan",
                   const std::string& intrinsics = "[1012.25, 1009.5, 641.125, 357.75]") {
  return "cam0:\n"
         "  T_cam_imu:\n"
         "  - [0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975]\n"
         "  - [0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768]\n"
         "  - [-0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949]\n"
         "  - [0.0, 0.0, 0.0, 1.0]\n"
         "  cam_overlaps: []\n"
         "  camera_model: " +
         model +
         "\n"
         "  distortion_coeffs: [-0.21, 0.043, 0.0011, -0.0007]\n"
         "  distortion_model: " +
         distortion +
         "\n"
         "  intrinsics: " +
         intrinsics +
         "\n"
         "  resolution: [1280, 720]\n"
         "  rostopic: /cam0/image_raw\n";
}

void expectSame(const CameraIntrinsics& a, const CameraIntrinsics& b) {
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_DOUBLE_EQ(a.fx, b.fx);
  EXPECT_DOUBLE_EQ(a.fy, b.fy);
  EXPECT_DOUBLE_EQ(a.cx, b.cx);
  EXPECT_DOUBLE_EQ(a.cy, b.cy);
  EXPECT_DOUBLE_EQ(a.distortion.k1, b.distortion.k1);
  EXPECT_DOUBLE_EQ(a.distortion.k2, b.distortion.k2);
  EXPECT_DOUBLE_EQ(a.distortion.p1, b.distortion.p1);
  EXPECT_DOUBLE_EQ(a.distortion.p2, b.distortion.p2);
  EXPECT_DOUBLE_EQ(a.distortion.k3, b.distortion.k3);
}

std::string errorOf(const std::string& path) {
  try {
    importCameraFile(path);
  } catch (const CameraImportError& e) {
    return e.what();
  }
  ADD_FAILURE() << path << " was imported";
  return "";
}

std::string errorOfText(const std::string& text, const std::string& name = "calib.yaml") {
  try {
    parseCameraFile(text, name);
  } catch (const CameraImportError& e) {
    return e.what();
  }
  ADD_FAILURE() << "imported: " << text;
  return "";
}

TEST(CameraImport, ReadsOpenCvYamlAndJsonAsFileStorageWritesThem) {
  TempDir dir;
  const CameraIntrinsics k = knownCamera();
  for (const char* name : {"camera.yaml", "camera.yml", "camera.json"}) {
    const std::string path = (dir / name).string();
    writeOpenCv(path, k);
    const ImportedCamera got = importCameraFile(path);
    expectSame(got.intrinsics, k);
    EXPECT_EQ(got.format, std::string(name).find("json") != std::string::npos
                              ? CameraFileFormat::kOpenCvJson
                              : CameraFileFormat::kOpenCvYaml)
        << name;
  }
}

TEST(CameraImport, TakesFourOrEightCoefficientsWhenTheExtraOnesAreZero) {
  TempDir dir;
  CameraIntrinsics k = knownCamera();
  k.distortion.k3 = 0;
  writeOpenCv((dir / "four.yaml").string(), k,
              (cv::Mat_<double>(1, 4) << -0.21, 0.043, 0.0011, -0.0007));
  expectSame(importCameraFile((dir / "four.yaml").string()).intrinsics, k);
  writeOpenCv((dir / "eight.yaml").string(), k,
              (cv::Mat_<double>(8, 1) << -0.21, 0.043, 0.0011, -0.0007, 0, 0, 0, 0));
  expectSame(importCameraFile((dir / "eight.yaml").string()).intrinsics, k);
  writeOpenCv((dir / "rational.yaml").string(), k,
              (cv::Mat_<double>(8, 1) << -0.21, 0.043, 0.0011, -0.0007, 0, 0.5, 0, 0));
  const std::string e = errorOf((dir / "rational.yaml").string());
  EXPECT_NE(e.find("rational.yaml: distortion_coefficients.data[5]: is 0.5"), std::string::npos)
      << e;
}

TEST(CameraImport, ReadsAKalibrCamchain) {
  const ImportedCamera got = parseCameraFile(kalibr(), "camchain.yaml");
  CameraIntrinsics k = knownCamera();
  k.distortion.k3 = 0;  // Kalibr's radtan has four
  expectSame(got.intrinsics, k);
  EXPECT_EQ(got.format, CameraFileFormat::kKalibrYaml);
  EXPECT_TRUE(parseCameraFile(kalibr("pinhole", "none"), "c.yaml").intrinsics.distortion.isZero());
}

TEST(CameraImport, RefusesOtherKalibrModelsByName) {
  EXPECT_EQ(errorOfText(kalibr("pinhole", "equidistant"), "camchain.yaml"),
            "camchain.yaml: cam0.distortion_model: 'equidistant' is not supported: Vantage's "
            "camera has the radial-tangential model (radtan); calibrate with --models "
            "pinhole-radtan");
  EXPECT_EQ(errorOfText(kalibr("omni"), "camchain.yaml"),
            "camchain.yaml: cam0.camera_model: 'omni' is not supported: Vantage's camera is a "
            "pinhole");
  EXPECT_EQ(errorOfText(kalibr("pinhole", "radtan", "[1012.25, 1009.5, 641.125]"), "c.yaml"),
            "c.yaml: cam0.intrinsics: expected 4 numbers [fu, fv, pu, pv], got 3");
  EXPECT_EQ(errorOfText(kalibr("pinhole", "radtan", "[1012.25, .nan, 641.125, 357.75]"), "c.yaml"),
            "c.yaml: cam0.intrinsics[1]: not a finite number (.nan)");
}

TEST(CameraImport, NamesTheFieldThatIsMissingOrWrong) {
  TempDir dir;
  const CameraIntrinsics k = knownCamera();
  const std::string good = (dir / "good.yaml").string();
  writeOpenCv(good, k);
  const std::string text = test::readText(good);
  auto without = [&](const std::string& key) {
    const size_t at = text.find(key + ":");
    EXPECT_NE(at, std::string::npos) << key;
    const size_t end = text.find('\n', at);
    return text.substr(0, at) + text.substr(end + 1);
  };
  EXPECT_EQ(errorOfText(without("image_width")), "calib.yaml: image_width: missing");
  EXPECT_EQ(errorOfText(without("image_height")), "calib.yaml: image_height: missing");
  EXPECT_EQ(errorOfText("image_width: 640\nimage_height: 480\n"),
            "calib.yaml: camera_matrix: missing (neither an OpenCV calibration's camera_matrix "
            "nor a Kalibr camchain's cam0 is in the file)");

  std::string nan = text;
  nan.replace(nan.find("data: [ ") + 8, 0, ".Nan, ");  // ten numbers, the first NaN
  EXPECT_EQ(errorOfText(nan), "calib.yaml: camera_matrix.data[0]: not a finite number (.Nan)");

  std::string word = text;
  word.replace(word.find("image_width: ") + 13, 4, "wide");
  EXPECT_EQ(errorOfText(word), "calib.yaml: image_width: not a number ('wide')");

  std::string size = text;
  size.replace(size.find("image_width: ") + 13, 4, "64000");
  EXPECT_EQ(errorOfText(size),
            "calib.yaml: image_width: expected an image size in whole pixels from 1 to 16384, "
            "got 64000");

  // A camera matrix whose fx gives no plausible field of view: CameraIntrinsics::check().
  CameraIntrinsics bad = k;
  bad.fx = 1.0;
  writeOpenCv((dir / "bad.json").string(), bad);
  const std::string e = errorOf((dir / "bad.json").string());
  EXPECT_NE(e.find("bad.json: the camera is not usable: fx 1 gives a horizontal field of view"),
            std::string::npos)
      << e;
}

TEST(CameraImport, SaysWhatIsWrongWithAFileThatDoesNotParse) {
  TempDir dir;
  // cv::FileStorage writes NaN into JSON as .Nan, which is not JSON.
  CameraIntrinsics k = knownCamera();
  k.fx = std::numeric_limits<double>::quiet_NaN();
  writeOpenCv((dir / "nan.json").string(), k);
  const std::string e = errorOf((dir / "nan.json").string());
  EXPECT_NE(e.find("nan.json"), std::string::npos) << e;
  EXPECT_NE(e.find("invalid JSON"), std::string::npos) << e;
  EXPECT_NE(e.find("a calibration with a non-finite number"), std::string::npos) << e;

  EXPECT_EQ(errorOfText("{\"image_width\": 640, \"image_width\": 641}", "c.json"),
            "c.json: /image_width: duplicate key (each key may appear once per object)");
  EXPECT_EQ(errorOfText("{\"camera_matrix\": {\"data\": \"nine\"}}", "c.json"),
            "c.json: camera_matrix.data: expected an array of numbers, got a string");
  EXPECT_EQ(errorOfText("a: 1\na: 2\n"), "calib.yaml: line 2: duplicate key 'a' (also on line 1)");
  EXPECT_EQ(errorOfText(""), "calib.yaml: empty file");
  EXPECT_EQ(errorOf((dir / "missing.yaml").string()).rfind((dir / "missing.yaml").string(), 0), 0u);
  writeText(dir / "big.yaml", std::string(kMaxCameraFileBytes + 1, ' '));
  EXPECT_NE(errorOf((dir / "big.yaml").string()).find("more than the limit"), std::string::npos);
}

}  // namespace
}  // namespace vantage
