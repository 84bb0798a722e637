#include "core/site/site_file.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <initializer_list>
#include <iomanip>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <utility>

#include "core/math/direction.h"
#include "core/util/base64.h"
#include "core/util/bounded_file.h"
#include "core/util/bounded_json.h"
#include "core/util/confined_path.h"
#include "core/util/image_header.h"
#include "core/util/json_pointer.h"
#include "core/util/json_text.h"
#include "core/util/message_text.h"
#include "core/util/sha256.h"

#ifndef VANTAGE_VERSION
#define VANTAGE_VERSION "unknown"
#endif

namespace vantage {
namespace {

namespace fs = std::filesystem;
namespace lim = site_limits;
using json = nlohmann::json;
using ojson = nlohmann::ordered_json;

constexpr const char* kFormatName = "vantage-site";
constexpr const char* kMinReaderVersion = "1.0";  // what files written here need

// ---------------------------------------------------------------------------------------
// Problems and pointers

class Problems {
 public:
  void add(std::string pointer, std::string message) {
    if (list_.size() < lim::kMaxProblems) {
      list_.push_back({std::move(pointer), std::move(message)});
    } else {
      ++dropped_;
    }
  }
  bool empty() const { return list_.empty() && dropped_ == 0; }
  std::vector<SiteProblem> take() {
    if (dropped_ > 0) {
      list_.push_back({"", "... and " + std::to_string(dropped_) + " more problems"});
      dropped_ = 0;
    }
    return std::move(list_);
  }

 private:
  std::vector<SiteProblem> list_;
  size_t dropped_ = 0;
};

std::string fmt(double v) {
  std::ostringstream s;
  s << std::setprecision(10) << v;
  return s.str();
}

// True for well-formed UTF-8 (no overlong forms, surrogates or code points past U+10FFFF),
// what JSON text and nlohmann::json's writer accept.
bool isValidUtf8(std::string_view s) {
  size_t i = 0;
  while (i < s.size()) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    size_t extra = 0;
    uint32_t cp = 0, min = 0;
    if (c < 0x80) {
      ++i;
      continue;
    } else if ((c & 0xe0) == 0xc0) {
      extra = 1, cp = c & 0x1f, min = 0x80;
    } else if ((c & 0xf0) == 0xe0) {
      extra = 2, cp = c & 0x0f, min = 0x800;
    } else if ((c & 0xf8) == 0xf0) {
      extra = 3, cp = c & 0x07, min = 0x10000;
    } else {
      return false;
    }
    if (i + extra >= s.size()) return false;
    for (size_t k = 1; k <= extra; ++k) {
      const unsigned char cc = static_cast<unsigned char>(s[i + k]);
      if ((cc & 0xc0) != 0x80) return false;
      cp = (cp << 6) | (cc & 0x3f);
    }
    if (cp < min || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) return false;
    i += extra + 1;
  }
  return true;
}

// The site loader's limits for the JSON text.
JsonLimits siteJsonLimits() {
  JsonLimits l;
  l.maxBytes = lim::kMaxFileBytes;
  l.maxDepth = lim::kMaxNestingDepth;
  l.maxValues = lim::kMaxJsonValues;
  l.maxStringBytes = lim::kMaxStringBytes;
  l.maxKeyBytes = lim::kMaxKeyBytes;
  return l;
}

std::optional<json> parseJson(const std::string& text, Problems& problems) {
  JsonProblem problem;
  std::optional<json> doc = parseJsonBounded(text, siteJsonLimits(), &problem);
  if (!doc) problems.add(std::move(problem.pointer), std::move(problem.message));
  return doc;
}

// ---------------------------------------------------------------------------------------
// Reading values with type checks
//
// A Node is a value in the document with its pointer. Accessors report what is wrong at
// the value's pointer and return nothing; an empty Node (a missing or mistyped parent,
// already reported) makes every accessor return nothing silently, so one problem is
// reported once.

class Node {
 public:
  Node() = default;
  Node(const json* value, std::string pointer, Problems* problems)
      : v_(value), ptr_(std::move(pointer)), p_(problems) {}

  explicit operator bool() const { return v_ != nullptr; }
  const json& value() const { return *v_; }
  const std::string& ptr() const { return ptr_; }
  void fail(std::string message) const {
    if (p_) p_->add(ptr_, std::move(message));
  }
  void failAt(const char* key, std::string message) const {
    if (p_) p_->add(child(ptr_, key), std::move(message));
  }

  Node get(const char* key, bool required = true) const {
    if (!v_ || !v_->is_object()) return {};
    const auto it = v_->find(key);
    if (it == v_->end()) {
      if (required) failAt(key, "missing");
      return {};
    }
    return Node(&*it, child(ptr_, key), p_);
  }
  Node element(size_t i) const {
    if (!v_ || !v_->is_array() || i >= v_->size()) return {};
    return Node(&(*v_)[i], child(ptr_, i), p_);
  }
  size_t size() const { return v_ && v_->is_array() ? v_->size() : 0; }

  // This value as an object (or nothing, reported).
  Node asObject() const {
    if (!v_) return {};
    if (!v_->is_object()) {
      fail(std::string("expected an object, got ") + jsonTypeName(*v_));
      return {};
    }
    return *this;
  }
  // This value as an array of at most maxSize elements.
  Node asArray(size_t maxSize, const char* what) const {
    if (!v_) return {};
    if (!v_->is_array()) {
      fail(std::string("expected an array, got ") + jsonTypeName(*v_));
      return {};
    }
    if (v_->size() > maxSize) {
      fail(std::to_string(v_->size()) + " " + what + ", more than the limit of " +
           std::to_string(maxSize));
      return {};
    }
    return *this;
  }
  std::optional<double> asNumber() const {
    if (!v_) return std::nullopt;
    if (!v_->is_number()) {
      fail(std::string("expected a number, got ") + jsonTypeName(*v_));
      return std::nullopt;
    }
    const double d = v_->get<double>();
    if (!std::isfinite(d)) {
      fail("expected a finite number");
      return std::nullopt;
    }
    return d;
  }
  std::optional<int64_t> asInteger(int64_t lo, int64_t hi) const {
    if (!v_) return std::nullopt;
    int64_t i = 0;
    if (v_->is_number_integer() && !v_->is_number_unsigned()) {
      i = v_->get<int64_t>();
    } else if (v_->is_number_unsigned()) {
      const uint64_t u = v_->get<uint64_t>();
      if (u > static_cast<uint64_t>(std::numeric_limits<int64_t>::max())) {
        return outOfRange(fmt(static_cast<double>(u)), lo, hi);
      }
      i = static_cast<int64_t>(u);
    } else if (v_->is_number_float()) {
      // 50.0 is the integer 50, as in JSON Schema; 50.5 and 1e300 are not integers here.
      const double d = v_->get<double>();
      if (std::floor(d) != d) {
        fail("expected an integer, got " + fmt(d));
        return std::nullopt;
      }
      if (!(std::fabs(d) < 9.2e18)) return outOfRange(fmt(d), lo, hi);
      i = static_cast<int64_t>(d);
    } else {
      fail(std::string("expected an integer, got ") + jsonTypeName(*v_));
      return std::nullopt;
    }
    if (i < lo || i > hi) return outOfRange(std::to_string(i), lo, hi);
    return i;
  }
  std::optional<bool> asBool() const {
    if (!v_) return std::nullopt;
    if (!v_->is_boolean()) {
      fail(std::string("expected true or false, got ") + jsonTypeName(*v_));
      return std::nullopt;
    }
    return v_->get<bool>();
  }
  std::optional<std::string> asText(size_t maxBytes) const {
    if (!v_) return std::nullopt;
    if (!v_->is_string()) {
      fail(std::string("expected a string, got ") + jsonTypeName(*v_));
      return std::nullopt;
    }
    const std::string& s = v_->get_ref<const std::string&>();
    if (s.size() > maxBytes) {
      fail("string of " + std::to_string(s.size()) + " bytes, more than the limit of " +
           std::to_string(maxBytes));
      return std::nullopt;
    }
    return s;
  }
  // An array of exactly `count` numbers.
  std::optional<std::vector<double>> asNumbers(size_t count) const {
    if (!v_) return std::nullopt;
    if (!v_->is_array() || v_->size() != count) {
      fail("expected an array of " + std::to_string(count) + " numbers, got " +
           (v_->is_array() ? "an array of " + std::to_string(v_->size()) : jsonTypeName(*v_)));
      return std::nullopt;
    }
    std::vector<double> out;
    for (size_t i = 0; i < count; ++i) {
      const std::optional<double> d = element(i).asNumber();
      if (!d) return std::nullopt;
      out.push_back(*d);
    }
    return out;
  }

