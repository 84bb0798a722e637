#include "core/io/recording.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>
#include <string_view>
#include <system_error>

#include "core/math/timed_interpolation.h"
#include "core/util/bounded_file.h"
#include "core/util/bounded_json.h"
#include "core/util/image_header.h"
#include "core/util/message_text.h"
#include "core/util/text.h"

namespace vantage {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kMetaFile = "meta.json";
constexpr const char* kFramesCsv = "frames.csv";
constexpr const char* kSensorCsv = "sensor.csv";
constexpr const char* kTruthCsv = "truth.csv";
constexpr const char* kFramesDir = "frames";
constexpr const char* kFramesAvi = "frames.avi";
constexpr const char* kFramesHeader = "index,t_ns";
constexpr const char* kSensorHeader = "t_ns,qw,qx,qy,qz,roll_deg,pitch_deg,azimuth_deg";
constexpr const char* kTruthHeader = "t_ns,qw,qx,qy,qz";
// sensor.csv's Euler columns are for people; the reader checks they describe the same
// rotation as the quaternion within this angle (the writer writes them to 1e-6 deg).
constexpr double kEulerToleranceDeg = 0.01;
// R_VS in meta.json is written as a matrix and a quaternion; they must agree this closely.
constexpr double kMountingAgreementDeg = 1e-5;

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw RecordingError(where + ": " + what);
}

// For messages: a few significant digits are what a person needs.
std::string shortText(double v, int digits = 4) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

// Unit quaternion with w >= 0 (conventions.md: the form written to files).
Quat canonical(const Quat& q) {
  Quat n = q.normalized();
  if (n.w() < 0) n.coeffs() *= -1.0;
  return n;
}

std::string pngName(int64_t index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06lld.png", static_cast<long long>(index));
  return buf;
}

std::string pngRelPath(int64_t index) { return std::string(kFramesDir) + "/" + pngName(index); }

const char* storageName(FrameStorage s) { return s == FrameStorage::kMjpgAvi ? "avi" : "png"; }

// Checks a decoded frame against the meta's camera and returns it as CV_8UC1; `colour`,
// when given, gets a 3-channel frame as it is (released for a grey one).
cv::Mat checkedFrame(cv::Mat image, const std::string& name, const CameraIntrinsics& cam,
                     cv::Mat* colour = nullptr) {
  if (colour) colour->release();
  if (image.empty()) fail(name, "cannot be read");
  if (image.depth() != CV_8U)
    fail(name,
         "expected 8-bit pixels, got depth " + std::to_string(image.depth()) + " (OpenCV code)");
  if (image.channels() == 3) {
    cv::Mat grey;
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
    if (colour) *colour = image;
    image = grey;
  } else if (image.channels() != 1) {
    fail(name, "expected a grey image, got " + std::to_string(image.channels()) + " channels");
  }
  if (image.cols != cam.width || image.rows != cam.height)
    fail(name, "image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                   ", meta.json camera is " + std::to_string(cam.width) + "x" +
                   std::to_string(cam.height));
  return image;
}

// ---------------------------------------------------------------------------------------
// meta.json

