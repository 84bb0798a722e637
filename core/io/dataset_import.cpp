#include "core/io/dataset_import.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <string_view>

#include "core/math/sample_rate.h"
#include "core/math/timed_interpolation.h"
#include "core/util/bounded_file.h"
#include "core/util/image_header.h"
#include "core/util/message_text.h"
#include "core/util/simple_yaml.h"
#include "core/util/text.h"

namespace vantage {

namespace fs = std::filesystem;
using nlohmann::json;

Mat3 R_VFromOpenCvCamera() { return Vec3(1, -1, -1).asDiagonal(); }

Mat3 R_YUpFromZUp() {
  Mat3 R;
  R << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  return R;
}

namespace {

// The largest camera image of a dataset read (a 4K PNG is ~25 MB).
constexpr size_t kMaxDatasetImageBytes = size_t{256} << 20;

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw RecordingError(where + ": " + what);
}

std::vector<std::string_view> splitOn(std::string_view line, char sep) {
  std::vector<std::string_view> out;
  size_t start = 0;
  while (true) {
    const size_t at = line.find(sep, start);
    out.push_back(trim(line.substr(start, at - start)));
    if (at == std::string_view::npos) break;
    start = at + 1;
  }
  return out;
}

std::vector<std::string_view> splitWhitespace(std::string_view line) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

int64_t parseInt(std::string_view f, const std::string& where) {
  if (f.empty()) fail(where, "empty");
  int64_t v = 0;
  const auto r = std::from_chars(f.data(), f.data() + f.size(), v);
  if (r.ec != std::errc() || r.ptr != f.data() + f.size())
    fail(where, "not an integer (" + inQuotes(f) + ")");
  return v;
}

double parseDouble(std::string_view f, const std::string& where) {
  if (f.empty()) fail(where, "empty");
  double v = 0;
  const char* begin = f.data() + (f.front() == '+' ? 1 : 0);
  const auto r = std::from_chars(begin, f.data() + f.size(), v);
  if (r.ec != std::errc() || r.ptr != f.data() + f.size())
    fail(where, "not a number (" + inQuotes(f) + ")");
  if (!std::isfinite(v)) fail(where, "not finite (" + inQuotes(f) + ")");
  return v;
}

// Seconds as decimal text to integer nanoseconds, exactly for plain decimals ("123.456789"),
// rounded to the nearest ns beyond 9 decimals; other number forms go through a double.
int64_t parseSecondsToNs(std::string_view f, const std::string& where) {
  auto digits = [](std::string_view s) {
    return std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  const size_t dot = f.find('.');
  const std::string_view whole = f.substr(0, dot);
  const std::string_view frac = dot == std::string_view::npos ? "" : f.substr(dot + 1);
  constexpr int64_t kMaxSeconds = 9223372035;  // keeps seconds * 1e9 + ns within int64
  if (!whole.empty() && whole.size() <= 10 && digits(whole) && digits(frac)) {
    const int64_t seconds = parseInt(whole, where);
    if (seconds > kMaxSeconds) fail(where, "out of range (" + inQuotes(f) + ")");
    int64_t ns = 0;
    for (size_t i = 0; i < 9; ++i) ns = ns * 10 + (i < frac.size() ? frac[i] - '0' : 0);
    if (frac.size() > 9 && frac[9] >= '5') ++ns;
    return seconds * 1000000000 + ns;
  }
  const double v = parseDouble(f, where);
  if (std::abs(v) > static_cast<double>(kMaxSeconds))
    fail(where, "out of range (" + inQuotes(f) + ")");
  return std::llround(v * 1e9);
}

// A text file read line by line; next() skips blank lines and '#' comment lines.
class TextLines {
 public:
  TextLines(const fs::path& path, std::string name) : name_(std::move(name)) {
    in_.open(path, std::ios::binary);
    if (!in_) fail(name_, fs::exists(path) ? "cannot be opened" : "missing");
  }
  bool next(std::string_view& content) {
    while (std::getline(in_, buf_)) {
      ++line_;
      if (line_ == 1 && buf_.compare(0, 3, "\xEF\xBB\xBF") == 0) buf_.erase(0, 3);
      content = trim(buf_);
      if (content.empty() || content.front() == '#') continue;
      return true;
    }
    if (in_.bad()) fail(name_, "read error");
    return false;
  }
  std::string where() const { return name_ + ":" + std::to_string(line_); }
  std::string where(const std::string& field) const { return where() + ": " + field; }

 private:
  std::ifstream in_;
  std::string name_;
  std::string buf_;
  int64_t line_ = 0;
};

// Times must increase strictly within a file.
void checkIncreasing(int64_t t, std::optional<int64_t>& previous, const std::string& where) {
  if (previous && t <= *previous)
    fail(where, std::to_string(t) + " is not after the previous row's " +
                    std::to_string(*previous) + " (time must increase strictly)");
  previous = t;
}

Quat checkedUnit(const Quat& q, double tolerance, const std::string& where) {
  const double n = q.norm();
  if (!(std::abs(n - 1.0) <= tolerance))
    fail(where, "quaternion norm " + numberText(n) + " is not 1 (tolerance " +
                    numberText(tolerance) + ")");
  return q.normalized();
}

json matrixJson(const Mat3& R) {
  json rows = json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({R(r, 0), R(r, 1), R(r, 2)});
  return rows;
}

bool isRotation(const Mat3& R, double tolerance) {
  return R.allFinite() && (R.transpose() * R - Mat3::Identity()).norm() <= tolerance &&
         R.determinant() > 0;
}

// ---------------------------------------------------------------------------------------
// EuRoC's sensor.yaml files, in the simple YAML of core/util/simple_yaml.h.

// A sensor.yaml is a few hundred bytes; anything this big is not one.
constexpr size_t kMaxSensorYamlBytes = size_t{1} << 20;

SimpleYaml readSimpleYaml(const fs::path& path, const std::string& name) {
  try {
    return SimpleYaml::parse(readFileBounded(path.string(), kMaxSensorYamlBytes));
  } catch (const FileReadError& e) {
    fail(name, e.reason());
  } catch (const SimpleYamlError& e) {
    fail(name, e.what());
  }
}

std::optional<std::vector<double>> yamlNumbers(const SimpleYaml& yaml, const std::string& key,
                                               const std::string& name) {
  if (!yaml.has(key)) return std::nullopt;
  const std::optional<std::vector<std::string>> items = yaml.list(key);
  if (!items)
    fail(name + ": " + key, "expected a [list] of numbers, got " + inQuotes(*yaml.raw(key)));
  std::vector<double> out;
  for (const std::string& f : *items)
    out.push_back(parseDouble(f, name + ": " + key + "[" + std::to_string(out.size()) + "]"));
  return out;
}

std::optional<std::string> yamlString(const SimpleYaml& yaml, const std::string& key) {
  return yaml.text(key);
}

// The rotation part of a sensor.yaml T_BS (4x4 row-major, "sensor in body": p_B = T_BS p_S).
std::optional<Mat3> yamlRotationOfT_BS(const SimpleYaml& yaml, const std::string& name) {
  const std::optional<std::vector<double>> data = yamlNumbers(yaml, "T_BS.data", name);
  if (!data) return std::nullopt;
  if (data->size() != 16)
    fail(name + ": T_BS.data",
         "expected 16 numbers (4x4 row-major), got " + std::to_string(data->size()));
  Mat3 R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = (*data)[static_cast<size_t>(4 * r + c)];
  if (!isRotation(R, 1e-4)) fail(name + ": T_BS.data", "its 3x3 part is not a rotation");
  return orthonormalize(R);
}

struct EurocCameraYaml {
  std::optional<CameraIntrinsics> intrinsics;
  std::optional<Mat3> R_BC;
  std::optional<double> rateHz;
};

EurocCameraYaml readCameraYaml(const fs::path& path, const std::string& name) {
  const SimpleYaml yaml = readSimpleYaml(path, name);
  EurocCameraYaml out;
  out.R_BC = yamlRotationOfT_BS(yaml, name);
  if (const auto rate = yamlString(yaml, "rate_hz")) {
    const double hz = parseDouble(*rate, name + ": rate_hz");
    if (hz > 0) out.rateHz = hz;
  }
  if (const auto model = yamlString(yaml, "camera_model"); model && *model != "pinhole")
    fail(name + ": camera_model", inQuotes(*model) + " is not supported (only pinhole)");
  const auto k = yamlNumbers(yaml, "intrinsics", name);
  const auto res = yamlNumbers(yaml, "resolution", name);
  if (!k && !res) return out;
  if (!k) fail(name + ": intrinsics", "missing (resolution is given)");
  if (!res) fail(name + ": resolution", "missing (intrinsics are given)");
  if (k->size() != 4)
    fail(name + ": intrinsics",
         "expected 4 numbers [fu, fv, cu, cv], got " + std::to_string(k->size()));
  if (res->size() != 2 || (*res)[0] != std::floor((*res)[0]) || (*res)[1] != std::floor((*res)[1]))
    fail(name + ": resolution", "expected 2 integers [width, height]");
  CameraIntrinsics cam;
  cam.width = static_cast<int>((*res)[0]);
  cam.height = static_cast<int>((*res)[1]);
  cam.fx = (*k)[0];
  cam.fy = (*k)[1];
  cam.cx = (*k)[2];
  cam.cy = (*k)[3];
  const std::string model = yamlString(yaml, "distortion_model").value_or("radial-tangential");
  if (model != "radial-tangential" && model != "radtan" && model != "plumb_bob")
    fail(name + ": distortion_model", inQuotes(model) +
                                          " is not supported (only radial-tangential; pass "
                                          "EurocImportOptions::intrinsics to override)");
  if (const auto d = yamlNumbers(yaml, "distortion_coefficients", name)) {
    if (d->size() != 4 && d->size() != 5)
      fail(name + ": distortion_coefficients",
           "expected 4 or 5 numbers [k1, k2, p1, p2(, k3)], got " + std::to_string(d->size()));
    cam.distortion = {(*d)[0], (*d)[1], (*d)[2], (*d)[3], d->size() == 5 ? (*d)[4] : 0.0};
  }
  if (const std::string err = cam.check(); !err.empty()) fail(name, err);
  out.intrinsics = cam;
  return out;
}

struct ImuRow {
  int64_t tNs;
  Vec3 gyroRadPerSec;  // w_RS_S: angular velocity of the IMU in the world, in IMU coordinates
  Vec3 accel;          // a_RS_S, m/s^2: specific force (points up at rest)
};

std::vector<ImuRow> readEurocImu(const fs::path& path, const std::string& name) {
  TextLines lines(path, name);
  std::vector<ImuRow> out;
  std::optional<int64_t> previous;
  std::string_view content;
  static const char* kNames[7] = {"timestamp", "w_RS_S_x", "w_RS_S_y", "w_RS_S_z",
                                  "a_RS_S_x",  "a_RS_S_y", "a_RS_S_z"};
  while (lines.next(content)) {
    const std::vector<std::string_view> f = splitOn(content, ',');
    if (f.size() != 7)
      fail(lines.where(),
           "expected 7 columns (timestamp, gyro xyz, accel xyz), got " + std::to_string(f.size()));
    ImuRow row;
    row.tNs = parseInt(f[0], lines.where(kNames[0]));
    checkIncreasing(row.tNs, previous, lines.where(kNames[0]));
    for (int i = 0; i < 3; ++i) {
      row.gyroRadPerSec(i) = parseDouble(f[1 + i], lines.where(kNames[1 + i]));
      row.accel(i) = parseDouble(f[4 + i], lines.where(kNames[4 + i]));
    }
    out.push_back(row);
  }
  return out;
}

// An orientation at a time, in whatever frames the variable's name says.
struct StampedQuat {
  int64_t tNs;
  Quat q;
};

// Slerp between the samples around tNs; nullopt outside their time span.
std::optional<Quat> interpolate(const std::vector<StampedQuat>& samples, int64_t tNs) {
  const std::optional<Quat> q = slerpAtTime(
      samples, tNs, [](const StampedQuat& s) { return s.q; }, OutsideSpan::kNone);
  if (!q) return std::nullopt;
  return q->normalized();
}

// EuRoC's q_RS: the body (EuRoC calls it S) in the world R, p_R = R(q_RS) p_B: our R_RB.
std::vector<StampedQuat> readEurocGroundTruth(const fs::path& path, const std::string& name,
                                              double tolerance) {
  TextLines lines(path, name);
  std::vector<StampedQuat> out;
  std::optional<int64_t> previous;
  std::string_view content;
  while (lines.next(content)) {
    const std::vector<std::string_view> f = splitOn(content, ',');
    if (f.size() < 8)
      fail(lines.where(), "expected at least 8 columns (timestamp, p_RS_R xyz, q_RS wxyz), got " +
                              std::to_string(f.size()));
    const int64_t t = parseInt(f[0], lines.where("timestamp"));
    checkIncreasing(t, previous, lines.where("timestamp"));
    const Quat q(parseDouble(f[4], lines.where("q_RS_w")), parseDouble(f[5], lines.where("q_RS_x")),
                 parseDouble(f[6], lines.where("q_RS_y")),
                 parseDouble(f[7], lines.where("q_RS_z")));
    out.push_back({t, checkedUnit(q, tolerance, lines.where("q_RS_w..q_RS_z"))});
  }
  return out;
}

struct EurocFrameRow {
  int64_t tNs;
  std::string file;
  std::string where;
};

std::vector<EurocFrameRow> readEurocFrames(const fs::path& path, const std::string& name) {
  TextLines lines(path, name);
  std::vector<EurocFrameRow> out;
  std::optional<int64_t> previous;
  std::string_view content;
  while (lines.next(content)) {
    const std::vector<std::string_view> f = splitOn(content, ',');
    if (f.size() != 2)
      fail(lines.where(),
           "expected 2 columns (timestamp, filename), got " + std::to_string(f.size()));
    const int64_t t = parseInt(f[0], lines.where("timestamp"));
    checkIncreasing(t, previous, lines.where("timestamp"));
    if (f[1].empty()) fail(lines.where("filename"), "empty");
    out.push_back({t, std::string(f[1]), lines.where("filename")});
  }
  return out;
}

// Gyro integration, midpoint rule: between samples k-1 and k the body turns at the mean of
// their rates w (IMU coordinates) for dt, R_TS(k) = R_TS(k-1) Exp(w dt), so the passive
// R_ST(k) = Exp(-w dt) R_ST(k-1). Starts at the ground truth when it covers the first IMU
// sample it can, else level from the accelerometer with an arbitrary azimuth.
std::vector<SensorSample> integrateGyro(const std::vector<ImuRow>& imu,
                                        const std::vector<StampedQuat>& gtR_ST,
                                        std::vector<std::string>& notes) {
  std::vector<SensorSample> out;
  if (imu.empty()) return out;
  size_t start = 0;
  std::optional<Quat> init;
  if (!gtR_ST.empty()) {
    while (start < imu.size() && imu[start].tNs < gtR_ST.front().tNs) ++start;
    if (start < imu.size()) {
      init = interpolate(gtR_ST, imu[start].tNs);
    }
    if (init) {
      if (start > 0)
        notes.push_back("gyro: " + std::to_string(start) +
                        " IMU samples before the first ground truth sample were dropped");
      notes.push_back("gyro: integration starts at the ground-truth orientation at t_ns " +
                      std::to_string(imu[start].tNs));
    } else {
      start = 0;
      notes.push_back("gyro: the ground truth does not cover the IMU stream; started level");
    }
  }
  if (!init) {
    const Vec3 a = imu[start].accel;
    if (a.norm() > 1e-6) {
      // At rest the accelerometer reads +g along up: R_ST maps T's up (0, 1, 0) to a / |a|.
      init = Quat::FromTwoVectors(Vec3::UnitY(), a.normalized());
      notes.push_back(
          "gyro: no ground truth; initial roll and pitch from the first "
          "accelerometer sample (assumed at rest), initial azimuth arbitrary");
    } else {
      init = Quat::Identity();
      notes.push_back("gyro: no ground truth and no accelerometer reading; started at identity");
    }
  }
  Quat q = init->normalized();
  out.push_back({imu[start].tNs, q});
  for (size_t k = start + 1; k < imu.size(); ++k) {
    const double dt = static_cast<double>(imu[k].tNs - imu[k - 1].tNs) * 1e-9;
    const Vec3 w = 0.5 * (imu[k - 1].gyroRadPerSec + imu[k].gyroRadPerSec);
    const double angle = w.norm() * dt;
    if (angle > 0) q = (Quat(Eigen::AngleAxisd(-angle, w.normalized())) * q).normalized();
    out.push_back({imu[k].tNs, q});
  }
  return out;
}

fs::path resolveMav0(const fs::path& src, const std::string& camera) {
  std::error_code ec;
  if (fs::is_directory(src / "mav0", ec)) return src / "mav0";
  if (fs::is_directory(src / camera, ec)) return src;
  fail("euroc: " + src.string(), "no mav0/ folder (nor " + camera + "/ in it)");
}

}  // namespace

ImportReport importEuroc(const std::string& srcDir, const std::string& outDir,
                         const EurocImportOptions& options) {
  ImportReport report;
  const fs::path src(srcDir);
  const fs::path mav0 = resolveMav0(src, options.camera);
  const std::string prefix = mav0 == src / "mav0" ? "mav0/" : "";
  auto rel = [&](const std::string& p) { return prefix + p; };
  std::error_code ec;

  // Camera: frames, intrinsics, mounting in the body.
  const std::string cam = options.camera;
  const std::vector<EurocFrameRow> frameRows =
      readEurocFrames(mav0 / cam / "data.csv", rel(cam + "/data.csv"));
  EurocCameraYaml camYaml;
  const fs::path camYamlPath = mav0 / cam / "sensor.yaml";
  if (fs::exists(camYamlPath, ec))
    camYaml = readCameraYaml(camYamlPath, rel(cam + "/sensor.yaml"));
  else
    report.notes.push_back(rel(cam + "/sensor.yaml") + " missing");
  CameraIntrinsics intrinsics;
  if (options.intrinsics) {
    if (const std::string err = options.intrinsics->check(); !err.empty())
      fail("EurocImportOptions::intrinsics", err);
    intrinsics = *options.intrinsics;
    report.notes.push_back("intrinsics from the import options, not sensor.yaml");
  } else if (camYaml.intrinsics) {
    intrinsics = *camYaml.intrinsics;
  } else {
    fail(rel(cam + "/sensor.yaml"),
         "no intrinsics (missing file or keys): pass EurocImportOptions::intrinsics");
  }
  Mat3 R_BC = Mat3::Identity();
  std::string R_BC_from = rel(cam + "/sensor.yaml") + " T_BS";
  if (camYaml.R_BC) {
    R_BC = *camYaml.R_BC;
  } else {
    R_BC_from = "identity (no T_BS in " + rel(cam + "/sensor.yaml") + ")";
    report.notes.push_back("camera-to-body rotation unknown: taken as identity");
  }

  // IMU and ground truth.
  const fs::path imuDir = mav0 / "imu0";
  const bool haveImu = fs::exists(imuDir / "data.csv", ec);
  Mat3 R_BI = Mat3::Identity();
  std::string R_BI_from = "identity (no imu0/sensor.yaml T_BS)";
  std::optional<double> imuRateHz;
  if (haveImu && fs::exists(imuDir / "sensor.yaml", ec)) {
    const std::string name = rel("imu0/sensor.yaml");
    const SimpleYaml yaml = readSimpleYaml(imuDir / "sensor.yaml", name);
    if (const auto R = yamlRotationOfT_BS(yaml, name)) {
      R_BI = *R;
      R_BI_from = name + " T_BS";
    }
    if (const auto rate = yamlString(yaml, "rate_hz")) {
      const double hz = parseDouble(*rate, name + ": rate_hz");
      if (hz > 0) imuRateHz = hz;
    }
  }
  const fs::path gtPath = mav0 / "state_groundtruth_estimate0" / "data.csv";
  const bool haveGt = fs::exists(gtPath, ec);

  EurocOrientation orientation = options.orientation;
  if (orientation == EurocOrientation::kAuto)
    orientation = haveImu  ? EurocOrientation::kGyro
                  : haveGt ? EurocOrientation::kGroundTruth
                           : EurocOrientation::kNone;
  if (orientation == EurocOrientation::kGyro && !haveImu)
    fail(rel("imu0/data.csv"), "missing (needed for the gyro orientation)");
  if (orientation == EurocOrientation::kGroundTruth && !haveGt)
    fail(rel("state_groundtruth_estimate0/data.csv"),
         "missing (needed for the ground-truth orientation)");

  // Frames (conventions.md): R_TR turns EuRoC's z-up world R into our y-up T; W = T.
  // S is the IMU frame I. R_VS = R_VC R_CB R_BI, and from the ground truth's R_RB:
  // R_ST = R_IB R_BR R_RT = R_BI^T R_RB^T R_TR^T, R_VW = R_VS R_ST.
  const Mat3 R_TR = R_YUpFromZUp();
  const Mat3 R_VC = R_VFromOpenCvCamera();
  const Mat3 R_VS = R_VC * R_BC.transpose() * R_BI;

  std::vector<StampedQuat> gtR_ST;
  if (haveGt) {
    const std::vector<StampedQuat> gtR_RB = readEurocGroundTruth(
        gtPath, rel("state_groundtruth_estimate0/data.csv"), options.quatNormTolerance);
    gtR_ST.reserve(gtR_RB.size());
    for (const StampedQuat& s : gtR_RB)
      gtR_ST.push_back(
          {s.tNs, toQuat(R_BI.transpose() * toMatrix(s.q).transpose() * R_TR.transpose())});
  } else {
    report.notes.push_back("no state_groundtruth_estimate0: no truth.csv");
  }
  std::vector<SensorSample> sensor;
  double sensorRateHz = 0.0;
  if (orientation == EurocOrientation::kGyro) {
    const std::vector<ImuRow> imu = readEurocImu(imuDir / "data.csv", rel("imu0/data.csv"));
    sensor = integrateGyro(imu, gtR_ST, report.notes);
    report.sensorFrom = "gyro";
  } else if (orientation == EurocOrientation::kGroundTruth) {
    for (const StampedQuat& s : gtR_ST) sensor.push_back({s.tNs, s.q});
    report.sensorFrom = "ground_truth";
  } else {
    report.sensorFrom = "none";
    report.notes.push_back("no sensor stream: sensor.csv holds only its header");
  }
  if (!sensor.empty()) {
    std::vector<int64_t> times;
    for (const SensorSample& s : sensor) times.push_back(s.tNs);
    sensorRateHz =
        orientation == EurocOrientation::kGyro && imuRateHz ? *imuRateHz : medianRateHz(times);
  }
  double fps = camYaml.rateHz.value_or(0.0);
  if (fps <= 0) {
    std::vector<int64_t> times;
    for (const EurocFrameRow& r : frameRows) times.push_back(r.tNs);
    fps = medianRateHz(times);
    if (fps <= 0) fps = 20.0;  // EuRoC's camera rate; only reached with < 2 frames
  }

  RecordingMeta meta;
  meta.camera = intrinsics;
  meta.fps = fps;
  meta.sensorRateHz = sensorRateHz;
  meta.source = "euroc";
  meta.storage = options.storage;
  json prov;
  prov["importer"] = "euroc";
  prov["source_dir"] = srcDir;
  prov["camera"] = cam;
  prov["sensor_from"] = report.sensorFrom;
  prov["frames"] = {
      {"C", "EuRoC camera, OpenCV axes (x right, y down, z forward)"},
      {"B", "EuRoC body frame"},
      {"I", "EuRoC IMU imu0; our sensor frame S"},
      {"R", "EuRoC world, z up"},
      {"T", "R turned y up: R_TR = [[1,0,0],[0,0,1],[0,-1,0]]"},
      {"W", "T (theta_TW = 0); truth R_VW = R_VS R_ST(ground truth)"},
  };
  prov["R_VC"] = matrixJson(R_VC);
  prov["R_BC"] = matrixJson(R_BC);
  prov["R_BC_from"] = R_BC_from;
  prov["R_BI"] = matrixJson(R_BI);
  prov["R_BI_from"] = R_BI_from;
  prov["R_VS"] = matrixJson(R_VS);
  if (orientation == EurocOrientation::kGyro)
    prov["gyro_integration"] =
        "midpoint rate between samples, R_ST(k) = Exp(-w dt) R_ST(k-1), raw gyro (no bias "
        "removed)";
  prov["pixel_convention"] = "sensor.yaml intrinsics taken as OpenCV's (pixel centres at integers)";

  RecordingWriter writer(outDir, [&] {
    RecordingMeta m = meta;
    m.provenance = prov;
    m.provenance.get()["notes"] = report.notes;
    return m;
  }());
  for (const SensorSample& s : sensor) writer.addSensor(s);
  for (const StampedQuat& s : gtR_ST) writer.addTruth({s.tNs, toQuat(R_VS * toMatrix(s.q))});
  report.truthSamples = static_cast<int64_t>(gtR_ST.size());
  for (const EurocFrameRow& row : frameRows) {
    const fs::path file = mav0 / cam / "data" / row.file;
    const std::string name = rel(cam + "/data/" + row.file);
    if (!fs::exists(file, ec)) fail(name, "missing");
    // The header against the camera before decoding (and regular files only).
    std::string why;
    std::optional<ImageHeader> header;
    try {
      header = readImageFileHeader(file.string(), kMaxDatasetImageBytes, &why);
    } catch (const FileReadError& e) {
      fail(name, e.reason());
    }
    if (!header) fail(name, why);
    if (header->width != intrinsics.width || header->height != intrinsics.height)
      fail(name, "image is " + std::to_string(header->width) + "x" +
                     std::to_string(header->height) + ", the camera's resolution is " +
                     std::to_string(intrinsics.width) + "x" + std::to_string(intrinsics.height));
    cv::Mat image;
    try {
      image = cv::imread(file.string(), cv::IMREAD_GRAYSCALE);
    } catch (const cv::Exception& e) {
      fail(name, std::string("cannot be read: ") + e.what());
    }
    if (image.empty()) fail(name, "cannot be read");
    if (image.cols != intrinsics.width || image.rows != intrinsics.height)
      fail(name, "image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                     ", the camera's resolution is " + std::to_string(intrinsics.width) + "x" +
                     std::to_string(intrinsics.height));
    writer.addFrame(row.tNs, image);
  }
  writer.finish();
  report.frames = static_cast<int64_t>(frameRows.size());
  report.sensorSamples = static_cast<int64_t>(sensor.size());
  return report;
}

std::vector<TumPose> readTumPoses(const std::string& file, double quatNormTolerance) {
  const std::string name = fs::path(file).filename().string();
  TextLines lines(file, name);
  std::vector<TumPose> out;
  std::optional<int64_t> previous;
  std::string_view content;
  static const char* kNames[8] = {"timestamp", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};
  while (lines.next(content)) {
    const std::vector<std::string_view> f = splitWhitespace(content);
    if (f.size() != 8)
      fail(lines.where(),
           "expected 8 fields 'timestamp tx ty tz qx qy qz qw', got " + std::to_string(f.size()));
    TumPose p;
    p.tNs = parseSecondsToNs(f[0], lines.where(kNames[0]));
    checkIncreasing(p.tNs, previous, lines.where(kNames[0]));
    double v[8];
    for (int i = 1; i < 8; ++i)
      v[i] = parseDouble(f[static_cast<size_t>(i)], lines.where(kNames[i]));
    p.position = Vec3(v[1], v[2], v[3]);
    p.q_UB = checkedUnit(Quat(v[7], v[4], v[5], v[6]), quatNormTolerance, lines.where("qx..qw"));
    out.push_back(p);
  }
  return out;
}

ImportReport importTumPoses(const std::string& tumFile, const std::string& baseDir,
                            const std::string& outDir, const TumImportOptions& options) {
  ImportReport report;
  if (!isRotation(options.R_XB, 1e-9)) fail("TumImportOptions::R_XB", "not a rotation matrix");
  if (!isRotation(options.R_YU, 1e-9)) fail("TumImportOptions::R_YU", "not a rotation matrix");
  const std::vector<TumPose> poses = readTumPoses(tumFile, options.quatNormTolerance);
  const Recording base = Recording::open(baseDir);
  const bool toTruth = options.target == TumTarget::kTruth;

  // R_XY = R_XB R_BU R_UY with R_BU = R_UB^T and R_UY = R_YU^T.
  std::vector<SensorSample> converted;
  converted.reserve(poses.size());
  std::vector<int64_t> times;
  for (const TumPose& p : poses) {
    const int64_t t = p.tNs + options.timeOffsetNs;
    converted.push_back(
        {t, toQuat(options.R_XB * toMatrix(p.q_UB).transpose() * options.R_YU.transpose())});
    times.push_back(t);
  }
  const std::vector<int64_t>& frameTimes = base.frameTimesNs();
  if (!frameTimes.empty()) {
    const bool overlap = std::any_of(times.begin(), times.end(), [&](int64_t t) {
      return t >= frameTimes.front() && t <= frameTimes.back();
    });
    if (!overlap)
      fail(fs::path(tumFile).filename().string(),
           "no pose falls within the base recording's frame times [" +
               std::to_string(frameTimes.front()) + ", " + std::to_string(frameTimes.back()) +
               "] ns" +
               (times.empty() ? std::string(" (no poses)")
                              : " (poses span [" + std::to_string(times.front()) + ", " +
                                    std::to_string(times.back()) + "] ns)") +
               ": a different clock? see TumImportOptions::timeOffsetNs");
  }

  RecordingMeta meta = base.meta();
  meta.storage = options.storage;
  if (meta.simulation) {
    meta.simulation.reset();
    report.notes.push_back("the base's simulation block was dropped");
  }
  if (!toTruth) meta.sensorRateHz = medianRateHz(times);
  report.sensorFrom = toTruth ? "base" : "tum";
  json prov;
  prov["importer"] = "tum";
  prov["tum_file"] = tumFile;
  prov["target"] = toTruth ? "truth" : "sensor";
  prov["R_XB"] = matrixJson(options.R_XB);
  prov["R_YU"] = matrixJson(options.R_YU);
  prov["conversion"] = toTruth ? "R_VW = R_XB R_UB^T R_YU^T (X = V, Y = W)"
                               : "R_ST = R_XB R_UB^T R_YU^T (X = S, Y = T)";
  prov["time_offset_ns"] = options.timeOffsetNs;
  prov["base_dir"] = baseDir;
  prov["base_source"] = base.meta().source;
  if (!base.meta().provenance.get().is_null())
    prov["base_provenance"] = base.meta().provenance.get();
  prov["notes"] = report.notes;
  meta.provenance = prov;

  RecordingWriter writer(outDir, meta);
  if (toTruth) {
    for (const SensorSample& s : base.sensor()) writer.addSensor(s);
    for (const SensorSample& s : converted) writer.addTruth({s.tNs, s.R_ST});
  } else {
    for (const SensorSample& s : converted) writer.addSensor(s);
    for (const TruthSample& s : base.truth()) writer.addTruth(s);
  }
  FrameReader frames(base);
  for (int64_t i = 0; i < base.frameCount(); ++i)
    writer.addFrame(frameTimes[static_cast<size_t>(i)], frames.read(i));
  writer.finish();
  report.frames = base.frameCount();
  report.sensorSamples = static_cast<int64_t>(toTruth ? base.sensor().size() : converted.size());
  report.truthSamples = static_cast<int64_t>(toTruth ? converted.size() : base.truth().size());
  return report;
}

}  // namespace vantage