  // Members with their types; see the accessors above.
  Node object(const char* key, bool required = true) const { return get(key, required).asObject(); }
  Node array(const char* key, size_t maxSize, const char* what) const {
    return get(key).asArray(maxSize, what);
  }
  std::optional<double> number(const char* key) const { return get(key).asNumber(); }
  std::optional<double> number(const char* key, double lo, double hi) const {
    const Node n = get(key);
    const std::optional<double> d = n.asNumber();
    if (d && (*d < lo || *d > hi)) {
      n.fail("must be between " + fmt(lo) + " and " + fmt(hi) + ", got " + fmt(*d));
      return std::nullopt;
    }
    return d;
  }
  std::optional<int64_t> integer(const char* key, int64_t lo, int64_t hi) const {
    return get(key).asInteger(lo, hi);
  }
  std::optional<bool> boolean(const char* key) const { return get(key).asBool(); }
  std::optional<std::string> text(const char* key, size_t maxBytes) const {
    return get(key).asText(maxBytes);
  }
  std::optional<std::vector<double>> numbers(const char* key, size_t count) const {
    return get(key).asNumbers(count);
  }
  // A string that must be one of `choices`.
  std::optional<std::string> choice(const char* key,
                                    std::initializer_list<const char*> choices) const {
    const Node n = get(key);
    const std::optional<std::string> s = n.asText(lim::kMaxNameBytes);
    if (!s) return std::nullopt;
    std::string list;
    for (const char* c : choices) {
      if (*s == c) return s;
      list += (list.empty() ? "\"" : ", \"") + std::string(c) + "\"";
    }
    n.fail("expected one of " + list + ", got " + quote(*s));
    return std::nullopt;
  }
  // A string that must be exactly `expected`, for the conventions this reader relies on.
  void expectText(const char* key, const char* expected) const {
    const Node n = get(key);
    const std::optional<std::string> s = n.asText(lim::kMaxNameBytes);
    if (s && *s != expected) {
      n.fail(std::string("this reader reads \"") + expected + "\" only, got " + quote(*s));
    }
  }

 private:
  std::optional<int64_t> outOfRange(const std::string& got, int64_t lo, int64_t hi) const {
    if (lo == std::numeric_limits<int64_t>::min() && hi == std::numeric_limits<int64_t>::max()) {
      fail("must fit a signed 64-bit integer, got " + got);
    } else if (hi == std::numeric_limits<int64_t>::max()) {
      fail("must be at least " + std::to_string(lo) + ", got " + got);
    } else {
      fail("must be between " + std::to_string(lo) + " and " + std::to_string(hi) + ", got " + got);
    }
    return std::nullopt;
  }

  const json* v_ = nullptr;
  std::string ptr_;
  Problems* p_ = nullptr;
};

// ---------------------------------------------------------------------------------------
// Versions

struct Version {
  int major = 0, minor = 0;
  bool operator<(const Version& o) const {
    return major != o.major ? major < o.major : minor < o.minor;
  }
  std::string str() const { return std::to_string(major) + "." + std::to_string(minor); }
};

constexpr Version kReaderVersion{kSiteFormatMajor, kSiteFormatMinor};

// "major.minor", each 0 or a number without leading zeros, at most 4 digits.
std::optional<Version> parseVersion(const std::string& s) {
  Version v;
  int* part = &v.major;
  size_t digits = 0;
  for (size_t i = 0; i <= s.size(); ++i) {
    const char c = i < s.size() ? s[i] : '\0';
    if (c >= '0' && c <= '9') {
      if (digits == 4 || (digits == 1 && *part == 0)) return std::nullopt;
      *part = *part * 10 + (c - '0');
      ++digits;
    } else if ((c == '.' && part == &v.major) || (c == '\0' && part == &v.minor)) {
      if (digits == 0) return std::nullopt;
      part = &v.minor;
      digits = 0;
    } else {
      return std::nullopt;
    }
  }
  return v;
}

std::optional<Version> readVersion(const Node& root, const char* key) {
  const Node n = root.get(key);
  const std::optional<std::string> s = n.asText(lim::kMaxNameBytes);
  if (!s) return std::nullopt;
  const std::optional<Version> v = parseVersion(*s);
  if (!v) n.fail("expected a version \"major.minor\" such as \"1.0\", got " + quote(*s));
  return v;
}

// ---------------------------------------------------------------------------------------
// The conventions block, written into every file

template <class J>
J conventionsBlock() {
  J c = J::object();
  c["reference"] = "Vantage docs/site-format.md and docs/conventions.md";
  J units = J::object();
  units["angle"] = "deg";
  units["length"] = "m";
  units["time"] = "ns";
  units["image"] = "px";
  c["units"] = units;
  J frames = J::object();
  frames["W"] = "world, the models' frame: right-handed, y up, x-z the ground plane";
  frames["C0"] = "W's axes moved to the viewpoint; landmark directions are in C0";
  frames["V"] = "viewpoint = camera: x right, y up, looking down -z";
  frames["S"] = "the orientation sensor's body, fixed to the camera by R_VS";
  frames["T"] = "the sensor's reference frame, y up: R_TW = Ry(theta_TW)";
  c["frames"] = frames;
  c["rotation"] = "passive";
  c["rotation_meaning"] = "R_BA maps coordinates from A to B: p_B = R_BA p_A";
  c["euler_order"] = "ZXY";
  c["euler_meaning"] = "R = Rz(roll) Rx(pitch) Ry(azimuth), passive elementary rotations";
  c["quaternion_order"] = "wxyz";
  c["quaternion_meaning"] = "Hamilton, unit, w >= 0, standing for the passive matrix R_BA";
  c["matrix_layout"] = "row-major";
  c["image"] = "u right, v down, origin at the centre of the top-left pixel";
  c["direction"] = "azimuth_deg = atan2(-x, -z), elevation_deg = asin(y), of a unit C0 vector";
  return c;
}

void readConventions(const Node& c) {
  const Node units = c.object("units");
  units.expectText("angle", "deg");
  units.expectText("length", "m");
  units.expectText("time", "ns");
  c.expectText("rotation", "passive");
  c.expectText("euler_order", "ZXY");
  c.expectText("quaternion_order", "wxyz");
  c.expectText("matrix_layout", "row-major");
}

// ---------------------------------------------------------------------------------------
// Sections

bool hasControlCharacter(const std::string& s) {
  for (char c : s) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) return true;
  }
  return false;
}

