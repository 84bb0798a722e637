#include "core/io/camera_import.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "core/util/bounded_file.h"
#include "core/util/bounded_json.h"
#include "core/util/json_text.h"
#include "core/util/message_text.h"
#include "core/util/simple_yaml.h"
#include "core/util/text.h"

namespace vantage {

namespace {

using nlohmann::json;

// The largest image side a site holds (site_limits::kMaxImageSidePx; site/ is above io/).
constexpr int kMaxImageSidePx = 16384;

class Failer {
 public:
  explicit Failer(std::string file) : file_(std::move(file)) {}
  [[noreturn]] void operator()(const std::string& field, const std::string& what) const {
    throw CameraImportError(file_ + ": " + (field.empty() ? "" : field + ": ") + what);
  }

 private:
  std::string file_;
};

// The fields of a calibration file by flattened key ("camera_matrix.data"), YAML or JSON.
class Fields {
 public:
  virtual ~Fields() = default;
  virtual bool has(const std::string& key) const = 0;
  // A number; throws naming the field when it is missing, not a number or not finite.
  virtual double number(const std::string& key) const = 0;
  // A list of numbers; throws as number().
  virtual std::vector<double> numbers(const std::string& key) const = 0;
  // Text (a string or a scalar's text); nullopt when missing.
  virtual std::optional<std::string> text(const std::string& key) const = 0;
};

// YAML's plain scalars as numbers, with its spellings of NaN and infinity refused by name.
double yamlNumber(std::string_view s, const std::string& field, const Failer& fail) {
  s = trim(s);
  if (s.empty()) fail(field, "missing a number");
  std::string lower(s);
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (lower == ".nan" || lower == "nan" || lower == ".inf" || lower == "+.inf" ||
      lower == "-.inf" || lower == "inf" || lower == "-inf")
    fail(field, "not a finite number (" + printable(s) + ")");
  double v = 0;
  const char* begin = s.data() + (s.front() == '+' ? 1 : 0);
  const auto r = std::from_chars(begin, s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size())
    fail(field, "not a number (" + inQuotes(printable(s)) + ")");
  if (!std::isfinite(v)) fail(field, "not a finite number (" + printable(s) + ")");
  return v;
}

class YamlFields : public Fields {
 public:
  YamlFields(const SimpleYaml& yaml, const Failer& fail) : yaml_(yaml), fail_(fail) {}
  // A value, or a map ("camera_matrix" of "camera_matrix.data").
  bool has(const std::string& key) const override {
    if (yaml_.has(key)) return true;
    for (const std::string& k : yaml_.keys())
      if (k.size() > key.size() && k.compare(0, key.size(), key) == 0 && k[key.size()] == '.')
        return true;
    return false;
  }
  double number(const std::string& key) const override {
    const std::optional<std::string> t = yaml_.text(key);
    if (!t) fail_(key, "missing");
    return yamlNumber(*t, key, fail_);
  }
  std::vector<double> numbers(const std::string& key) const override {
    if (!yaml_.has(key)) fail_(key, "missing");
    const std::optional<std::vector<std::string>> items = yaml_.list(key);
    if (!items)
      fail_(key, "expected a [list] of numbers, got " + inQuotes(printable(*yaml_.raw(key))));
    std::vector<double> out;
    for (const std::string& item : *items)
      out.push_back(yamlNumber(item, key + "[" + std::to_string(out.size()) + "]", fail_));
    return out;
  }
  std::optional<std::string> text(const std::string& key) const override { return yaml_.text(key); }

 private:
  const SimpleYaml& yaml_;
  const Failer& fail_;
};

class JsonFields : public Fields {
 public:
  JsonFields(const json& doc, const Failer& fail) : doc_(doc), fail_(fail) {}
  bool has(const std::string& key) const override { return find(key) != nullptr; }
  double number(const std::string& key) const override {
    const json* v = find(key);
    if (!v) fail_(key, "missing");
    return numberOf(*v, key);
  }
  std::vector<double> numbers(const std::string& key) const override {
    const json* v = find(key);
    if (!v) fail_(key, "missing");
    if (!v->is_array())
      fail_(key, std::string("expected an array of numbers, got ") + jsonTypeName(*v));
    std::vector<double> out;
    for (const json& item : *v)
      out.push_back(numberOf(item, key + "[" + std::to_string(out.size()) + "]"));
    return out;
  }
  std::optional<std::string> text(const std::string& key) const override {
    const json* v = find(key);
    if (!v) return std::nullopt;
    return v->is_string() ? v->get<std::string>() : v->dump();
  }