std::string joinPath(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

std::string metaWhere(const std::string& path) { return std::string(kMetaFile) + ": " + path; }

const json& member(const json& obj, const std::string& objPath, const std::string& key) {
  if (!obj.is_object())
    fail(metaWhere(objPath.empty() ? "top level" : objPath),
         std::string("expected an object, got ") + obj.type_name());
  const auto it = obj.find(key);
  if (it == obj.end()) fail(metaWhere(joinPath(objPath, key)), "missing");
  return *it;
}

double getNumber(const json& obj, const std::string& objPath, const std::string& key) {
  const json& v = member(obj, objPath, key);
  const std::string path = joinPath(objPath, key);
  if (!v.is_number()) fail(metaWhere(path), std::string("expected a number, got ") + v.type_name());
  const double d = v.get<double>();
  if (!std::isfinite(d)) fail(metaWhere(path), "not finite (" + numberText(d) + ")");
  return d;
}

int64_t getInt(const json& obj, const std::string& objPath, const std::string& key) {
  const json& v = member(obj, objPath, key);
  const std::string path = joinPath(objPath, key);
  if (v.is_number_unsigned()) {
    if (v.get<uint64_t>() > static_cast<uint64_t>(INT64_MAX)) fail(metaWhere(path), "too large");
    return static_cast<int64_t>(v.get<uint64_t>());
  }
  if (!v.is_number_integer())
    fail(metaWhere(path), std::string("expected an integer, got ") +
                              (v.is_number() ? "the number " + v.dump() : v.type_name()));
  return v.get<int64_t>();
}

uint64_t getUnsigned(const json& obj, const std::string& objPath, const std::string& key) {
  const json& v = member(obj, objPath, key);
  if (!v.is_number_unsigned())
    fail(metaWhere(joinPath(objPath, key)),
         std::string("expected a non-negative integer, got ") +
             (v.is_number() ? "the number " + v.dump() : v.type_name()));
  return v.get<uint64_t>();
}

bool getBool(const json& obj, const std::string& objPath, const std::string& key) {
  const json& v = member(obj, objPath, key);
  if (!v.is_boolean())
    fail(metaWhere(joinPath(objPath, key)),
         std::string("expected true or false, got ") + v.type_name());
  return v.get<bool>();
}

std::string getString(const json& obj, const std::string& objPath, const std::string& key) {
  const json& v = member(obj, objPath, key);
  if (!v.is_string())
    fail(metaWhere(joinPath(objPath, key)), std::string("expected a string, got ") + v.type_name());
  return v.get<std::string>();
}

const json& getObject(const json& obj, const std::string& objPath, const std::string& key) {
  const json& v = member(obj, objPath, key);
  if (!v.is_object())
    fail(metaWhere(joinPath(objPath, key)),
         std::string("expected an object, got ") + v.type_name());
  return v;
}

// A JSON array of n finite numbers.
std::vector<double> getNumbers(const json& obj, const std::string& objPath, const std::string& key,
                               size_t n) {
  const json& v = member(obj, objPath, key);
  const std::string path = joinPath(objPath, key);
  if (!v.is_array() || v.size() != n)
    fail(metaWhere(path), "expected an array of " + std::to_string(n) + " numbers");
  std::vector<double> out;
  for (size_t i = 0; i < n; ++i) {
    const std::string p = path + "[" + std::to_string(i) + "]";
    if (!v[i].is_number())
      fail(metaWhere(p), std::string("expected a number, got ") + v[i].type_name());
    out.push_back(v[i].get<double>());
    if (!std::isfinite(out.back())) fail(metaWhere(p), "not finite");
  }
  return out;
}

json matrixToJson(const Mat3& R) {
  json rows = json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({R(r, 0), R(r, 1), R(r, 2)});
  return rows;
}

Mat3 parseRotationMatrix(const json& obj, const std::string& objPath, const std::string& key) {
  const json& v = member(obj, objPath, key);
  const std::string path = joinPath(objPath, key);
  if (!v.is_array() || v.size() != 3)
    fail(metaWhere(path), "expected 3 rows of 3 numbers (row-major)");
  Mat3 R;
  for (int r = 0; r < 3; ++r) {
    const std::string rowPath = path + "[" + std::to_string(r) + "]";
    if (!v[r].is_array() || v[r].size() != 3) fail(metaWhere(rowPath), "expected 3 numbers");
    for (int c = 0; c < 3; ++c) {
      const json& e = v[r][c];
      const std::string p = rowPath + "[" + std::to_string(c) + "]";
      if (!e.is_number())
        fail(metaWhere(p), std::string("expected a number, got ") + e.type_name());
      R(r, c) = e.get<double>();
      if (!std::isfinite(R(r, c))) fail(metaWhere(p), "not finite");
    }
  }
  const double orthoError = (R.transpose() * R - Mat3::Identity()).norm();
  if (orthoError > kRecordingQuatNormTolerance || R.determinant() <= 0)
    fail(metaWhere(path), "not a rotation matrix (|R^T R - I| = " + numberText(orthoError) +
                              ", det = " + numberText(R.determinant()) + ")");
  return orthonormalize(R);
}

// The writer's meta.json, keys in reading order. counts are written only by finish().
nlohmann::ordered_json metaToJson(const RecordingMeta& m, bool complete, const int64_t* counts) {
  using ojson = nlohmann::ordered_json;
  ojson j;
  j["format"] = kRecordingFormatName;
  j["version"] = kRecordingFormatVersion;
  j["source"] = m.source;
  j["complete"] = complete;
  const CameraIntrinsics& c = m.camera;
  j["camera"] = {{"width", c.width},
                 {"height", c.height},
                 {"fx", c.fx},
                 {"fy", c.fy},
                 {"cx", c.cx},
                 {"cy", c.cy},
                 {"distortion",
                  {{"k1", c.distortion.k1},
                   {"k2", c.distortion.k2},
                   {"p1", c.distortion.p1},
                   {"p2", c.distortion.p2},
                   {"k3", c.distortion.k3}}}};
  j["fps"] = m.fps;
  j["sensor_rate_hz"] = m.sensorRateHz;
  j["frames"] = {{"storage", storageName(m.storage)}};
  if (m.colourFrames) j["frames"]["colour"] = true;  // absent: grey, as before it existed
  if (counts) j["counts"] = {{"frames", counts[0]}, {"sensor", counts[1]}, {"truth", counts[2]}};
  if (m.simulation) {
    const SimulationInfo& s = *m.simulation;
    const Quat q = toQuat(s.R_VS);
    ojson sim;
    sim["R_VS"] = matrixToJson(s.R_VS);
    sim["q_VS_wxyz"] = {q.w(), q.x(), q.y(), q.z()};
    sim["theta_TW_deg"] = s.thetaTWDeg;
    sim["panorama"] = s.panorama;
    sim["seed"] = s.seed;
    sim["sensor_model"] = s.sensorModel.get().is_null() ? json::object() : s.sensorModel.get();
    sim["head_motion"] = s.headMotion.get().is_null() ? json::object() : s.headMotion.get();
    j["simulation"] = sim;
  }
  if (!m.provenance.get().is_null()) j["provenance"] = m.provenance.get();
  j["conventions"] = {
      {"time", "integer nanoseconds (t_ns), one clock per recording"},
      {"angles", "degrees"},
      {"quaternions", "Hamilton, columns qw,qx,qy,qz (w first), unit, w >= 0"},
      {"rotations",
       "passive: R_BA maps coordinates in A to B, p_B = R_BA p_A (docs/conventions.md)"},
      {"frames",
       "W world y up; V camera x right, y up, looking down -z; S sensor body; T sensor "
       "reference, y up"},
      {"sensor_csv", "R_ST; roll/pitch/azimuth = toEuler(R_ST), Z-X-Y, for people"},
      {"truth_csv", "R_VW"},
      {"matrices", "3x3 row-major, an array of rows"}};
  return j;
}

struct ParsedMeta {
  RecordingMeta meta;
  std::optional<std::array<int64_t, 3>> counts;  // frames, sensor, truth
};

ParsedMeta parseMeta(const json& j) {
  ParsedMeta out;
  RecordingMeta& m = out.meta;
  if (!j.is_object()) fail(kMetaFile, std::string("expected an object, got ") + j.type_name());
  const std::string format = getString(j, "", "format");
  if (format != kRecordingFormatName)
    fail(metaWhere("format"),
         "expected " + inQuotes(kRecordingFormatName) + ", got " + inQuotes(format));
  const int64_t version = getInt(j, "", "version");
  if (version != kRecordingFormatVersion)
    fail(metaWhere("version"), std::to_string(version) + " is not supported (this build reads " +
                                   std::to_string(kRecordingFormatVersion) + ")");
  m.source = getString(j, "", "source");
  m.complete = getBool(j, "", "complete");

  const json& cam = getObject(j, "", "camera");
  const int64_t width = getInt(cam, "camera", "width");
  const int64_t height = getInt(cam, "camera", "height");
  if (width <= 0 || width > 1 << 16 || height <= 0 || height > 1 << 16)
    fail(metaWhere("camera"),
         "image size " + std::to_string(width) + "x" + std::to_string(height) + " out of range");
  m.camera.width = static_cast<int>(width);
  m.camera.height = static_cast<int>(height);
  m.camera.fx = getNumber(cam, "camera", "fx");
  m.camera.fy = getNumber(cam, "camera", "fy");
  m.camera.cx = getNumber(cam, "camera", "cx");
  m.camera.cy = getNumber(cam, "camera", "cy");
  const json& dist = getObject(cam, "camera", "distortion");
  m.camera.distortion.k1 = getNumber(dist, "camera.distortion", "k1");
  m.camera.distortion.k2 = getNumber(dist, "camera.distortion", "k2");
  m.camera.distortion.p1 = getNumber(dist, "camera.distortion", "p1");
  m.camera.distortion.p2 = getNumber(dist, "camera.distortion", "p2");
  m.camera.distortion.k3 = getNumber(dist, "camera.distortion", "k3");
  if (const std::string err = m.camera.check(); !err.empty()) fail(metaWhere("camera"), err);

  m.fps = getNumber(j, "", "fps");
  if (m.fps <= 0) fail(metaWhere("fps"), "must be positive, got " + numberText(m.fps));
  m.sensorRateHz = getNumber(j, "", "sensor_rate_hz");
  if (m.sensorRateHz < 0)
    fail(metaWhere("sensor_rate_hz"), "must not be negative, got " + numberText(m.sensorRateHz));

  const json& frames = getObject(j, "", "frames");
  const std::string storage = getString(frames, "frames", "storage");
  if (storage == "png")
    m.storage = FrameStorage::kPngSequence;
  else if (storage == "avi")
    m.storage = FrameStorage::kMjpgAvi;
  else
    fail(metaWhere("frames.storage"), "expected 'png' or 'avi', got " + inQuotes(storage));
  if (frames.contains("colour")) m.colourFrames = getBool(frames, "frames", "colour");

  if (m.complete) {
    const json& counts = getObject(j, "", "counts");
    std::array<int64_t, 3> c{};
    const char* keys[3] = {"frames", "sensor", "truth"};
    for (int i = 0; i < 3; ++i) {
      c[i] = getInt(counts, "counts", keys[i]);
      if (c[i] < 0) fail(metaWhere(std::string("counts.") + keys[i]), "negative");
    }
    out.counts = c;
  }

  if (j.contains("simulation")) {
    const json& sim = getObject(j, "", "simulation");
    SimulationInfo s;
    s.R_VS = parseRotationMatrix(sim, "simulation", "R_VS");
    const std::vector<double> q = getNumbers(sim, "simulation", "q_VS_wxyz", 4);
    const Quat qVS(q[0], q[1], q[2], q[3]);
    if (std::abs(qVS.norm() - 1.0) > kRecordingQuatNormTolerance)
      fail(metaWhere("simulation.q_VS_wxyz"), "norm " + shortText(qVS.norm(), 10) +
                                                  " is not 1 (tolerance " +
                                                  numberText(kRecordingQuatNormTolerance) + ")");
    const double disagreeDeg = rotationAngleDeg(toMatrix(qVS), s.R_VS);
    if (disagreeDeg > kMountingAgreementDeg)
      fail(metaWhere("simulation.q_VS_wxyz"),
           "disagrees with simulation.R_VS by " + shortText(disagreeDeg) + " deg");
    s.thetaTWDeg = getNumber(sim, "simulation", "theta_TW_deg");
    s.panorama = getString(sim, "simulation", "panorama");
    s.seed = getUnsigned(sim, "simulation", "seed");
    s.sensorModel = getObject(sim, "simulation", "sensor_model");
    s.headMotion = getObject(sim, "simulation", "head_motion");
    m.simulation = s;
  }
  if (j.contains("provenance")) m.provenance = getObject(j, "", "provenance");
  return out;
}

void checkMetaForWriting(const RecordingMeta& m) {
  const std::string where = "RecordingWriter: meta";
  if (const std::string err = m.camera.check(); !err.empty()) fail(where + ".camera", err);
  if (!std::isfinite(m.fps) || m.fps <= 0)
    fail(where + ".fps", "must be positive and finite, got " + numberText(m.fps));
  if (!std::isfinite(m.sensorRateHz) || m.sensorRateHz < 0)
    fail(where + ".sensorRateHz",
         "must be finite and not negative, got " + numberText(m.sensorRateHz));
  if (m.simulation) {
    const SimulationInfo& s = *m.simulation;
    if (!s.R_VS.allFinite() ||
        (s.R_VS.transpose() * s.R_VS - Mat3::Identity()).norm() > kRecordingQuatNormTolerance ||
        s.R_VS.determinant() <= 0)
      fail(where + ".simulation.R_VS", "not a rotation matrix");
    if (!std::isfinite(s.thetaTWDeg)) fail(where + ".simulation.thetaTWDeg", "not finite");
    if (!s.sensorModel.get().is_null() && !s.sensorModel.get().is_object())
      fail(where + ".simulation.sensorModel", "must be a JSON object (or null)");
    if (!s.headMotion.get().is_null() && !s.headMotion.get().is_object())
      fail(where + ".simulation.headMotion", "must be a JSON object (or null)");
  }
  if (!m.provenance.get().is_null() && !m.provenance.get().is_object())
    fail(where + ".provenance", "must be a JSON object (or null)");
}

// Writes a file under a temporary name in the same folder and renames it into place, so a
// reader sees the old or the new content, never half of one.
void writeFileAtomically(const fs::path& path, const std::string& content) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << content;
    out.flush();
    if (!out) fail(tmp.string(), "cannot write");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) fail(path.string(), "cannot rename " + tmp.filename().string() + ": " + ec.message());
}