void readSiteSection(const Node& s, Site& site) {
  if (auto v = s.text("name", lim::kMaxNameBytes)) site.name = *v;
  if (auto v = s.text("notes", lim::kMaxNotesBytes)) site.notes = *v;
  if (auto v = s.numbers("viewpoint", 3)) site.viewpointW = Vec3((*v)[0], (*v)[1], (*v)[2]);
  if (const Node w = s.object("wgs84", false)) {
    const auto lat = w.number("lat_deg", -90, 90);
    const auto lon = w.number("lon_deg", -180, 180);
    const auto alt = w.number("alt_m");
    if (lat && lon && alt) site.wgs84 = Wgs84{*lat, *lon, *alt};
  }
  if (const Node a = s.object("authored_with", false)) {
    const auto kind = a.choice("kind", {"panorama", "recording"});
    const Node pathNode = a.get("path");
    const auto path = pathNode.asText(lim::kMaxPathBytes);
    if (path && path->empty()) pathNode.fail("expected a path, got an empty string");
    if (path && hasControlCharacter(*path)) pathNode.fail("control characters in a path");
    if (kind && path && !path->empty() && !hasControlCharacter(*path))
      site.authoredWith = AuthoredWith{
          *kind == "recording" ? AuthoredWith::Kind::kRecording : AuthoredWith::Kind::kPanorama,
          *path};
  }
}

void readCamera(const Node& c, CameraIntrinsics& k) {
  bool ok = true;
  auto take = [&ok](auto value, auto& into) {
    if (value) {
      into = *value;
    } else {
      ok = false;
    }
  };
  take(c.integer("width", 1, lim::kMaxImageSidePx), k.width);
  take(c.integer("height", 1, lim::kMaxImageSidePx), k.height);
  take(c.number("fx"), k.fx);
  take(c.number("fy"), k.fy);
  take(c.number("cx"), k.cx);
  take(c.number("cy"), k.cy);
  if (!c.choice("distortion_model", {"radtan", "plumb_bob"})) ok = false;
  // OpenCV's order (k1, k2, p1, p2, k3); Kalibr's radtan has four, k3 is then 0.
  const Node d = c.get("distortion_coeffs");
  std::optional<std::vector<double>> coeffs;
  if (d && d.value().is_array() && d.value().size() == 4) {
    coeffs = d.asNumbers(4);
    if (coeffs) coeffs->push_back(0.0);
  } else if (d && d.value().is_array() && d.value().size() != 5) {
    d.fail("expected 4 or 5 coefficients (k1, k2, p1, p2[, k3]), got " +
           std::to_string(d.value().size()));
  } else {
    coeffs = d.asNumbers(5);
  }
  if (coeffs) {
    k.distortion = Distortion{(*coeffs)[0], (*coeffs)[1], (*coeffs)[2], (*coeffs)[3], (*coeffs)[4]};
  } else {
    ok = false;
  }
  if (ok) {
    const std::string why = k.check();
    if (!why.empty()) c.fail(why);
  }
}

// ISO 8601 / RFC 3339 date-time: YYYY-MM-DDTHH:MM:SS[.frac](Z|+HH:MM|-HH:MM).
bool isIsoDateTime(const std::string& s) {
  auto digits = [&s](size_t at, size_t n, int lo, int hi) {
    if (at + n > s.size()) return false;
    int v = 0;
    for (size_t i = at; i < at + n; ++i) {
      if (s[i] < '0' || s[i] > '9') return false;
      v = v * 10 + (s[i] - '0');
    }
    return v >= lo && v <= hi;
  };
  auto is = [&s](size_t at, char c) { return at < s.size() && s[at] == c; };
  if (!(digits(0, 4, 0, 9999) && is(4, '-') && digits(5, 2, 1, 12) && is(7, '-') &&
        digits(8, 2, 1, 31) && is(10, 'T') && digits(11, 2, 0, 23) && is(13, ':') &&
        digits(14, 2, 0, 59) && is(16, ':') && digits(17, 2, 0, 60))) {
    return false;
  }
  size_t i = 19;
  if (is(i, '.')) {
    ++i;
    const size_t start = i;
    while (i < s.size() && s[i] >= '0' && s[i] <= '9') ++i;
    if (i == start) return false;
  }
  if (is(i, 'Z')) return i + 1 == s.size();
  return (is(i, '+') || is(i, '-')) && digits(i + 1, 2, 0, 23) && is(i + 3, ':') &&
         digits(i + 4, 2, 0, 59) && i + 6 == s.size();
}

