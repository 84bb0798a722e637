#include "core/io/dataset_import.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "tests/core/recording_fixture.h"

namespace vantage {
namespace {

using test::TempDir;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

constexpr int64_t kT0 = 1403636579763555584;  // an EuRoC-like first camera time, ns
constexpr int64_t kCamPeriod = 50'000'000;    // 20 Hz
constexpr int64_t kImuPeriod = 5'000'000;     // 200 Hz
constexpr int kFrames = 6;
constexpr double kRateDegPerSec = 30.0;

// The camera looks along the body's x axis, level: camera x (right) = -y_B, y (down) = -z_B,
// z (forward) = x_B. Columns are the camera axes in body coordinates: R_BC.
Mat3 cameraInBody() {
  Mat3 R;
  R << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return R;
}

cv::Mat image(int i) {
  cv::Mat m(48, 64, CV_8UC1);
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x)
      m.at<uchar>(y, x) = static_cast<uchar>((x * 3 + y * 5 + i * 17) % 256);
  return m;
}

std::string fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

// A tiny EuRoC sequence: the body turns at kRateDegPerSec about one of its axes (which at
// t0 coincide with the world's, z up).
struct EurocSpec {
  Vec3 axis = Vec3::UnitZ();
  bool groundTruth = true;
  bool imu = true;
  bool cameraYaml = true;
};

Mat3 bodyInWorld(const EurocSpec& spec, int64_t t) {  // EuRoC's R(q_RS), our R_RB
  const double a = degToRad(kRateDegPerSec) * static_cast<double>(t - kT0) * 1e-9;
  return Eigen::AngleAxisd(a, spec.axis).toRotationMatrix();
}

void writeEuroc(const fs::path& root, const EurocSpec& spec) {
  const fs::path mav0 = root / "mav0";
  std::string csv = "#timestamp [ns],filename\n";
  for (int i = 0; i < kFrames; ++i) {
    const std::string name = std::to_string(kT0 + i * kCamPeriod) + ".png";
    csv += std::to_string(kT0 + i * kCamPeriod) + "," + name + "\n";
    fs::create_directories(mav0 / "cam0" / "data");
    cv::imwrite((mav0 / "cam0" / "data" / name).string(), image(i));
  }
  test::writeText(mav0 / "cam0" / "data.csv", csv);
  if (spec.cameraYaml) {
    const Mat3 R = cameraInBody();
    std::string data;
    for (int r = 0; r < 3; ++r)
      data += "         " + fmt("%.1f", R(r, 0)) + ", " + fmt("%.1f", R(r, 1)) + ", " +
              fmt("%.1f", R(r, 2)) + ", " + fmt("%.3f", 0.01 * (r + 1)) + ",\n";
    test::writeText(mav0 / "cam0" / "sensor.yaml",
                    "# General sensor definitions.\n"
                    "sensor_type: camera\n"
                    "comment: VI-Sensor cam0 (MT9M034)\n\n"
                    "# Sensor extrinsics wrt. the body-frame.\n"
                    "T_BS:\n"
                    "  cols: 4\n"
                    "  rows: 4\n"
                    "  data: [\n" +
                        data +
                        "         0.0, 0.0, 0.0, 1.0]\n\n"
                        "# Camera specific definitions.\n"
                        "rate_hz: 20\n"
                        "resolution: [64, 48]\n"
                        "camera_model: pinhole\n"
                        "intrinsics: [40.0, 41.0, 31.5, 23.5] #fu, fv, cu, cv\n"
                        "distortion_model: radial-tangential\n"
                        "distortion_coefficients: [-0.28, 0.07, 0.0002, 1.7e-05]\n");
  }
  const int64_t tEnd = kT0 + (kFrames - 1) * kCamPeriod + 40'000'000;
  if (spec.imu) {
    std::string imu =
        "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
        "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n";
    for (int64_t t = kT0 - 40'000'000; t <= tEnd; t += kImuPeriod) {
      const Vec3 w = degToRad(kRateDegPerSec) * spec.axis;  // body rate in body coordinates
      const Vec3 a = bodyInWorld(spec, t).transpose() * Vec3(0, 0, 9.81);
      imu += std::to_string(t);
      for (int i = 0; i < 3; ++i) imu += "," + fmt("%.17g", w(i));
      for (int i = 0; i < 3; ++i) imu += "," + fmt("%.17g", a(i));
      imu += "\n";
    }
    test::writeText(mav0 / "imu0" / "data.csv", imu);
    test::writeText(mav0 / "imu0" / "sensor.yaml",
                    "sensor_type: imu\n"
                    "T_BS:\n"
                    "  cols: 4\n"
                    "  rows: 4\n"
                    "  data: [1.0, 0.0, 0.0, 0.0,\n"
                    "         0.0, 1.0, 0.0, 0.0,\n"
                    "         0.0, 0.0, 1.0, 0.0,\n"
                    "         0.0, 0.0, 0.0, 1.0]\n"
                    "rate_hz: 200\n");
  }
  if (spec.groundTruth) {
    std::string gt =
        "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], "
        "q_RS_z [], v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], b_w_RS_S_x [rad "
        "s^-1], b_w_RS_S_y [rad s^-1], b_w_RS_S_z [rad s^-1], b_a_RS_S_x [m s^-2], b_a_RS_S_y "
        "[m s^-2], b_a_RS_S_z [m s^-2]\n";
    for (int64_t t = kT0 - 20'000'000; t <= tEnd; t += kImuPeriod) {
      const Quat q(bodyInWorld(spec, t));
      gt += std::to_string(t) + ",4.688319,-1.786938,0.783338," + fmt("%.6f", q.w()) + "," +
            fmt("%.6f", q.x()) + "," + fmt("%.6f", q.y()) + "," + fmt("%.6f", q.z()) +
            ",-0.027876,0.033207,0.800006,-0.003172,0.021267,0.078502,-0.025266,0.136696,"
            "0.075593\n";
    }
    test::writeText(mav0 / "state_groundtruth_estimate0" / "data.csv", gt);
  }
}

// Our camera orientation in the world the importer defines (W = EuRoC's world turned y up).
EulerZXY expectedEuler(const EurocSpec& spec, int64_t t) {
  const double a = kRateDegPerSec * static_cast<double>(t - kT0) * 1e-9;
  // At t0 the camera looks along the world's x: azimuth -90 (azimuth +90 looks along -x).
  // Turning about up (z) is turning left; about the body's y (the camera's left) tilts the
  // view down; about the body's x (forward) turns the camera clockwise seen from behind.
  if (spec.axis == Vec3::UnitZ()) return {0, 0, wrapDeg(-90 + a)};
  if (spec.axis == Vec3::UnitY()) return {0, -a, -90};
  return {-a, 0, -90};
}

void expectEuler(const Mat3& R_VW, const EulerZXY& want, double tolDeg, const std::string& what) {
  const EulerZXY got = toEuler(R_VW);
  EXPECT_NEAR(angleDiffDeg(got.rollDeg, want.rollDeg), 0, tolDeg) << what;
  EXPECT_NEAR(got.pitchDeg, want.pitchDeg, tolDeg) << what;
  EXPECT_NEAR(angleDiffDeg(got.azimuthDeg, want.azimuthDeg), 0, tolDeg) << what;
}

Mat3 expectedR_VS() { return R_VFromOpenCvCamera() * cameraInBody().transpose(); }

std::string importError(const fs::path& src, const fs::path& out,
                        const EurocImportOptions& options = {}) {
  try {
    importEuroc(src.string(), out.string(), options);
  } catch (const RecordingError& e) {
    return e.what();
  }
  return "(no error)";
}

class EurocAxes : public ::testing::TestWithParam<int> {};

TEST_P(EurocAxes, TruthAndGyroTurnTheCameraAsTheBodyTurns) {
  EurocSpec spec;
  spec.axis = Vec3::Unit(GetParam());
  TempDir tmp;
  writeEuroc(tmp / "MH_01", spec);
  const ImportReport report = importEuroc((tmp / "MH_01").string(), (tmp / "out").string());
  EXPECT_EQ(report.sensorFrom, "gyro");
  EXPECT_EQ(report.frames, kFrames);

  const Recording rec = Recording::open((tmp / "out").string());
  ASSERT_EQ(rec.truth().size(), static_cast<size_t>(report.truthSamples));
  ASSERT_FALSE(rec.truth().empty());
  for (const TruthSample& s : rec.truth())
    expectEuler(toMatrix(s.R_VW), expectedEuler(spec, s.tNs), 2e-4, "truth");
  // The gyro starts at the ground truth (IMU samples before it are dropped) and, the rate
  // being constant, integrates it exactly.
  ASSERT_EQ(rec.sensor().size(), static_cast<size_t>(report.sensorSamples));
  EXPECT_EQ(rec.sensor().front().tNs, kT0 - 20'000'000);
  for (const SensorSample& s : rec.sensor())
    expectEuler(expectedR_VS() * toMatrix(s.R_ST), expectedEuler(spec, s.tNs), 2e-4, "gyro");
  const nlohmann::json& prov = rec.meta().provenance.get();
  EXPECT_EQ(prov["importer"], "euroc");
  Mat3 R_VS;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R_VS(r, c) = prov["R_VS"][r][c].get<double>();
  EXPECT_TRUE(R_VS.isApprox(expectedR_VS(), 1e-12));
}

INSTANTIATE_TEST_SUITE_P(Euroc, EurocAxes, ::testing::Values(0, 1, 2));

TEST(Euroc, CameraMetaFramesAndReplay) {
  TempDir tmp;
  writeEuroc(tmp / "seq", {});
  importEuroc((tmp / "seq").string(), (tmp / "out").string());
  const Recording rec = Recording::open((tmp / "out").string());
  const RecordingMeta& m = rec.meta();
  EXPECT_EQ(m.source, "euroc");
  EXPECT_EQ(m.camera.width, 64);
  EXPECT_EQ(m.camera.height, 48);
  EXPECT_EQ(m.camera.fx, 40.0);
  EXPECT_EQ(m.camera.fy, 41.0);
  EXPECT_EQ(m.camera.cx, 31.5);
  EXPECT_EQ(m.camera.cy, 23.5);
  EXPECT_EQ(m.camera.distortion.k1, -0.28);
  EXPECT_EQ(m.camera.distortion.k2, 0.07);
  EXPECT_EQ(m.camera.distortion.p1, 0.0002);
  EXPECT_EQ(m.camera.distortion.p2, 1.7e-05);
  EXPECT_EQ(m.camera.distortion.k3, 0.0);
  EXPECT_EQ(m.fps, 20.0);
  EXPECT_EQ(m.sensorRateHz, 200.0);
  EXPECT_THAT(m.provenance.get()["R_BC_from"].get<std::string>(),
              HasSubstr("cam0/sensor.yaml T_BS"));
  ASSERT_EQ(rec.frameCount(), kFrames);
  for (int i = 0; i < kFrames; ++i) {
    EXPECT_EQ(rec.frameTimesNs()[static_cast<size_t>(i)], kT0 + i * kCamPeriod);
    EXPECT_EQ(cv::norm(rec.readFrame(i), image(i), cv::NORM_INF), 0.0);
  }
  std::unique_ptr<Source> src = makeRecordingSource(rec);
  SourceStep step;
  ASSERT_TRUE(src->next(step));
  ASSERT_TRUE(step.truth);
  EXPECT_FALSE(step.sensor.empty());
}

TEST(Euroc, GroundTruthAsTheSensorAndNoSensor) {
  TempDir tmp;
  writeEuroc(tmp / "seq", {});
  EurocImportOptions options;
  options.orientation = EurocOrientation::kGroundTruth;
  options.storage = FrameStorage::kMjpgAvi;
  EXPECT_EQ(importEuroc((tmp / "seq").string(), (tmp / "gt").string(), options).sensorFrom,
            "ground_truth");
  const Recording rec = Recording::open((tmp / "gt").string());
  EXPECT_EQ(rec.meta().storage, FrameStorage::kMjpgAvi);
  ASSERT_EQ(rec.sensor().size(), rec.truth().size());
  for (size_t i = 0; i < rec.sensor().size(); ++i) {
    EXPECT_EQ(rec.sensor()[i].tNs, rec.truth()[i].tNs);
    EXPECT_LT(rotationAngleDeg(expectedR_VS() * toMatrix(rec.sensor()[i].R_ST),
                               toMatrix(rec.truth()[i].R_VW)),
              1e-9);
  }
  EXPECT_NEAR(rec.meta().sensorRateHz, 200.0, 1e-9);

  options.orientation = EurocOrientation::kNone;
  options.storage = FrameStorage::kPngSequence;
  importEuroc((tmp / "seq").string(), (tmp / "none").string(), options);
  const Recording none = Recording::open((tmp / "none").string());
  EXPECT_TRUE(none.sensor().empty());
  EXPECT_EQ(none.meta().sensorRateHz, 0.0);
  EXPECT_FALSE(none.truth().empty());
}

TEST(Euroc, GyroWithoutGroundTruthStartsLevelFromTheAccelerometer) {
  EurocSpec spec;
  spec.groundTruth = false;
  TempDir tmp;
  writeEuroc(tmp / "seq", spec);
  const ImportReport report = importEuroc((tmp / "seq").string(), (tmp / "out").string());
  EXPECT_EQ(report.sensorFrom, "gyro");
  const Recording rec = Recording::open((tmp / "out").string());
  EXPECT_TRUE(rec.truth().empty());
  ASSERT_FALSE(rec.sensor().empty());
  EXPECT_EQ(rec.sensor().front().tNs, kT0 - 40'000'000);
  const double az0 = toEuler(expectedR_VS() * toMatrix(rec.sensor().front().R_ST)).azimuthDeg;
  for (const SensorSample& s : rec.sensor()) {
    const EulerZXY e = toEuler(expectedR_VS() * toMatrix(s.R_ST));
    EXPECT_NEAR(e.pitchDeg, 0, 1e-9);
    EXPECT_NEAR(e.rollDeg, 0, 1e-9);
    const double turned =
        kRateDegPerSec * static_cast<double>(s.tNs - rec.sensor().front().tNs) * 1e-9;
    EXPECT_NEAR(angleDiffDeg(e.azimuthDeg, az0), turned, 1e-9);
  }
  EXPECT_FALSE(report.notes.empty());
}

TEST(Euroc, AcceptsTheMav0FolderItselfAndIntrinsicsFromOptions) {
  EurocSpec spec;
  spec.cameraYaml = false;
  TempDir tmp;
  writeEuroc(tmp / "seq", spec);
  EXPECT_EQ(importError(tmp / "seq" / "mav0", tmp / "a"),
            "cam0/sensor.yaml: no intrinsics (missing file or keys): pass "
            "EurocImportOptions::intrinsics");
  EurocImportOptions options;
  options.intrinsics = CameraIntrinsics::fromFov(64, 48, 70);
  const ImportReport report =
      importEuroc((tmp / "seq" / "mav0").string(), (tmp / "b").string(), options);
  const Recording rec = Recording::open((tmp / "b").string());
  EXPECT_EQ(rec.meta().camera.fx, options.intrinsics->fx);
  EXPECT_NEAR(rec.meta().fps, 20.0, 1e-9);  // from the frame times
  EXPECT_THAT(rec.meta().provenance.get()["R_BC_from"].get<std::string>(), HasSubstr("identity"));
  EXPECT_FALSE(report.notes.empty());
}

TEST(Euroc, BadInputNamesFileLineAndField) {
  TempDir tmp;
  const fs::path seq = tmp / "seq";
  writeEuroc(seq, {});
  const fs::path mav0 = seq / "mav0";
  int out = 0;
  auto next = [&] { return tmp / ("out" + std::to_string(out++)); };

  test::setCsvField(mav0 / "cam0" / "data.csv", 3, 0, "12x");
  EXPECT_EQ(importError(seq, next()), "mav0/cam0/data.csv:3: timestamp: not an integer ('12x')");
  test::setCsvField(mav0 / "cam0" / "data.csv", 3, 0, std::to_string(kT0));
  EXPECT_THAT(importError(seq, next()),
              HasSubstr("mav0/cam0/data.csv:3: timestamp: " + std::to_string(kT0) +
                        " is not after the previous row's"));
  test::setCsvField(mav0 / "cam0" / "data.csv", 3, 0, std::to_string(kT0 + kCamPeriod));

  const std::string imuT = test::csvField(mav0 / "imu0" / "data.csv", 4, 0);
  test::setCsvField(mav0 / "imu0" / "data.csv", 5, 0, imuT);
  EXPECT_THAT(importError(seq, next()), HasSubstr("mav0/imu0/data.csv:5: timestamp: "));
  test::setCsvField(mav0 / "imu0" / "data.csv", 5, 0,
                    std::to_string(std::stoll(imuT) + kImuPeriod));
  test::setCsvField(mav0 / "imu0" / "data.csv", 6, 2, "nan");
  EXPECT_EQ(importError(seq, next()), "mav0/imu0/data.csv:6: w_RS_S_y: not finite ('nan')");
  test::setCsvField(mav0 / "imu0" / "data.csv", 6, 2, "0");

  const fs::path gt = mav0 / "state_groundtruth_estimate0" / "data.csv";
  const std::string qw = test::csvField(gt, 2, 4);
  test::setCsvField(gt, 2, 4, "0.9");
  EXPECT_THAT(importError(seq, next()),
              HasSubstr("mav0/state_groundtruth_estimate0/data.csv:2: q_RS_w..q_RS_z: "
                        "quaternion norm"));
  test::setCsvField(gt, 2, 4, qw);

  std::string yaml = test::readText(mav0 / "cam0" / "sensor.yaml");
  std::string equidistant = yaml;
  const size_t model = equidistant.find("distortion_model:");
  ASSERT_NE(model, std::string::npos);
  equidistant.replace(model, equidistant.find('\n', model) - model,
                      "distortion_model: equidistant");
  test::writeText(mav0 / "cam0" / "sensor.yaml", equidistant);
  EXPECT_THAT(importError(seq, next()),
              HasSubstr("mav0/cam0/sensor.yaml: distortion_model: 'equidistant' is not supported"));
  test::writeText(mav0 / "cam0" / "sensor.yaml", yaml);

  const std::string frame2 = std::to_string(kT0 + 2 * kCamPeriod) + ".png";
  cv::imwrite((mav0 / "cam0" / "data" / frame2).string(), cv::Mat(24, 32, CV_8UC1, cv::Scalar(0)));
  EXPECT_EQ(importError(seq, next()),
            "mav0/cam0/data/" + frame2 + ": image is 32x24, the camera's resolution is 64x48");
  fs::remove(mav0 / "cam0" / "data" / frame2);
  EXPECT_EQ(importError(seq, next()), "mav0/cam0/data/" + frame2 + ": missing");
  cv::imwrite((mav0 / "cam0" / "data" / frame2).string(), image(2));

  EXPECT_THAT(importError(tmp / "nothing", next()), HasSubstr("no mav0/ folder"));
  test::writeText(tmp / "full" / "x", "x");
  EXPECT_THAT(importError(seq, tmp / "full"), HasSubstr("folder exists and is not empty"));
  EXPECT_EQ(importError(seq, next()), "(no error)");
}

TEST(Tum, ReadsPosesWithExactNanoseconds) {
  TempDir tmp;
  test::writeText(tmp / "poses.txt",
                  "# ground truth trajectory\n"
                  "# timestamp tx ty tz qx qy qz qw\n"
                  "\n"
                  "1305031102.175304 1.3405 0.6266 1.6575 0.6574 0.6126 -0.2949 -0.3248\n"
                  "1305031102.2\t1 2 3\t0 0 0 1\n"
                  "1305031102.2000000015 1 2 3 0 0 0 1\r\n");
  const std::vector<TumPose> poses = readTumPoses((tmp / "poses.txt").string());
  ASSERT_EQ(poses.size(), 3u);
  EXPECT_EQ(poses[0].tNs, 1305031102175304000);
  EXPECT_EQ(poses[1].tNs, 1305031102200000000);
  EXPECT_EQ(poses[2].tNs, 1305031102200000002);
  EXPECT_TRUE(poses[0].position.isApprox(Vec3(1.3405, 0.6266, 1.6575)));
  EXPECT_NEAR(poses[0].q_UB.norm(), 1.0, 1e-15);  // 4 printed digits: normalised
  EXPECT_NEAR(poses[0].q_UB.w(), -0.3248, 1e-4);
  EXPECT_NEAR(poses[0].q_UB.x(), 0.6574, 1e-4);
}

TEST(Tum, BadPoseFilesNameFileLineAndField) {
  TempDir tmp;
  auto error = [&](const std::string& text) {
    test::writeText(tmp / "poses.txt", text);
    try {
      readTumPoses((tmp / "poses.txt").string());
    } catch (const RecordingError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(error("# c\n1.0 0 0 0 0 0 0 1\n2.0 0 0 0 0 0 1\n"),
            "poses.txt:3: expected 8 fields 'timestamp tx ty tz qx qy qz qw', got 7");
  EXPECT_EQ(error("1.0 0 0 x 0 0 0 1\n"), "poses.txt:1: tz: not a number ('x')");
  EXPECT_THAT(error("2.0 0 0 0 0 0 0 1\n1.0 0 0 0 0 0 0 1\n"),
              HasSubstr("poses.txt:2: timestamp: 1000000000 is not after the previous row's"));
  EXPECT_THAT(error("1.0 0 0 0 0 0 0 1.1\n"), HasSubstr("poses.txt:1: qx..qw: quaternion norm"));
  EXPECT_EQ(error("1.0 0 0 0 0 0 0 inf\n"), "poses.txt:1: qw: not finite ('inf')");
  fs::remove(tmp / "poses.txt");
  EXPECT_THROW(readTumPoses((tmp / "poses.txt").string()), RecordingError);
}

constexpr int64_t kBaseT0 = 1'000'000'000;
constexpr int64_t kBasePeriod = 50'000'000;

// A base recording of 5 frames with a sensor stream, truth and a simulation block.
void writeBase(const fs::path& dir) {
  RecordingMeta meta;
  meta.camera = CameraIntrinsics::fromFov(64, 48, 60);
  meta.fps = 20;
  meta.sensorRateHz = 100;
  meta.source = "simulator";
  meta.simulation = SimulationInfo{};
  RecordingWriter w(dir.string(), meta);
  for (int64_t t = kBaseT0 - 30'000'000; t <= kBaseT0 + 250'000'000; t += 10'000'000) {
    w.addSensor({t, toQuat(Ry(0.001 * static_cast<double>(t - kBaseT0) * 1e-6))});
    w.addTruth({t, toQuat(Rx(0.002 * static_cast<double>(t - kBaseT0) * 1e-6))});
  }
  for (int i = 0; i < 5; ++i) w.addFrame(kBaseT0 + i * kBasePeriod, image(i));
  w.finish();
}

// A TUM file of an OpenCV camera in a z-up world, looking along the world's x at t = 1 s and
// turning left at kRateDegPerSec; poses every 25 ms from 0.975 s.
void writeTumYaw(const fs::path& file, double firstSeconds = 0.975) {
  std::string text = "# timestamp tx ty tz qx qy qz qw\n";
  for (int k = 0; k < 14; ++k) {
    const double s = firstSeconds + 0.025 * k;
    const Mat3 R_UB =
        Eigen::AngleAxisd(degToRad(kRateDegPerSec) * (s - firstSeconds - 0.025), Vec3::UnitZ())
            .toRotationMatrix() *
        cameraInBody();
    const Quat q(R_UB);
    text += fmt("%.6f", s) + " 0.5 -0.25 1.5 " + fmt("%.9f", q.x()) + " " + fmt("%.9f", q.y()) +
            " " + fmt("%.9f", q.z()) + " " + fmt("%.9f", q.w()) + "\n";
  }
  test::writeText(file, text);
}

TEST(Tum, PosesBecomeTheTruthOfARecording) {
  TempDir tmp;
  writeBase(tmp / "base");
  writeTumYaw(tmp / "groundtruth.txt");
  const ImportReport report = importTumPoses((tmp / "groundtruth.txt").string(),
                                             (tmp / "base").string(), (tmp / "out").string());
  EXPECT_EQ(report.truthSamples, 14);
  EXPECT_EQ(report.frames, 5);
  const Recording base = Recording::open((tmp / "base").string());
  const Recording rec = Recording::open((tmp / "out").string());
  EXPECT_FALSE(rec.meta().simulation);
  EXPECT_EQ(rec.meta().source, "simulator");
  EXPECT_EQ(rec.meta().provenance.get()["importer"], "tum");
  EXPECT_EQ(rec.meta().provenance.get()["target"], "truth");
  EXPECT_EQ(rec.frameTimesNs(), base.frameTimesNs());
  for (int i = 0; i < 5; ++i) EXPECT_EQ(cv::norm(rec.readFrame(i), image(i), cv::NORM_INF), 0.0);
  ASSERT_EQ(rec.sensor().size(), base.sensor().size());
  for (size_t i = 0; i < rec.sensor().size(); ++i)
    EXPECT_TRUE(rec.sensor()[i].R_ST.isApprox(base.sensor()[i].R_ST, 1e-15));
  ASSERT_EQ(rec.truth().size(), 14u);
  EXPECT_EQ(rec.truth().front().tNs, 975'000'000);
  // Looking along the z-up world's x, then turning left: azimuth -90 + rate * t, level.
  std::unique_ptr<Source> src = makeRecordingSource(rec);
  SourceStep step;
  while (src->next(step)) {
    ASSERT_TRUE(step.truth);
    const double turned = kRateDegPerSec * static_cast<double>(step.frameTNs - kBaseT0) * 1e-9;
    expectEuler(toMatrix(step.truth->R_VW), {0, 0, -90 + turned}, 1e-6, "tum truth");
  }
}

TEST(Tum, PosesBecomeTheSensorWithATimeOffset) {
  TempDir tmp;
  writeBase(tmp / "base");
  writeTumYaw(tmp / "vio.txt", 100.975);  // on a clock 100 s ahead
  TumImportOptions options;
  options.target = TumTarget::kSensor;
  try {
    importTumPoses((tmp / "vio.txt").string(), (tmp / "base").string(), (tmp / "a").string(),
                   options);
    FAIL() << "no error";
  } catch (const RecordingError& e) {
    EXPECT_THAT(e.what(), HasSubstr("vio.txt: no pose falls within the base recording's frame "
                                    "times [1000000000, 1200000000] ns"));
    EXPECT_THAT(e.what(), HasSubstr("timeOffsetNs"));
  }
  options.timeOffsetNs = -100'000'000'000;
  options.storage = FrameStorage::kMjpgAvi;
  const ImportReport report = importTumPoses((tmp / "vio.txt").string(), (tmp / "base").string(),
                                             (tmp / "b").string(), options);
  EXPECT_EQ(report.sensorFrom, "tum");
  const Recording base = Recording::open((tmp / "base").string());
  const Recording rec = Recording::open((tmp / "b").string());
  EXPECT_EQ(rec.meta().storage, FrameStorage::kMjpgAvi);
  EXPECT_NEAR(rec.meta().sensorRateHz, 40.0, 1e-9);
  ASSERT_EQ(rec.truth().size(), base.truth().size());
  ASSERT_EQ(rec.sensor().size(), 14u);
  for (const SensorSample& s : rec.sensor()) {
    const double turned = kRateDegPerSec * static_cast<double>(s.tNs - kBaseT0) * 1e-9;
    // With the default R_XB the sensor frame S is our camera frame: R_ST reads as R_VW did.
    expectEuler(toMatrix(s.R_ST), {0, 0, -90 + turned}, 1e-6, "tum sensor");
  }
}

}  // namespace
}  // namespace vantage