// ---------------------------------------------------------------------------------------
// CSV

void appendInt(std::string& out, int64_t v) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

// Shortest text that reads back as the same double.
void appendDouble(std::string& out, double v) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

void appendFixed(std::string& out, double v, int decimals) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
  out.append(buf, r.ptr);
}

void appendQuat(std::string& out, const Quat& q) {
  for (double v : {q.w(), q.x(), q.y(), q.z()}) {
    out += ',';
    appendDouble(out, v);
  }
}

void splitCommas(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    out.push_back(trim(line.substr(start, comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
}

// Files of a recording are read only when they are regular files (a FIFO or a device would
// block or never end) of a plausible size; `name` is the file as messages call it.
constexpr size_t kMaxMetaBytes = size_t{16} << 20;
constexpr size_t kMaxCsvBytes = size_t{4} << 30;
constexpr size_t kMaxVideoBytes = size_t{256} << 30;
constexpr size_t kMaxPngBytes = size_t{256} << 20;

void requireRegularFile(const fs::path& path, const std::string& name, size_t maxBytes) {
  try {
    checkRegularFile(path.string(), maxBytes);
  } catch (const FileReadError& e) {
    fail(name, e.reason());
  }
}

// A PNG frame's header (in `bytes`, the file or its start) against the camera, before it is
// decoded: the camera's size, 8-bit, grey or colour. True for a colour frame (read converted
// to grey).
bool checkPngHeaderBytes(std::string_view bytes, const std::string& name,
                         const CameraIntrinsics& cam) {
  std::string why;
  const std::optional<ImageHeader> h = readImageHeader(bytes, &why);
  if (!h) fail(name, why);
  if (h->format != ImageFormat::kPng) fail(name, "is a " + describeImage(*h) + ", not a PNG");
  if (h->width != cam.width || h->height != cam.height)
    fail(name, "image is " + std::to_string(h->width) + "x" + std::to_string(h->height) +
                   ", meta.json camera is " + std::to_string(cam.width) + "x" +
                   std::to_string(cam.height));
  if (h->bitDepth != 8 || (h->channels != 1 && h->channels != 3))
    fail(name, "expected an 8-bit grey image, got " + describeImage(*h));
  return h->channels == 3;
}

bool checkPngFrameHeader(const fs::path& path, const std::string& name,
                         const CameraIntrinsics& cam) {
  std::string bytes;
  try {
    bytes = readFilePrefix(path.string(), kMaxPngBytes, 64);  // the IHDR chunk ends at 33
  } catch (const FileReadError& e) {
    fail(name, e.reason());
  }
  return checkPngHeaderBytes(bytes, name, cam);
}

// A whole PNG frame file: header checked, then decoded. A PNG ends with an empty IEND chunk
// (PNG spec 11.2.5); without it the file was cut short, which is said before decoding.
cv::Mat readPngFrame(const fs::path& path, const std::string& name, const CameraIntrinsics& cam,
                     cv::Mat* colour) {
  std::string bytes;
  try {
    bytes = readFileBounded(path.string(), kMaxPngBytes);
  } catch (const FileReadError& e) {
    fail(name, e.reason());
  }
  checkPngHeaderBytes(bytes, name, cam);
  static constexpr std::string_view kIend("\0\0\0\0IEND\xAE\x42\x60\x82", 12);
  if (bytes.size() < 33 + kIend.size() ||
      std::string_view(bytes).substr(bytes.size() - kIend.size()) != kIend)
    fail(name, "cut short: " + std::to_string(bytes.size()) +
                   " bytes without the IEND chunk that ends a PNG (the file was truncated)");
  cv::Mat image;
  try {
    image = cv::imdecode(cv::Mat(1, static_cast<int>(bytes.size()), CV_8UC1, bytes.data()),
                         cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    fail(name, std::string("cannot be decoded: ") + e.what());
  }
  if (image.empty()) fail(name, "cannot be decoded (corrupt PNG data)");
  return checkedFrame(image, name, cam, colour);
}

// The video's frame size against the camera, before a frame is decoded.
void checkVideoFrameSize(const cv::VideoCapture& video, const CameraIntrinsics& cam) {
  const double w = video.get(cv::CAP_PROP_FRAME_WIDTH), h = video.get(cv::CAP_PROP_FRAME_HEIGHT);
  if (w != cam.width || h != cam.height)
    fail(kFramesAvi, "frames are " + numberText(w) + "x" + numberText(h) +
                         ", meta.json camera is " + std::to_string(cam.width) + "x" +
                         std::to_string(cam.height));
}

// Streams a CSV file with a fixed header, line by line, naming file and line in errors.
class CsvReader {
 public:
  CsvReader(const fs::path& path, std::string name, const char* header, bool dropUnterminatedLast)
      : name_(std::move(name)), dropUnterminatedLast_(dropUnterminatedLast) {
    std::error_code ec;
    if (!fs::exists(path, ec)) fail(name_, "missing");
    requireRegularFile(path, name_, kMaxCsvBytes);
    in_.open(path, std::ios::binary);
    if (!in_) fail(name_, "cannot be opened");
    std::string first;
    if (!std::getline(in_, first))
      fail(name_, std::string("empty, expected the header ") + inQuotes(header));
    line_ = 1;
    if (first.size() >= 3 && first.compare(0, 3, "\xEF\xBB\xBF") == 0) first.erase(0, 3);
    if (!first.empty() && first.back() == '\r') first.pop_back();
    std::vector<std::string_view> got, want;
    splitCommas(first, got);
    splitCommas(header, want);
    if (got != want)
      fail(where(),
           std::string("expected the header ") + inQuotes(header) + ", got " + inQuotes(first));
    columns_ = want.size();
    names_ = want;
  }

  // Reads the next data row into fields(); false at the end of the file.
  bool next() {
    while (std::getline(in_, buf_)) {
      ++line_;
      const bool unterminated = in_.eof();
      if (!buf_.empty() && buf_.back() == '\r') buf_.pop_back();
      if (trim(buf_).empty()) {
        if (firstEmptyLine_ == 0) firstEmptyLine_ = line_;
        continue;
      }
      if (firstEmptyLine_ != 0)
        fail(name_ + ":" + std::to_string(firstEmptyLine_), "empty line inside the file");
      if (unterminated) {
        // The writer ends every row with a line end: a row without one was cut short.
        unterminatedLine_ = line_;
        if (dropUnterminatedLast_) return false;
      }
      splitCommas(buf_, fields_);
      if (fields_.size() != columns_)
        fail(where(), "expected " + std::to_string(columns_) + " columns (" +
                          std::to_string(columns_) + " in the header), got " +
                          std::to_string(fields_.size()) + " (truncated row?)");
      return true;
    }
    if (in_.bad()) fail(name_, "read error");
    return false;
  }

  std::string where() const { return name_ + ":" + std::to_string(line_); }
  // After the last next(): a warning when the last row had no line end, else "".
  std::string unterminatedWarning() const {
    if (unterminatedLine_ == 0) return "";
    return name_ + ":" + std::to_string(unterminatedLine_) +
           (dropUnterminatedLast_
                ? ": the last row has no line end and was dropped (the writer was interrupted)"
                : ": the last row has no line end (the file may have been cut short)");
  }
  std::string where(size_t col) const { return where() + ": " + std::string(names_[col]); }
  int64_t line() const { return line_; }

  int64_t integer(size_t col) const {
    const std::string_view f = fields_[col];
    if (f.empty()) fail(where(col), "empty");
    int64_t v = 0;
    const char* begin = f.data() + (f.front() == '+' ? 1 : 0);
    const auto r = std::from_chars(begin, f.data() + f.size(), v);
    if (r.ec == std::errc::result_out_of_range) fail(where(col), "out of range " + inQuotes(f));
    if (r.ec != std::errc() || r.ptr != f.data() + f.size())
      fail(where(col), "not an integer (" + inQuotes(f) + ")");
    return v;
  }

  double number(size_t col) const {
    const std::string_view f = fields_[col];
    if (f.empty()) fail(where(col), "empty");
    double v = 0;
    const char* begin = f.data() + (f.front() == '+' ? 1 : 0);
    const auto r = std::from_chars(begin, f.data() + f.size(), v);
    if (r.ec == std::errc::result_out_of_range) fail(where(col), "out of range " + inQuotes(f));
    if (r.ec != std::errc() || r.ptr != f.data() + f.size())
      fail(where(col), "not a number (" + inQuotes(f) + ")");
    if (!std::isfinite(v)) fail(where(col), "not finite (" + inQuotes(f) + ")");
    return v;
  }

  // Columns col..col+3 as a quaternion (w, x, y, z); checked for unit norm, normalised.
  Quat quaternion(size_t col) const {
    const Quat q(number(col), number(col + 1), number(col + 2), number(col + 3));
    const double n = q.norm();
    if (!(std::abs(n - 1.0) <= kRecordingQuatNormTolerance))
      fail(where() + ": " + std::string(names_[col]) + ".." + std::string(names_[col + 3]),
           "quaternion norm " + shortText(n, 10) + " is not 1 (tolerance " +
               numberText(kRecordingQuatNormTolerance) + ")");
    return canonical(q);
  }

  // Column col as a time strictly after the previous row's (kept by the caller).
  int64_t time(size_t col, std::optional<int64_t>& previous) const {
    const int64_t t = integer(col);
    if (previous && t <= *previous)
      fail(where(col), std::to_string(t) + " is not after the previous row's " +
                           std::to_string(*previous) + " (time must increase strictly)");
    previous = t;
    return t;
  }

 private:
  std::ifstream in_;
  std::string name_;
  bool dropUnterminatedLast_;
  std::string buf_;
  std::vector<std::string_view> fields_;
  std::vector<std::string_view> names_;
  size_t columns_ = 0;
  int64_t line_ = 0;
  int64_t firstEmptyLine_ = 0;
  int64_t unterminatedLine_ = 0;
};

// Appends rows to a CSV file; errors name the file.
class CsvWriter {
 public:
  CsvWriter(const fs::path& path, std::string name, const char* header) : name_(std::move(name)) {
    file_ = std::fopen(path.c_str(), "wb");
    if (!file_) fail("RecordingWriter: " + name_, "cannot be created");
    write(std::string(header) + "\n");
  }
  ~CsvWriter() {
    if (file_) std::fclose(file_);
  }
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  void write(const std::string& row) {
    if (std::fwrite(row.data(), 1, row.size(), file_) != row.size())
      fail("RecordingWriter: " + name_, "write failed (disk full?)");
  }
  void close() {
    if (!file_) return;
    const bool ok = std::fflush(file_) == 0 && !std::ferror(file_);
    const bool closed = std::fclose(file_) == 0;
    file_ = nullptr;
    if (!ok || !closed) fail("RecordingWriter: " + name_, "write failed (disk full?)");
  }

 private:
  std::string name_;
  std::FILE* file_ = nullptr;
};

std::string timeOrderError(const char* what, int64_t t, int64_t previous) {
  return std::string(what) + ": t_ns " + std::to_string(t) + " is not after the previous " +
         std::to_string(previous);
}

Quat checkedQuat(const Quat& q, const std::string& where) {
  const double n = q.norm();
  if (!q.coeffs().allFinite() || !(std::abs(n - 1.0) <= kRecordingQuatNormTolerance))
    fail(where, "quaternion norm " + shortText(n, 10) + " is not 1 (tolerance " +
                    numberText(kRecordingQuatNormTolerance) + ")");
  return canonical(q);
}

}  // namespace

// -----------------------------------------------------------------------------------------
// RecordingWriter

struct RecordingWriter::Impl {
  fs::path dir;
  RecordingMeta meta;
  std::optional<CsvWriter> frames, sensor, truth;
  std::unique_ptr<PngFrameWriter> pngs;  // storage "png"
  cv::VideoWriter video;                 // storage "avi"
  int64_t frameCount = 0, sensorCount = 0, truthCount = 0;
  std::optional<int64_t> lastFrameT, lastSensorT, lastTruthT;
  bool finished = false;
  std::string row;

  void checkOpen(const char* call) const {
    if (finished) fail(std::string("RecordingWriter: ") + call, "called after finish()");
  }
};

RecordingWriter::RecordingWriter(const std::string& dir, const RecordingMeta& meta,
                                 const RecordingWriterOptions& options)
    : impl_(std::make_unique<Impl>()) {
  checkMetaForWriting(meta);
  if (options.pngThreads < 0 || options.pngThreads > 64)
    fail("RecordingWriter: options.pngThreads",
         "must be 0 to 64, got " + std::to_string(options.pngThreads));
  Impl& w = *impl_;
  w.dir = dir;
  w.meta = meta;
  w.meta.complete = false;
  std::error_code ec;
  if (fs::exists(w.dir, ec)) {
    if (!fs::is_directory(w.dir, ec)) fail("RecordingWriter: " + dir, "exists and is not a folder");
    if (!fs::is_empty(w.dir, ec))
      fail("RecordingWriter: " + dir,
           "folder exists and is not empty (refusing to overwrite; choose a new folder)");
  } else {
    fs::create_directories(w.dir, ec);
    if (ec) fail("RecordingWriter: " + dir, "cannot create the folder: " + ec.message());
  }
  writeFileAtomically(w.dir / kMetaFile, metaToJson(w.meta, false, nullptr).dump(2) + "\n");
  w.frames.emplace(w.dir / kFramesCsv, kFramesCsv, kFramesHeader);
  w.sensor.emplace(w.dir / kSensorCsv, kSensorCsv, kSensorHeader);
  if (w.meta.storage == FrameStorage::kPngSequence) {
    fs::create_directory(w.dir / kFramesDir, ec);
    if (ec) fail("RecordingWriter: " + (w.dir / kFramesDir).string(), "cannot create the folder");
    w.pngs = std::make_unique<PngFrameWriter>(w.dir / kFramesDir, options.pngThreads);
  } else {
    const cv::Size size(w.meta.camera.width, w.meta.camera.height);
    w.video.open((w.dir / kFramesAvi).string(), cv::CAP_FFMPEG,
                 cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), w.meta.fps, size,
                 {cv::VIDEOWRITER_PROP_IS_COLOR, w.meta.colourFrames ? 1 : 0});
    if (!w.video.isOpened())
      fail(std::string("RecordingWriter: ") + kFramesAvi,
           "cannot open an MJPG writer (OpenCV's FFmpeg backend is needed)");
  }
}

RecordingWriter::~RecordingWriter() {
  if (!impl_ || impl_->finished) return;
  // Leave what was written readable (as an incomplete recording); never throw from here.
  try {
    if (impl_->video.isOpened()) impl_->video.release();
  } catch (...) {
  }
}

int64_t RecordingWriter::frameCount() const { return impl_->frameCount; }

void RecordingWriter::addFrame(int64_t tNs, const cv::Mat& image) {
  Impl& w = *impl_;
  w.checkOpen("addFrame");
  const std::string where = "RecordingWriter: addFrame " + std::to_string(w.frameCount);
  if (w.lastFrameT && tNs <= *w.lastFrameT)
    fail(where, timeOrderError("frame", tNs, *w.lastFrameT));
  const int expected = w.meta.colourFrames ? CV_8UC3 : CV_8UC1;
  if (image.type() != expected)
    fail(where, std::string("expected a ") + (w.meta.colourFrames ? "CV_8UC3" : "CV_8UC1") +
                    " image" + (w.meta.colourFrames ? " (a colour recording)" : "") +
                    ", got type " + std::to_string(image.type()));
  if (image.cols != w.meta.camera.width || image.rows != w.meta.camera.height)
    fail(where, "image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                    ", the camera is " + std::to_string(w.meta.camera.width) + "x" +
                    std::to_string(w.meta.camera.height));
  if (w.pngs) {
    try {
      w.pngs->write(pngName(w.frameCount), image);
    } catch (const RecordingError& e) {
      fail(where, e.what());  // this frame's failure or an earlier one's, naming its file
    }
  } else {
    w.video.write(image);
  }
  w.row.clear();
  appendInt(w.row, w.frameCount);
  w.row += ',';
  appendInt(w.row, tNs);
  w.row += '\n';
  w.frames->write(w.row);
  w.lastFrameT = tNs;
  ++w.frameCount;
}

void RecordingWriter::addSensor(const SensorSample& sample) {
  Impl& w = *impl_;
  w.checkOpen("addSensor");
  const std::string where = "RecordingWriter: addSensor " + std::to_string(w.sensorCount);
  if (w.lastSensorT && sample.tNs <= *w.lastSensorT)
    fail(where, timeOrderError("sensor sample", sample.tNs, *w.lastSensorT));
  const Quat q = checkedQuat(sample.R_ST, where);
  const EulerZXY e = toEuler(toMatrix(q));
  w.row.clear();
  appendInt(w.row, sample.tNs);
  appendQuat(w.row, q);
  for (double deg : {e.rollDeg, e.pitchDeg, e.azimuthDeg}) {
    w.row += ',';
    appendFixed(w.row, deg, 6);
  }
  w.row += '\n';
  w.sensor->write(w.row);
  w.lastSensorT = sample.tNs;
  ++w.sensorCount;
}

void RecordingWriter::addTruth(const TruthSample& sample) {
  Impl& w = *impl_;
  w.checkOpen("addTruth");
  const std::string where = "RecordingWriter: addTruth " + std::to_string(w.truthCount);
  if (w.lastTruthT && sample.tNs <= *w.lastTruthT)
    fail(where, timeOrderError("truth sample", sample.tNs, *w.lastTruthT));
  const Quat q = checkedQuat(sample.R_VW, where);
  if (!w.truth) w.truth.emplace(w.dir / kTruthCsv, kTruthCsv, kTruthHeader);
  w.row.clear();
  appendInt(w.row, sample.tNs);
  appendQuat(w.row, q);
  w.row += '\n';
  w.truth->write(w.row);
  w.lastTruthT = sample.tNs;
  ++w.truthCount;
}

void RecordingWriter::add(const SourceStep& step) {
  for (const SensorSample& s : step.sensor) addSensor(s);
  if (step.truth) addTruth(*step.truth);
  if (!impl_->meta.colourFrames) return addFrame(step.frameTNs, step.image);
  if (!step.colour.empty()) return addFrame(step.frameTNs, step.colour);
  cv::Mat bgr;
  if (!step.image.empty() && step.image.type() == CV_8UC1)
    cv::cvtColor(step.image, bgr, cv::COLOR_GRAY2BGR);
  addFrame(step.frameTNs, bgr.empty() ? step.image : bgr);
}

void RecordingWriter::finish() {
  Impl& w = *impl_;
  if (w.finished) return;
  if (w.pngs) {
    try {
      w.pngs->finish();
    } catch (const RecordingError& e) {
      fail("RecordingWriter: finish", e.what());
    }
  }
  if (w.video.isOpened()) w.video.release();
  w.frames->close();
  w.sensor->close();
  if (w.truth) w.truth->close();
  const int64_t counts[3] = {w.frameCount, w.sensorCount, w.truthCount};
  w.meta.complete = true;
  writeFileAtomically(w.dir / kMetaFile, metaToJson(w.meta, true, counts).dump(2) + "\n");
  w.finished = true;
}

// -----------------------------------------------------------------------------------------
// Recording

Recording Recording::open(const std::string& dir, const RecordingOpenOptions& options) {
  const fs::path root(dir);
  std::error_code ec;
  if (!fs::is_directory(root, ec)) fail("recording " + inQuotes(dir), "no such folder");
  Recording rec;
  rec.dir_ = dir;

  const fs::path metaPath = root / kMetaFile;
  if (!fs::exists(metaPath, ec))
    fail(kMetaFile, "missing (is " + inQuotes(dir) + " a recording folder?)");
  std::string metaText;
  try {
    metaText = readFileBounded(metaPath.string(), kMaxMetaBytes);
  } catch (const FileReadError& e) {
    fail(kMetaFile, e.reason());
  }
  JsonLimits limits;
  limits.maxBytes = kMaxMetaBytes;
  limits.maxDepth = 64;
  JsonProblem problem;
  std::optional<json> metaJson = parseJsonBounded(metaText, limits, &problem);
  if (!metaJson) {
    std::string what = problem.message;
    if (what.rfind("invalid JSON: ", 0) == 0) what.erase(0, 14);
    if (!problem.pointer.empty()) what = problem.pointer + ": " + what;
    fail(kMetaFile, "not valid JSON: " + what);
  }
  const json j = std::move(*metaJson);
  ParsedMeta parsed = parseMeta(j);
  rec.meta_ = std::move(parsed.meta);
  const bool partial = !rec.meta_.complete;
  if (partial && !options.allowIncomplete)
    fail(kMetaFile,
         "\"complete\" is false: the recording was interrupted before RecordingWriter::finish() "
         "(open it with RecordingOpenOptions::allowIncomplete to read what was written)");

  {
    CsvReader csv(root / kFramesCsv, kFramesCsv, kFramesHeader, partial);
    std::optional<int64_t> previous;
    while (csv.next()) {
      const int64_t index = csv.integer(0);
      const int64_t expected = static_cast<int64_t>(rec.frameTimesNs_.size());
      if (index != expected)
        fail(csv.where(0), "expected " + std::to_string(expected) + ", got " +
                               std::to_string(index) + " (indices run 0, 1, 2, ... in order)");
      rec.frameTimesNs_.push_back(csv.time(1, previous));
    }
    if (std::string w = csv.unterminatedWarning(); !w.empty()) rec.warnings_.push_back(w);
  }
  {
    CsvReader csv(root / kSensorCsv, kSensorCsv, kSensorHeader, partial);
    std::optional<int64_t> previous;
    while (csv.next()) {
      SensorSample s;
      s.tNs = csv.time(0, previous);
      s.R_ST = csv.quaternion(1);
      const EulerZXY e{csv.number(5), csv.number(6), csv.number(7)};
      const double offDeg = rotationAngleDeg(fromEuler(e), toMatrix(s.R_ST));
      if (offDeg > kEulerToleranceDeg)
        fail(csv.where() + ": roll_deg,pitch_deg,azimuth_deg",
             "disagree with the quaternion by " + shortText(offDeg) + " deg (tolerance " +
                 numberText(kEulerToleranceDeg) + "; the quaternion is what is read)");
      rec.sensor_.push_back(s);
    }
    if (std::string w = csv.unterminatedWarning(); !w.empty()) rec.warnings_.push_back(w);
  }
  if (fs::exists(root / kTruthCsv, ec)) {
    CsvReader csv(root / kTruthCsv, kTruthCsv, kTruthHeader, partial);
    std::optional<int64_t> previous;
    while (csv.next()) {
      TruthSample s;
      s.tNs = csv.time(0, previous);
      s.R_VW = csv.quaternion(1);
      rec.truth_.push_back(s);
    }
    if (std::string w = csv.unterminatedWarning(); !w.empty()) rec.warnings_.push_back(w);
  }

  const int64_t rows = rec.frameCount();
  if (parsed.counts) {
    const std::array<int64_t, 3> have = {rows, static_cast<int64_t>(rec.sensor_.size()),
                                         static_cast<int64_t>(rec.truth_.size())};
    const char* keys[3] = {"frames", "sensor", "truth"};
    const char* files[3] = {kFramesCsv, kSensorCsv, kTruthCsv};
    for (int i = 0; i < 3; ++i)
      if ((*parsed.counts)[i] != have[i])
        fail(metaWhere(std::string("counts.") + keys[i]),
             std::to_string((*parsed.counts)[i]) + ", but " + files[i] + " has " +
                 std::to_string(have[i]) + " rows (a file was cut short or replaced?)");
  }

  // The frames on disk against frames.csv.
  int64_t present = 0;
  if (rec.meta_.storage == FrameStorage::kPngSequence) {
    const fs::path framesDir = root / kFramesDir;
    if (!fs::is_directory(framesDir, ec)) fail(std::string(kFramesDir) + "/", "missing folder");
    while (present < rows && fs::exists(framesDir / pngName(present), ec)) ++present;
    // Every frame's header against the camera before any is decoded: a frame of another
    // size or a huge one is refused here; colour frames in a grey recording (read converted
    // to grey) and grey frames in a colour one (shown grey) are reported.
    const bool colourRecording = rec.meta_.colourFrames;
    int64_t odd = 0;
    std::string firstOdd;
    for (int64_t i = 0; i < present; ++i) {
      if (checkPngFrameHeader(framesDir / pngName(i), pngRelPath(i), rec.meta_.camera) !=
          colourRecording) {
        if (odd++ == 0) firstOdd = pngRelPath(i);
      }
    }
    if (odd > 0 && !colourRecording)
      rec.warnings_.push_back(std::to_string(odd) + " of " + std::to_string(present) +
                              " frames are colour images in a grey recording (first: " + firstOdd +
                              "); they are read converted to grey");
    if (odd > 0 && colourRecording)
      rec.warnings_.push_back(std::to_string(odd) + " of " + std::to_string(present) +
                              " frames are grey images in a colour recording (first: " + firstOdd +
                              "); they have no colour to show");
    if (!partial) {
      if (present < rows)
        fail(pngRelPath(present), "missing (frames.csv lists " + std::to_string(rows) + " frames)");
      for (const fs::directory_entry& e : fs::directory_iterator(framesDir, ec)) {
        const std::string name = e.path().filename().string();
        if (e.path().extension() != ".png") continue;
        int64_t index = -1;
        const auto r = std::from_chars(name.data(), name.data() + name.size() - 4, index);
        const bool numbered = r.ec == std::errc() && r.ptr == name.data() + name.size() - 4 &&
                              index >= 0 && name == pngName(index);
        if (!numbered || index >= rows)
          fail(std::string(kFramesDir) + "/" + name,
               "not listed in frames.csv (it lists " + std::to_string(rows) + " frames)");
      }
    }
  } else {
    const fs::path avi = root / kFramesAvi;
    if (!fs::exists(avi, ec)) fail(kFramesAvi, "missing");
    requireRegularFile(avi, kFramesAvi, kMaxVideoBytes);
    cv::VideoCapture cap(avi.string(), cv::CAP_FFMPEG);
    if (!cap.isOpened())
      fail(kFramesAvi, partial ? "cannot be opened (the writer was probably killed before the "
                                 "video was finalised)"
                               : "cannot be opened");
    present = static_cast<int64_t>(std::llround(cap.get(cv::CAP_PROP_FRAME_COUNT)));
    checkVideoFrameSize(cap, rec.meta_.camera);
    if (!partial && present != rows)
      fail(kFramesAvi,
           "has " + std::to_string(present) + " frames, frames.csv lists " + std::to_string(rows));
  }
  if (partial && present < rows) rec.frameTimesNs_.resize(static_cast<size_t>(present));

  if (rec.frameCount() > 0) rec.readFrame(0);
  return rec;
}

// -----------------------------------------------------------------------------------------
// FrameReader

struct FrameReader::Impl {
  fs::path dir;
  CameraIntrinsics camera;
  FrameStorage storage = FrameStorage::kPngSequence;
  bool colourFrames = false;
  int64_t count = 0;
  cv::VideoCapture video;
  int64_t nextVideoIndex = -1;  // the frame video.read() returns next; -1: not open

  cv::Mat read(int64_t index, cv::Mat* colourOut) {
    // Colour only in a colour recording: a grey one reads exactly as before colour existed.
    cv::Mat* colour = colourFrames ? colourOut : nullptr;
    if (colourOut && !colour) colourOut->release();
    if (index < 0 || index >= count)
      throw std::out_of_range("frame " + std::to_string(index) + " of a recording with " +
                              std::to_string(count) + " frames");
    if (storage == FrameStorage::kPngSequence) {
      const std::string rel = pngRelPath(index);
      std::error_code ec;
      if (!fs::exists(dir / rel, ec)) fail(rel, "missing");
      return readPngFrame(dir / rel, rel, camera, colour);
    }
    const std::string name = std::string(kFramesAvi) + " frame " + std::to_string(index);
    if (nextVideoIndex < 0) {
      requireRegularFile(dir / kFramesAvi, kFramesAvi, kMaxVideoBytes);
      video.open((dir / kFramesAvi).string(), cv::CAP_FFMPEG);
      if (!video.isOpened()) fail(kFramesAvi, "cannot be opened");
      checkVideoFrameSize(video, camera);
      nextVideoIndex = 0;
    }
    // Decoding forward is exact and cheap for a few frames; otherwise seek.
    constexpr int64_t kMaxSkip = 8;
    if (index < nextVideoIndex || index > nextVideoIndex + kMaxSkip) {
      video.set(cv::CAP_PROP_POS_FRAMES, static_cast<double>(index));
      nextVideoIndex = index;
    }
    while (nextVideoIndex < index) {
      if (!video.grab()) fail(name, "the video ends before it");
      ++nextVideoIndex;
    }
    cv::Mat image;
    if (!video.read(image)) fail(name, "the video ends before it");
    ++nextVideoIndex;
    return checkedFrame(image, name, camera, colour);
  }
};

FrameReader::FrameReader(const Recording& recording) : impl_(std::make_unique<Impl>()) {
  impl_->dir = recording.dir();
  impl_->camera = recording.meta().camera;
  impl_->storage = recording.meta().storage;
  impl_->colourFrames = recording.meta().colourFrames;
  impl_->count = recording.frameCount();
}

FrameReader::~FrameReader() = default;
FrameReader::FrameReader(FrameReader&&) noexcept = default;
FrameReader& FrameReader::operator=(FrameReader&&) noexcept = default;

cv::Mat FrameReader::read(int64_t index, cv::Mat* colour) { return impl_->read(index, colour); }

cv::Mat Recording::readFrame(int64_t index, cv::Mat* colour) const {
  return FrameReader(*this).read(index, colour);
}

// -----------------------------------------------------------------------------------------
// Replay

std::optional<TruthSample> interpolateTruth(const std::vector<TruthSample>& truth, int64_t tNs) {
  const std::optional<Quat> q = slerpAtTime(
      truth, tNs, [](const TruthSample& s) { return s.R_VW; }, OutsideSpan::kNone);
  if (!q) return std::nullopt;
  return TruthSample{tNs, canonical(*q)};
}

namespace {

class RecordingSource : public Source {
 public:
  explicit RecordingSource(Recording recording) : rec_(std::move(recording)), frames_(rec_) {}

  const CameraIntrinsics& camera() const override { return rec_.meta().camera; }
  double fps() const override { return rec_.meta().fps; }
  int64_t frameCount() const override { return rec_.frameCount(); }

  bool next(SourceStep& step) override {
    if (next_ >= rec_.frameCount()) return false;
    const int64_t t = rec_.frameTimesNs()[static_cast<size_t>(next_)];
    step.frameIndex = next_;
    step.frameTNs = t;
    step.image = frames_.read(next_, &step.colour);
    step.sensor.clear();
    const std::vector<SensorSample>& sensor = rec_.sensor();
    while (sensorPos_ < sensor.size() && sensor[sensorPos_].tNs <= t)
      step.sensor.push_back(sensor[sensorPos_++]);
    step.truth = interpolateTruth(rec_.truth(), t);
    ++next_;
    return true;
  }

  bool seek(int64_t index) override {
    if (index < 0 || index >= rec_.frameCount()) return false;
    next_ = index;
    // Step `index` holds the samples after frame index - 1 (step 0: from the start).
    const std::vector<SensorSample>& sensor = rec_.sensor();
    sensorPos_ = 0;
    if (index > 0) {
      const int64_t after = rec_.frameTimesNs()[static_cast<size_t>(index - 1)];
      sensorPos_ = static_cast<size_t>(
          std::upper_bound(sensor.begin(), sensor.end(), after,
                           [](int64_t t, const SensorSample& s) { return t < s.tNs; }) -
          sensor.begin());
    }
    return true;
  }

 private:
  Recording rec_;
  FrameReader frames_;
  int64_t next_ = 0;
  size_t sensorPos_ = 0;
};

}  // namespace

std::unique_ptr<Source> makeRecordingSource(const Recording& recording) {
  return std::make_unique<RecordingSource>(recording);
}

std::unique_ptr<Source> makeRecordingSource(Recording&& recording) {
  return std::make_unique<RecordingSource>(std::move(recording));
}

}  // namespace vantage