void readCalibration(const Node& c, SensorCalibration& cal, CalibrationInfo& info) {
  const auto vw0 = c.number("theta_VW0_deg");
  const auto phi = c.number("phi_SV_deg");
  const auto psi = c.number("psi_SV_deg");
  const auto sv = c.number("theta_SV_deg");
  const auto tw = c.number("theta_TW_deg");
  if (vw0) cal.thetaVW0Deg = *vw0;
  if (phi) cal.phiSVDeg = *phi;
  if (psi) cal.psiSVDeg = *psi;
  if (sv) cal.thetaSVDeg = *sv;
  if (tw) cal.thetaTWDeg = *tw;
  // Optional (sites before it have none: no latency).
  const Node lag = c.get("sensor_latency_ms", false);
  if (const auto ms = lag.asNumber()) {
    if (std::abs(*ms) > SensorCalibration::kMaxSensorLatencyMs)
      lag.fail("must be between " + fmt(-SensorCalibration::kMaxSensorLatencyMs) + " and " +
               fmt(SensorCalibration::kMaxSensorLatencyMs) + ", got " + fmt(*ms));
    else
      cal.sensorLatencyMs = *ms;
  }

  // R_VS is written for people and other tools; the angles are what is loaded.
  const Node r = c.get("R_VS");
  std::optional<Mat3> R;
  if (r && (!r.value().is_array() || r.value().size() != 3)) {
    r.fail("expected 3 rows of 3 numbers (row-major), got " +
           (r.value().is_array() ? "an array of " + std::to_string(r.value().size())
                                 : std::string(jsonTypeName(r.value()))));
  } else if (r) {
    Mat3 m;
    bool ok = true;
    for (size_t i = 0; i < 3 && ok; ++i) {
      const auto row = r.element(i).asNumbers(3);
      if (row) {
        m.row(static_cast<Eigen::Index>(i)) = Eigen::RowVector3d((*row)[0], (*row)[1], (*row)[2]);
      } else {
        ok = false;
      }
    }
    if (ok) R = m;
  }
  if (R && phi && psi && sv) {
    const double diff = (*R - cal.R_VS()).cwiseAbs().maxCoeff();
    if (!(diff <= kSiteMatrixTolerance)) {
      r.fail("does not agree with phi_SV_deg, psi_SV_deg and theta_SV_deg (largest difference " +
             fmt(diff) + ", tolerance " + fmt(kSiteMatrixTolerance) +
             "); the angles are what Vantage uses");
    }
  }

  if (auto v = c.boolean("calibrated")) info.calibrated = *v;
  const Node t = c.get("created_utc");
  if (auto v = t.asText(64)) {
    if (!v->empty() && !isIsoDateTime(*v)) {
      t.fail("expected an ISO 8601 UTC time such as \"2026-12-13T07:00:00Z\" (or \"\"), got " +
             quote(*v));
    } else {
      info.createdUtc = *v;
    }
  }
  if (auto v = c.text("method", lim::kMaxMethodBytes)) info.method = *v;
}

// Returns N when the matcher section is valid enough to check templates against it.
std::optional<int> readMatcher(const Node& m, SiteMatcher& out) {
  CompensatorOptions& t = out.compensator;
  bool ok = true;
  auto take = [&ok](auto value, auto& into) {
    if (value) {
      into = static_cast<std::remove_reference_t<decltype(into)>>(*value);
    } else {
      ok = false;
    }
  };
  const auto n = m.integer("template_size_px", lim::kMinTemplateSizePx, lim::kMaxTemplateSizePx);
  take(n, out.templateSizePx);
  take(m.integer("search_half_width_px", 1, lim::kMaxSearchHalfSizePx), t.searchHalfWidthPx);
  take(m.integer("search_half_height_px", 1, lim::kMaxSearchHalfSizePx), t.searchHalfHeightPx);
  if (auto s = m.choice("score", {"ssd", "zncc"})) {
    t.match.score = *s == "ssd" ? MatchScore::kSsd : MatchScore::kZncc;
  } else {
    ok = false;
  }
  take(m.number("min_similarity"), t.match.minSimilarity);
  take(m.integer("min_reliable", 1, lim::kMaxLandmarks), t.minReliable);
  if (auto s = m.choice("mode", {"paper", "full"})) {
    t.mode = *s == "paper" ? CorrectionMode::kPaper : CorrectionMode::kFull;
  } else {
    ok = false;
  }
  take(m.number("outlier_mad_factor", 0, 1e6), t.outlierMadFactor);
  take(m.number("outlier_floor_deg", 0, 180), t.outlierFloorDeg);
  take(m.number("max_step_deg"), t.maxStepDeg);
  take(m.boolean("reacquire"), t.reacquire);
  take(m.integer("lost_after_frames", 1, 1000000), t.lostAfterFrames);
  take(m.integer("reacquire_half_range_px", 1, lim::kMaxReacquireHalfRangePx),
       t.reacquireHalfRangePx);
  take(m.number("reacquire_agreement_deg", 0, 180), t.reacquireAgreementDeg);
  // Optional: off in sites written before it, as by default.
  if (const Node r = m.get("landmark_roll", false)) take(r.asBool(), t.landmarkRoll);
  // Optional: on when absent, the runtime's defaults, in sites written before them too.
  if (const Node r = m.get("azimuth_model", false)) take(r.asBool(), t.azimuthModel);
  if (const Node r = m.get("visual_gyro", false)) take(r.asBool(), t.visualGyro);
  if (ok) {
    const std::string why = t.check();
    if (!why.empty()) m.fail(why);
  }
  if (!n) return std::nullopt;
  return static_cast<int>(*n);
}