 private:
  const json* find(const std::string& key) const {
    const json* at = &doc_;
    size_t from = 0;
    while (true) {
      const size_t dot = key.find('.', from);
      const std::string part = key.substr(from, dot == std::string::npos ? dot : dot - from);
      if (!at->is_object()) return nullptr;
      const auto it = at->find(part);
      if (it == at->end()) return nullptr;
      at = &*it;
      if (dot == std::string::npos) return at;
      from = dot + 1;
    }
  }
  double numberOf(const json& v, const std::string& field) const {
    if (!v.is_number()) fail_(field, std::string("expected a number, got ") + jsonTypeName(v));
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail_(field, "not a finite number");
    return d;
  }
  const json& doc_;
  const Failer& fail_;
};

int imageSide(double v, const std::string& field, const Failer& fail) {
  if (v != std::floor(v) || v < 1 || v > kMaxImageSidePx)
    fail(field, "expected an image size in whole pixels from 1 to " +
                    std::to_string(kMaxImageSidePx) + ", got " + numberText(v));
  return static_cast<int>(v);
}

CameraIntrinsics checked(const CameraIntrinsics& k, const Failer& fail) {
  if (const std::string why = k.check(); !why.empty()) fail("", "the camera is not usable: " + why);
  return k;
}

// The rows and cols an OpenCV matrix declares, when it declares them, against the data's.
void checkMatrixShape(const Fields& f, const std::string& key, int rows, int cols,
                      const Failer& fail) {
  for (const auto& [part, expected] : {std::pair<const char*, int>{"rows", rows}, {"cols", cols}}) {
    const std::string field = key + "." + part;
    if (!f.has(field)) continue;
    const double got = f.number(field);
    if (got != expected)
      fail(field, "expected " + std::to_string(expected) + ", got " + numberText(got));
  }
}

// OpenCV's calibration sample: camera_matrix (3x3), distortion_coefficients (k1 k2 p1 p2
// [k3 [k4 k5 k6 [s1 s2 s3 s4 [tx ty]]]]), image_width, image_height.
CameraIntrinsics openCvCamera(const Fields& f, const Failer& fail) {
  if (!f.has("camera_matrix"))
    fail("camera_matrix",
         "missing (neither an OpenCV calibration's camera_matrix nor a Kalibr "
         "camchain's cam0 is in the file)");
  const std::vector<double> K = f.numbers("camera_matrix.data");
  if (K.size() != 9)
    fail("camera_matrix.data",
         "expected 9 numbers (3x3, row-major), got " + std::to_string(K.size()));
  checkMatrixShape(f, "camera_matrix", 3, 3, fail);
  if (K[1] != 0)
    fail("camera_matrix.data[1] (skew)",
         "is " + numberText(K[1]) + "; Vantage's camera has no skew (0 expected)");
  if (K[3] != 0 || K[6] != 0 || K[7] != 0 || K[8] != 1)
    fail("camera_matrix.data", "not a camera matrix: expected [fx 0 cx; 0 fy cy; 0 0 1]");
  CameraIntrinsics k;
  k.width = imageSide(f.number("image_width"), "image_width", fail);
  k.height = imageSide(f.number("image_height"), "image_height", fail);
  k.fx = K[0];
  k.cx = K[2];
  k.fy = K[4];
  k.cy = K[5];
  if (!f.has("distortion_coefficients"))
    fail("distortion_coefficients", "missing (a camera without distortion has [0, 0, 0, 0, 0])");
  const std::vector<double> d = f.numbers("distortion_coefficients.data");
  if (d.size() != 4 && d.size() != 5 && d.size() != 8 && d.size() != 12 && d.size() != 14)
    fail("distortion_coefficients.data",
         "expected 4, 5, 8, 12 or 14 coefficients (OpenCV's order k1 k2 p1 p2 k3 ...), got " +
             std::to_string(d.size()));
  for (size_t i = 5; i < d.size(); ++i)
    if (d[i] != 0)
      fail("distortion_coefficients.data[" + std::to_string(i) + "]",
           "is " + numberText(d[i]) +
               "; Vantage's camera has OpenCV's five coefficients k1 k2 p1 p2 k3 only (the "
               "rational, thin prism and tilted models are not supported)");
  k.distortion = {d[0], d[1], d[2], d[3], d.size() > 4 ? d[4] : 0.0};
  return checked(k, fail);
}

// Kalibr's camchain (cam0 only: Vantage's site has one camera).
CameraIntrinsics kalibrCamera(const Fields& f, const Failer& fail) {
  const std::optional<std::string> model = f.text("cam0.camera_model");
  if (!model) fail("cam0.camera_model", "missing");
  if (*model != "pinhole")
    fail("cam0.camera_model",
         inQuotes(printable(*model)) + " is not supported: Vantage's camera is a pinhole");
  const std::optional<std::string> distortion = f.text("cam0.distortion_model");
  if (!distortion) fail("cam0.distortion_model", "missing");
  if (*distortion != "radtan" && *distortion != "none")
    fail("cam0.distortion_model",
         inQuotes(printable(*distortion)) +
             " is not supported: Vantage's camera has the radial-tangential model (radtan); "
             "calibrate with --models pinhole-radtan");
  const std::vector<double> k4 = f.numbers("cam0.intrinsics");
  if (k4.size() != 4)
    fail("cam0.intrinsics",
         "expected 4 numbers [fu, fv, pu, pv], got " + std::to_string(k4.size()));
  const std::vector<double> res = f.numbers("cam0.resolution");
  if (res.size() != 2)
    fail("cam0.resolution",
         "expected 2 numbers [width, height], got " + std::to_string(res.size()));
  CameraIntrinsics k;
  k.width = imageSide(res[0], "cam0.resolution[0]", fail);
  k.height = imageSide(res[1], "cam0.resolution[1]", fail);
  k.fx = k4[0];
  k.fy = k4[1];
  k.cx = k4[2];
  k.cy = k4[3];
  if (*distortion == "radtan") {
    const std::vector<double> d = f.numbers("cam0.distortion_coeffs");
    if (d.size() != 4)
      fail("cam0.distortion_coeffs",
           "expected 4 numbers [k1, k2, r1, r2] for radtan, got " + std::to_string(d.size()));
    k.distortion = {d[0], d[1], d[2], d[3], 0.0};
  }
  return checked(k, fail);
}

}  // namespace

const char* cameraFileFormatName(CameraFileFormat format) {
  switch (format) {
    case CameraFileFormat::kOpenCvYaml:
      return "OpenCV YAML";
    case CameraFileFormat::kOpenCvJson:
      return "OpenCV JSON";
    case CameraFileFormat::kKalibrYaml:
      return "Kalibr camchain (cam0)";
  }
  return "?";
}

ImportedCamera parseCameraFile(std::string_view text, const std::string& name) {
  const Failer fail(name);
  const std::string_view content = trim(text);
  if (content.empty()) fail("", "empty file");
  ImportedCamera out;
  if (content.front() == '{') {
    JsonLimits limits;
    limits.maxBytes = kMaxCameraFileBytes;
    JsonProblem problem;
    const std::optional<json> doc = parseJsonBounded(text, limits, &problem);
    if (!doc) {
      // cv::FileStorage writes NaN and infinity as .Nan and .Inf, which are not JSON.
      const bool nonFinite = content.find(".Nan") != std::string_view::npos ||
                             content.find(".Inf") != std::string_view::npos;
      fail(problem.pointer,
           problem.message + (nonFinite ? " (the file holds .Nan or .Inf: a calibration "
                                          "with a non-finite number)"
                                        : ""));
    }
    if (!doc->is_object())
      fail("", "expected a JSON object, got " + std::string(jsonTypeName(*doc)));
    out.format = CameraFileFormat::kOpenCvJson;
    out.intrinsics = openCvCamera(JsonFields(*doc, fail), fail);
    return out;
  }
  SimpleYaml yaml;
  try {
    yaml = SimpleYaml::parse(text);
  } catch (const SimpleYamlError& e) {
    fail("", e.what());
  }
  const YamlFields fields(yaml, fail);
  bool kalibr = false;
  for (const std::string& key : yaml.keys()) kalibr = kalibr || key.rfind("cam0.", 0) == 0;
  if (kalibr && !yaml.has("camera_matrix.data")) {
    out.format = CameraFileFormat::kKalibrYaml;
    out.intrinsics = kalibrCamera(fields, fail);
  } else {
    out.format = CameraFileFormat::kOpenCvYaml;
    out.intrinsics = openCvCamera(fields, fail);
  }
  return out;
}

ImportedCamera importCameraFile(const std::string& path) {
  std::string text;
  try {
    text = readFileBounded(path, kMaxCameraFileBytes);
  } catch (const FileReadError& e) {
    throw CameraImportError(e.what());
  }
  return parseCameraFile(text, path);
}

}  // namespace vantage