void readTemplate(const Node& t, std::optional<int> n, cv::Mat& out) {
  const auto w = t.integer("width", 0, INT_MAX);
  const auto h = t.integer("height", 0, INT_MAX);
  bool sizeOk = false;
  if (w && h) {
    if (n && (*w != *n || *h != *n)) {
      t.fail("expected " + std::to_string(*n) + "x" + std::to_string(*n) + ", got " +
             std::to_string(*w) + "x" + std::to_string(*h));
    } else if (!n && (*w != *h || *w < lim::kMinTemplateSizePx || *w > lim::kMaxTemplateSizePx)) {
      t.fail("expected a square template of " + std::to_string(lim::kMinTemplateSizePx) + " to " +
             std::to_string(lim::kMaxTemplateSizePx) + " px, got " + std::to_string(*w) + "x" +
             std::to_string(*h));
    } else {
      sizeOk = n.has_value();
    }
  }
  const Node b64 = t.get("png_base64");
  const auto text = b64.asText(base64EncodedSize(lim::kMaxPngBytes));
  const Node shaNode = t.get("sha256");
  auto sha = shaNode.asText(lim::kMaxNameBytes);
  if (sha && !isSha256Hex(*sha)) {
    shaNode.fail("expected 64 lower-case hex digits, got " + quote(*sha));
    sha.reset();
  }
  if (!text) return;
  std::string why;
  const std::optional<std::vector<uint8_t>> png = base64Decode(*text, &why);
  if (!png) {
    b64.fail("invalid base64: " + why);
    return;
  }
  if (!sha) return;
  const std::string actual = sha256Hex(png->data(), png->size());
#ifndef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
  // (Fuzzers go on to the PNG decoder instead: they cannot forge the hash.)
  if (actual != *sha) {
    shaNode.fail("does not match the PNG bytes, which hash to " + actual);
    return;
  }
#endif
  if (!sizeOk) return;
  // Decode only what the header says is the expected small greyscale image.
  const std::optional<ImageHeader> header =
      readImageHeader(std::string_view(reinterpret_cast<const char*>(png->data()), png->size()));
  if (!header || header->format != ImageFormat::kPng) {
    b64.fail("not a PNG image (no PNG signature and IHDR chunk)");
    return;
  }
  if (header->width != *w || header->height != *h) {
    b64.fail("the PNG is " + std::to_string(header->width) + "x" + std::to_string(header->height) +
             ", the template says " + std::to_string(*w) + "x" + std::to_string(*h));
    return;
  }
  if (header->bitDepth != 8 || header->pngColourType != 0) {
    b64.fail("the PNG must be 8-bit greyscale (bit depth 8, colour type 0), got bit depth " +
             std::to_string(header->bitDepth) + ", colour type " +
             std::to_string(header->pngColourType));
    return;
  }
  cv::Mat img;
  try {
    const cv::Mat buffer(1, static_cast<int>(png->size()), CV_8UC1,
                         const_cast<uint8_t*>(png->data()));
    img = cv::imdecode(buffer, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    img.release();
  }
  if (img.empty() || img.type() != CV_8UC1 || img.cols != *w || img.rows != *h) {
    b64.fail("the PNG data is corrupt or not an 8-bit greyscale image");
    return;
  }
  out = img;
}

void readLandmarks(const Node& arr, std::optional<int> n, std::vector<Landmark>& out) {
  std::map<int64_t, std::string> ids;
  for (size_t i = 0; i < arr.size(); ++i) {
    const Node l = arr.element(i).asObject();
    if (!l) continue;
    Landmark lm;
    if (auto id = l.integer("id", 0, INT_MAX - 1)) {
      lm.id = static_cast<int>(*id);
      const auto [it, inserted] = ids.emplace(*id, l.ptr());
      if (!inserted) {
        l.failAt("id", "duplicate id " + std::to_string(*id) + " (also at " + it->second + ")");
      }
    }
    if (auto v = l.text("label", lim::kMaxNameBytes)) lm.label = *v;

    const Node dn = l.get("direction_c0");
    bool unit = false;
    if (auto v = dn.asNumbers(3)) {
      lm.directionC0 = Vec3((*v)[0], (*v)[1], (*v)[2]);
      const double norm = lm.directionC0.norm();
      if (!(std::fabs(norm - 1.0) <= kSiteUnitTolerance)) {
        dn.fail("not a unit vector: its norm is " + fmt(norm) + " (must be 1 within " +
                fmt(kSiteUnitTolerance) + ")");
      } else if (!TangentFrame::of(lm.directionC0)) {
        dn.fail("too close to straight up or down: landmarks there cannot be tracked");
      } else {
        unit = true;
      }
    }
    const Node az = l.get("azimuth_deg");
    const Node el = l.get("elevation_deg");
    const auto azimuth = az.asNumber();
    const auto elevation = el.asNumber();
    if (unit) {
      const Vec3& d = lm.directionC0;
      const double wantAz = directionAzimuthDeg(d);
      const double wantEl = directionElevationDeg(d);
      if (azimuth && !(std::fabs(angleDiffDeg(*azimuth, wantAz)) <= kSiteAngleToleranceDeg)) {
        az.fail(fmt(*azimuth) + " does not agree with direction_c0, whose azimuth is " +
                fmt(wantAz) + " (tolerance " + fmt(kSiteAngleToleranceDeg) + " deg)");
      }
      if (elevation && !(std::fabs(*elevation - wantEl) <= kSiteAngleToleranceDeg)) {
        el.fail(fmt(*elevation) + " does not agree with direction_c0, whose elevation is " +
                fmt(wantEl) + " (tolerance " + fmt(kSiteAngleToleranceDeg) + " deg)");
      }
    }

    readTemplate(l.object("template"), n, lm.tmpl);

    if (const Node c = l.object("capture")) {
      if (auto v = c.number("roll_deg")) lm.captureRollDeg = *v;
      const Node qn = c.get("R_VW");
      if (auto q = qn.asNumbers(4)) {
        const Quat quat((*q)[0], (*q)[1], (*q)[2], (*q)[3]);
        const double norm = quat.norm();
        if (!(std::fabs(norm - 1.0) <= kSiteUnitTolerance)) {
          qn.fail("not a unit quaternion (w, x, y, z): its norm is " + fmt(norm) +
                  " (must be 1 within " + fmt(kSiteUnitTolerance) + ")");
        } else {
          lm.captureR_VW = toMatrix(quat);
        }
      }
      if (auto v = c.integer("t_ns", std::numeric_limits<int64_t>::min(),
                             std::numeric_limits<int64_t>::max())) {
        lm.captureTNs = *v;
      }
    }
    if (const Node q = l.object("quality")) {
      if (auto v = q.number("texture")) lm.quality.texture = *v;
      if (auto v = q.number("uniqueness")) lm.quality.uniqueness = *v;
      // Optional: sites written before it was judged.
      if (auto v = q.get("reacquisition_uniqueness", false).asNumber())
        lm.quality.reacquisitionUniqueness = *v;
      if (auto v = q.boolean("weak_texture")) lm.quality.weakTexture = *v;
      if (auto v = q.boolean("weak_uniqueness")) lm.quality.weakUniqueness = *v;
    }
    if (auto v = l.boolean("enabled")) lm.enabled = *v;
    out.push_back(std::move(lm));
  }
}

bool isAsciiLetter(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z'); }
bool isAsciiDigit(char c) { return c >= '0' && c <= '9'; }

// What is wrong with a model path on its own, if anything.
std::optional<std::string> modelPathProblem(const std::string& p) {
  if (p.empty()) return "must not be empty";
  for (char c : p) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) return "contains a control character";
  }
  if (p[0] == '/') {
    return "must be relative to the site's folder, got the absolute path " + quote(p);
  }
  const bool letter0 = isAsciiLetter(p[0]);
  if (letter0 && p.size() >= 2 && p[1] == ':') {
    return "must be relative to the site's folder, got a drive letter in " + quote(p);
  }
  if (p.find('\\') != std::string::npos) {
    return "must use '/' as the separator, got a backslash in " + quote(p);
  }
  // A URI scheme: a letter, then letters, digits, '+', '-' or '.', then ':'.
  size_t i = 1;
  while (i < p.size() &&
         (isAsciiLetter(p[i]) || isAsciiDigit(p[i]) || p[i] == '+' || p[i] == '-' || p[i] == '.')) {
    ++i;
  }
  if (letter0 && i < p.size() && p[i] == ':') {
    return "is a URI (" + quote(p.substr(0, i + 1)) +
           "); models are files relative to the site's folder and nothing is fetched";
  }
  if (p.find(':') != std::string::npos) return "must not contain ':', got " + quote(p);
  size_t start = 0;
  while (start <= p.size()) {
    const size_t end = std::min(p.find('/', start), p.size());
    const std::string_view part(p.data() + start, end - start);
    if (part.empty()) return "has an empty path component in " + quote(p);
    if (part == "..") return "must stay inside the site's folder, got '..' in " + quote(p);
    if (part == ".") return "has a '.' component in " + quote(p);
    start = end + 1;
  }
  return std::nullopt;
}

void readModels(const Node& arr, const std::string& siteDir, std::vector<ModelRef>& out) {
  std::map<std::string, std::string> seen;
  std::error_code ec;
  std::optional<fs::path> base;
  if (!siteDir.empty()) {
    fs::path b = fs::weakly_canonical(fs::absolute(siteDir, ec), ec);
    if (!ec) base = b;
  }
  for (size_t i = 0; i < arr.size(); ++i) {
    const Node m = arr.element(i).asObject();
    if (!m) continue;
    ModelRef ref;
    const Node pn = m.get("path");
    if (auto p = pn.asText(lim::kMaxPathBytes)) {
      if (auto why = modelPathProblem(*p)) {
        pn.fail(*why);
      } else if (const auto [it, inserted] = seen.emplace(*p, pn.ptr()); !inserted) {
        pn.fail("the same model as " + it->second);
      } else {
        ref.path = *p;
        if (!siteDir.empty() && !base) {
          pn.fail("cannot resolve the site's folder " + quote(siteDir));
        } else if (base) {
          if (auto outside = pathLeavesFolder(*base, *p, "the site's folder")) pn.fail(*outside);
        }
      }
    }
    const Node sn = m.get("sha256");
    if (auto s = sn.asText(lim::kMaxNameBytes)) {
      if (isSha256Hex(*s)) {
        ref.sha256 = *s;
      } else {
        sn.fail("expected 64 lower-case hex digits, got " + quote(*s));
      }
    }
    out.push_back(std::move(ref));
  }
}

// ---------------------------------------------------------------------------------------
// Migration

// Version 0.9 (the prototype layout, docs/site-format.md "Older versions"): no
// min_reader_version or conventions; camera "distortion" for distortion_coeffs and no
// distortion_model; calibration angles "theta_vw0", "phi_sv", "psi_sv", "theta_sv",
// "theta_tw" and no R_VS; matcher without the reacquisition fields; landmark "direction"
// for direction_c0, no azimuth_deg / elevation_deg, templates without sha256. Migration
// fills in what 1.0 added and leaves anything it cannot make sense of for the 1.0 checks.
json migrateFrom0_9(json doc) {
  auto rename = [](json& obj, const char* from, const char* to) {
    if (!obj.is_object() || !obj.contains(from) || obj.contains(to)) return;
    obj[to] = std::move(obj[from]);
    obj.erase(from);
  };
  auto member = [](json& obj, const char* key) -> json* {
    if (!obj.is_object()) return nullptr;
    const auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
  };
  auto numbers = [](const json* v, size_t count) -> std::optional<std::vector<double>> {
    if (!v || !v->is_array() || v->size() != count) return std::nullopt;
    std::vector<double> out;
    for (const json& x : *v) {
      if (!x.is_number()) return std::nullopt;
      out.push_back(x.get<double>());
    }
    return out;
  };

  doc["version"] = kSiteFormatVersion;
  doc["min_reader_version"] = kMinReaderVersion;
  if (!doc.contains("conventions")) doc["conventions"] = conventionsBlock<json>();

  if (json* cam = member(doc, "camera"); cam && cam->is_object()) {
    rename(*cam, "distortion", "distortion_coeffs");
    if (!cam->contains("distortion_model")) (*cam)["distortion_model"] = "radtan";
  }
  if (json* cal = member(doc, "calibration"); cal && cal->is_object()) {
    rename(*cal, "theta_vw0", "theta_VW0_deg");
    rename(*cal, "phi_sv", "phi_SV_deg");
    rename(*cal, "psi_sv", "psi_SV_deg");
    rename(*cal, "theta_sv", "theta_SV_deg");
    rename(*cal, "theta_tw", "theta_TW_deg");
    const json* phi = member(*cal, "phi_SV_deg");
    const json* psi = member(*cal, "psi_SV_deg");
    const json* sv = member(*cal, "theta_SV_deg");
    if (!cal->contains("R_VS") && phi && psi && sv && phi->is_number() && psi->is_number() &&
        sv->is_number()) {
      const Mat3 R = fromEuler(phi->get<double>(), psi->get<double>(), sv->get<double>())
                         .transpose();  // R_VS = R_SV^T
      json rows = json::array();
      for (int r = 0; r < 3; ++r) rows.push_back({R(r, 0), R(r, 1), R(r, 2)});
      (*cal)["R_VS"] = rows;
    }
  }
  if (json* m = member(doc, "matcher"); m && m->is_object()) {
    const CompensatorOptions defaults;
    if (!m->contains("reacquire")) (*m)["reacquire"] = defaults.reacquire;
    if (!m->contains("lost_after_frames")) (*m)["lost_after_frames"] = defaults.lostAfterFrames;
    if (!m->contains("reacquire_half_range_px")) {
      (*m)["reacquire_half_range_px"] = defaults.reacquireHalfRangePx;
    }
    if (!m->contains("reacquire_agreement_deg")) {
      (*m)["reacquire_agreement_deg"] = defaults.reacquireAgreementDeg;
    }
  }
  if (json* lms = member(doc, "landmarks"); lms && lms->is_array()) {
    for (json& l : *lms) {
      if (!l.is_object()) continue;
      rename(l, "direction", "direction_c0");
      if (auto d = numbers(member(l, "direction_c0"), 3)) {
        const Vec3 v((*d)[0], (*d)[1], (*d)[2]);
        const double norm = v.norm();
        if (norm > 0 && std::isfinite(norm)) {
          if (!l.contains("azimuth_deg")) l["azimuth_deg"] = directionAzimuthDeg(v);
          if (!l.contains("elevation_deg")) {
            l["elevation_deg"] = directionElevationDeg(v);
          }
        }
      }
      json* t = member(l, "template");
      const json* b64 = t ? member(*t, "png_base64") : nullptr;
      if (t && b64 && b64->is_string() && !t->contains("sha256") &&
          b64->get_ref<const std::string&>().size() <= base64EncodedSize(lim::kMaxPngBytes)) {
        if (auto bytes = base64Decode(b64->get_ref<const std::string&>())) {
          (*t)["sha256"] = sha256Hex(bytes->data(), bytes->size());
        }
      }
    }
  }
  return doc;
}

// ---------------------------------------------------------------------------------------
// The document

Site readDocument(const json& doc, const std::string& siteDir, Problems& problems) {
  Site site;
  const Node top = Node(&doc, "", &problems).asObject();
  if (!top) return site;

  const Node format = top.get("format");
  if (!format) return site;
  const std::optional<std::string> name = format.asText(lim::kMaxNameBytes);
  if (!name) return site;
  if (*name != kFormatName) {
    format.fail(std::string("expected \"") + kFormatName + "\", got " + quote(*name) +
                ": not a Vantage site file");
    return site;
  }
  const std::optional<Version> version = readVersion(top, "version");
  if (!version) return site;
  if (version->major > kReaderVersion.major) {
    top.failAt("version", "the file is version " + version->str() +
                              ", newer than this reader, which reads version " +
                              kReaderVersion.str() + " and older: a newer Vantage is needed");
    return site;
  }
  json migrated;
  const json* body = &doc;
  if (version->major < kReaderVersion.major) {
    if (version->major != 0 || version->minor != 9) {
      top.failAt("version", "version " + version->str() +
                                " is older than any this reader migrates (0.9 and newer)");
      return site;
    }
    migrated = migrateFrom0_9(doc);
    body = &migrated;
  } else {
    const std::optional<Version> needs = readVersion(top, "min_reader_version");
    if (!needs) return site;
    if (kReaderVersion < *needs) {
      top.failAt("min_reader_version",
                 "the file (version " + version->str() + ") needs a reader of version " +
                     needs->str() + " or newer; this reader is version " + kReaderVersion.str());
      return site;
    }
  }

  const Node root(body, "", &problems);
  root.text("generator", lim::kMaxNameBytes);
  readConventions(root.object("conventions"));
  readSiteSection(root.object("site"), site);
  readCamera(root.object("camera"), site.camera);
  readCalibration(root.object("calibration"), site.calibration, site.calibrationInfo);
  const std::optional<int> n = readMatcher(root.object("matcher"), site.matcher);
  readLandmarks(root.array("landmarks", lim::kMaxLandmarks, "landmarks"), n, site.landmarks);
  readModels(root.array("models", lim::kMaxModels, "models"), siteDir, site.models);
  return site;
}

Site parseOrThrow(const std::string& text, const std::string& siteDir, const std::string& file) {
  Problems problems;
  Site site;
#ifndef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
  // Nothing should throw past the checks above; if something does, it is still only a bad
  // file to the caller. (Fuzzers see it escape instead, as the bug it is.)
  try {
#endif
    if (std::optional<json> doc = parseJson(text, problems)) {
      site = readDocument(*doc, siteDir, problems);
    }
#ifndef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
  } catch (const nlohmann::json::exception& e) {
    problems.add("", std::string("internal error reading the document: ") + e.what());
  } catch (const cv::Exception& e) {
    problems.add("", std::string("internal error decoding an image: ") + e.what());
  }
#endif
  if (!problems.empty()) throw SiteFileError(file, problems.take());
  return site;
}

std::string folderOf(const std::string& path) {
  const fs::path dir = fs::path(path).parent_path();
  return dir.empty() ? std::string(".") : dir.string();
}

std::string readFileCapped(const std::string& path) {
  try {
    return readFileBounded(path, lim::kMaxFileBytes);
  } catch (const FileReadError& e) {
    throw SiteFileError(path, {{"", e.reason()}});
  }
}

// ---------------------------------------------------------------------------------------
// Writing

class Writer {
 public:
  explicit Writer(Problems& problems) : p_(problems) {}

  double num(const std::string& ptr, double v) {
    if (!std::isfinite(v)) p_.add(ptr, "not a finite number (" + fmt(v) + ")");
    return std::isfinite(v) ? v : 0.0;
  }
  std::string str(const std::string& ptr, const std::string& s) {
    if (isValidUtf8(s)) return s;
    p_.add(ptr, "not valid UTF-8");
    return "";
  }
  ojson vec(const std::string& ptr, const Vec3& v) {
    return ojson::array({num(ptr, v.x()), num(ptr, v.y()), num(ptr, v.z())});
  }

  ojson document(const Site& site) {
    ojson doc = ojson::object();
    doc["format"] = kFormatName;
    doc["version"] = kSiteFormatVersion;
    doc["min_reader_version"] = kMinReaderVersion;
    doc["generator"] = std::string("vantage ") + VANTAGE_VERSION;
    doc["conventions"] = conventionsBlock<ojson>();

    ojson s = ojson::object();
    s["name"] = str("/site/name", site.name);
    s["notes"] = str("/site/notes", site.notes);
    s["viewpoint"] = vec("/site/viewpoint", site.viewpointW);
    if (site.wgs84) {
      ojson w = ojson::object();
      w["lat_deg"] = num("/site/wgs84/lat_deg", site.wgs84->latitudeDeg);
      w["lon_deg"] = num("/site/wgs84/lon_deg", site.wgs84->longitudeDeg);
      w["alt_m"] = num("/site/wgs84/alt_m", site.wgs84->altitudeM);
      s["wgs84"] = w;
    }
    if (site.authoredWith) {
      ojson a = ojson::object();
      a["kind"] =
          site.authoredWith->kind == AuthoredWith::Kind::kRecording ? "recording" : "panorama";
      a["path"] = str("/site/authored_with/path", site.authoredWith->path);
      s["authored_with"] = a;
    }
    doc["site"] = s;

    const CameraIntrinsics& k = site.camera;
    ojson c = ojson::object();
    c["width"] = k.width;
    c["height"] = k.height;
    c["fx"] = num("/camera/fx", k.fx);
    c["fy"] = num("/camera/fy", k.fy);
    c["cx"] = num("/camera/cx", k.cx);
    c["cy"] = num("/camera/cy", k.cy);
    c["distortion_model"] = "radtan";
    const Distortion& d = k.distortion;
    const std::string dp = "/camera/distortion_coeffs";
    c["distortion_coeffs"] =
        ojson::array({num(dp, d.k1), num(dp, d.k2), num(dp, d.p1), num(dp, d.p2), num(dp, d.k3)});
    doc["camera"] = c;

    const SensorCalibration& cal = site.calibration;
    ojson cb = ojson::object();
    cb["theta_VW0_deg"] = num("/calibration/theta_VW0_deg", cal.thetaVW0Deg);
    cb["phi_SV_deg"] = num("/calibration/phi_SV_deg", cal.phiSVDeg);
    cb["psi_SV_deg"] = num("/calibration/psi_SV_deg", cal.psiSVDeg);
    cb["theta_SV_deg"] = num("/calibration/theta_SV_deg", cal.thetaSVDeg);
    cb["theta_TW_deg"] = num("/calibration/theta_TW_deg", cal.thetaTWDeg);
    cb["sensor_latency_ms"] = num("/calibration/sensor_latency_ms", cal.sensorLatencyMs);
    const Mat3 R = cal.R_VS();
    ojson rows = ojson::array();
    for (int r = 0; r < 3; ++r) {
      const bool finite = R.row(r).allFinite();
      rows.push_back(
          ojson::array({finite ? R(r, 0) : 0.0, finite ? R(r, 1) : 0.0, finite ? R(r, 2) : 0.0}));
    }
    cb["R_VS"] = rows;
    cb["calibrated"] = site.calibrationInfo.calibrated;
    cb["created_utc"] = str("/calibration/created_utc", site.calibrationInfo.createdUtc);
    cb["method"] = str("/calibration/method", site.calibrationInfo.method);
    doc["calibration"] = cb;

    const CompensatorOptions& t = site.matcher.compensator;
    ojson m = ojson::object();
    m["template_size_px"] = site.matcher.templateSizePx;
    m["search_half_width_px"] = t.searchHalfWidthPx;
    m["search_half_height_px"] = t.searchHalfHeightPx;
    m["score"] = t.match.score == MatchScore::kSsd ? "ssd" : "zncc";
    m["min_similarity"] = num("/matcher/min_similarity", t.match.minSimilarity);
    m["min_reliable"] = t.minReliable;
    m["mode"] = t.mode == CorrectionMode::kPaper ? "paper" : "full";
    m["outlier_mad_factor"] = num("/matcher/outlier_mad_factor", t.outlierMadFactor);
    m["outlier_floor_deg"] = num("/matcher/outlier_floor_deg", t.outlierFloorDeg);
    m["max_step_deg"] = num("/matcher/max_step_deg", t.maxStepDeg);
    m["reacquire"] = t.reacquire;
    m["lost_after_frames"] = t.lostAfterFrames;
    m["reacquire_half_range_px"] = t.reacquireHalfRangePx;
    m["reacquire_agreement_deg"] = num("/matcher/reacquire_agreement_deg", t.reacquireAgreementDeg);
    m["landmark_roll"] = t.landmarkRoll;
    m["azimuth_model"] = t.azimuthModel;
    m["visual_gyro"] = t.visualGyro;
    doc["matcher"] = m;

    ojson lms = ojson::array();
    for (size_t i = 0; i < site.landmarks.size(); ++i) {
      lms.push_back(landmark(child("/landmarks", i), site.landmarks[i]));
    }
    doc["landmarks"] = lms;

    ojson models = ojson::array();
    for (size_t i = 0; i < site.models.size(); ++i) {
      const std::string ptr = child("/models", i);
      ojson mr = ojson::object();
      mr["path"] = str(ptr + "/path", site.models[i].path);
      mr["sha256"] = str(ptr + "/sha256", site.models[i].sha256);
      models.push_back(mr);
    }
    doc["models"] = models;
    return doc;
  }

 private:
  ojson landmark(const std::string& ptr, const Landmark& lm) {
    ojson l = ojson::object();
    l["id"] = lm.id;
    l["label"] = str(ptr + "/label", lm.label);
    l["direction_c0"] = vec(ptr + "/direction_c0", lm.directionC0);
    const Vec3& d = lm.directionC0;
    const bool finite = d.allFinite() && d.norm() > 0;
    l["azimuth_deg"] = finite ? directionAzimuthDeg(d) : 0.0;
    l["elevation_deg"] = finite ? directionElevationDeg(d) : 0.0;

    ojson t = ojson::object();
    t["width"] = lm.tmpl.cols;
    t["height"] = lm.tmpl.rows;
    std::vector<uint8_t> png;
    if (lm.tmpl.empty() || lm.tmpl.type() != CV_8UC1) {
      p_.add(ptr + "/template", "must be an 8-bit greyscale image (CV_8UC1), got " +
                                    (lm.tmpl.empty() ? std::string("an empty image")
                                                     : "type " + std::to_string(lm.tmpl.type())));
    } else if (!cv::imencode(".png", lm.tmpl, png, {cv::IMWRITE_PNG_COMPRESSION, 9})) {
      p_.add(ptr + "/template", "cannot be encoded as PNG");
    }
    t["png_base64"] = base64Encode(png);
    t["sha256"] = sha256Hex(png.data(), png.size());
    l["template"] = t;

    ojson c = ojson::object();
    c["roll_deg"] = num(ptr + "/capture/roll_deg", lm.captureRollDeg);
    const Mat3& R = lm.captureR_VW;
    const bool rotation = R.allFinite() &&
                          (R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff() <= 1e-6 &&
                          R.determinant() > 0;
    Quat q = Quat::Identity();
    if (rotation) {
      q = toQuat(R);
    } else {
      p_.add(ptr + "/capture/R_VW", "captureR_VW is not a rotation matrix");
    }
    c["R_VW"] = ojson::array({q.w(), q.x(), q.y(), q.z()});
    c["t_ns"] = lm.captureTNs;
    l["capture"] = c;

    ojson qu = ojson::object();
    qu["texture"] = num(ptr + "/quality/texture", lm.quality.texture);
    qu["uniqueness"] = num(ptr + "/quality/uniqueness", lm.quality.uniqueness);
    qu["reacquisition_uniqueness"] =
        num(ptr + "/quality/reacquisition_uniqueness", lm.quality.reacquisitionUniqueness);
    qu["weak_texture"] = lm.quality.weakTexture;
    qu["weak_uniqueness"] = lm.quality.weakUniqueness;
    l["quality"] = qu;
    l["enabled"] = lm.enabled;
    return l;
  }

  Problems& p_;
};

// The document for a site, checked by reading it back (against siteDir, when given).
std::string serializeChecked(const Site& site, const std::string& siteDir,
                             const std::string& file) {
  Problems problems;
  const ojson doc = Writer(problems).document(site);
  if (!problems.empty()) throw SiteFileError(file, problems.take());
  std::string text = doc.dump(2);
  text += '\n';
  parseOrThrow(text, siteDir, file);
  return text;
}

}  // namespace

std::string SiteProblem::toString() const {
  return pointer.empty() ? message : pointer + ": " + message;
}

namespace {
std::string joinProblems(const std::string& file, const std::vector<SiteProblem>& problems) {
  std::string out;
  for (const SiteProblem& p : problems) {
    if (!out.empty()) out += '\n';
    if (!file.empty()) out += file + ": ";
    out += p.toString();
  }
  return out;
}
}  // namespace

SiteFileError::SiteFileError(std::string file, std::vector<SiteProblem> problems)
    : std::runtime_error(joinProblems(file, problems)),
      file_(std::move(file)),
      problems_(std::move(problems)) {}

Site parseSite(const std::string& jsonText, const std::string& siteDir) {
  return parseOrThrow(jsonText, siteDir, "");
}

Site loadSite(const std::string& path) {
  return parseOrThrow(readFileCapped(path), folderOf(path), path);
}

std::vector<SiteProblem> validateSite(const std::string& path) {
  Site site;
  try {
    site = loadSite(path);
  } catch (const SiteFileError& e) {
    return e.problems();
  }
  // loadSite has checked that every model path stays inside the folder.
  Problems problems;
  const fs::path dir = folderOf(path);
  for (size_t i = 0; i < site.models.size(); ++i) {
    const std::string ptr = child("/models", i);
    const fs::path file = dir / site.models[i].path;
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) {
      problems.add(ptr + "/path", "no such file: " + quote(file.string()));
      continue;
    }
    std::string why;
    const std::optional<std::string> hash = sha256FileHex(file.string(), &why);
    if (!hash) {
      problems.add(ptr + "/path", quote(file.string()) + ": " + why);
    } else if (*hash != site.models[i].sha256) {
      problems.add(ptr + "/sha256", "does not match the file, which hashes to " + *hash);
    }
  }
  return problems.take();
}

std::string serializeSite(const Site& site) { return serializeChecked(site, "", ""); }

void saveSite(const Site& site, const std::string& path) { saveSite(site, path, {}); }

void saveSite(const Site& site, const std::string& path, const AtomicWriteOptions& options) {
  writeFileAtomic(path, serializeChecked(site, folderOf(path), path), options);
}

}  // namespace vantage
