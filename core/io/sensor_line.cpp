#include "core/io/sensor_line.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "core/math/rotation.h"
#include "core/util/message_text.h"
#include "core/util/text.h"

namespace vantage {
namespace {

bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

bool fail(std::string* why, std::string message) {
  if (why) *why = std::move(message);
  return false;
}

bool parseTime(std::string_view field, int64_t& out, std::string* why) {
  const bool digits = !field.empty() && std::all_of(field.begin(), field.end(),
                                                    [](char c) { return c >= '0' && c <= '9'; });
  if (!digits) {
    return fail(why,
                "t_ns: expected a non-negative integer of nanoseconds, got " + inQuotes(field));
  }
  const auto r = std::from_chars(field.data(), field.data() + field.size(), out);
  if (r.ec == std::errc::result_out_of_range) {
    return fail(why, "t_ns: " + inQuotes(field) + " is out of range");
  }
  return r.ec == std::errc() && r.ptr == field.data() + field.size();
}

bool parseNumber(const std::string& name, std::string_view field, double& out, std::string* why) {
  const auto r = std::from_chars(field.data(), field.data() + field.size(), out);
  const bool whole = r.ptr == field.data() + field.size();
  if (!whole || (r.ec != std::errc() && r.ec != std::errc::result_out_of_range)) {
    return fail(why, name + ": not a number (" + inQuotes(field) + ")");
  }
  if (r.ec == std::errc::result_out_of_range || !std::isfinite(out)) {
    return fail(why, name + ": not finite (" + inQuotes(field) + ")");
  }
  return true;
}

bool isTaitBryan(std::string_view axes) {
  return axes.size() == 3 &&
         std::all_of(axes.begin(), axes.end(),
                     [](char c) { return c == 'x' || c == 'y' || c == 'z'; }) &&
         axes[0] != axes[1] && axes[1] != axes[2] && axes[0] != axes[2];
}

Mat3 elementary(char axis, double deg) {
  switch (axis) {
    case 'x':
      return Rx(deg);
    case 'y':
      return Ry(deg);
    default:
      return Rz(deg);
  }
}

// The names of the three orientation fields, in line order.
void fieldNames(const SensorLineLayout& layout, std::string (&names)[4]) {
  switch (layout.kind) {
    case SensorLineLayout::Kind::kQuatWxyz:
      names[0] = "qw", names[1] = "qx", names[2] = "qy", names[3] = "qz";
      return;
    case SensorLineLayout::Kind::kQuatXyzw:
      names[0] = "qx", names[1] = "qy", names[2] = "qz", names[3] = "qw";
      return;
    case SensorLineLayout::Kind::kEulerDeg:
      for (int k = 0; k < 3; ++k) names[k] = std::string(1, layout.eulerAxes[k]) + "_deg";
      return;
  }
}

int orientationFields(const SensorLineLayout& layout) {
  return layout.kind == SensorLineLayout::Kind::kEulerDeg ? 3 : 4;
}

}  // namespace

std::string SensorLineLayout::name() const {
  switch (kind) {
    case Kind::kQuatWxyz:
      return "quat-wxyz";
    case Kind::kQuatXyzw:
      return "quat-xyzw";
    case Kind::kEulerDeg:
      return "euler-deg:" + eulerAxes;
  }
  return "?";
}

std::string SensorLineLayout::fieldsText() const {
  std::string names[4];
  fieldNames(*this, names);
  std::string text = "t_ns";
  for (int k = 0; k < orientationFields(*this); ++k) text += " " + names[k];
  return text;
}

std::optional<SensorLineLayout> parseSensorLineLayout(std::string_view name, std::string* why) {
  SensorLineLayout layout;
  if (name == "quat-wxyz") return layout;
  if (name == "quat-xyzw") {
    layout.kind = SensorLineLayout::Kind::kQuatXyzw;
    return layout;
  }
  const std::string_view euler = "euler-deg:";
  if (name.substr(0, euler.size()) == euler) {
    const std::string_view axes = name.substr(euler.size());
    if (!isTaitBryan(axes)) {
      fail(why, "sensor layout " + inQuotes(name) +
                    ": the Euler axes must be x, y and z, each once, in the order of the "
                    "fields (e.g. euler-deg:zxy for roll, pitch, azimuth)");
      return std::nullopt;
    }
    layout.kind = SensorLineLayout::Kind::kEulerDeg;
    layout.eulerAxes = std::string(axes);
    return layout;
  }
  fail(why, "sensor layout " + inQuotes(name) +
                ": expected quat-wxyz, quat-xyzw or euler-deg:AXES (e.g. euler-deg:zxy)");
  return std::nullopt;
}

bool isSensorLineIgnored(std::string_view line) {
  const std::string_view t = trim(line);
  return t.empty() || t.front() == '#';
}

std::optional<SensorSample> parseSensorLine(std::string_view line, const SensorLineLayout& layout,
                                            std::string* why) {
  const std::string_view text = trim(line);
  if (text.empty() || text.front() == '#') {
    fail(why, text.empty() ? "a blank line, not a sample" : "a comment, not a sample");
    return std::nullopt;
  }
  const size_t expected = 1 + static_cast<size_t>(orientationFields(layout));
  std::string_view fields[5];
  size_t count = 0;
  size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && isBlank(text[i])) ++i;
    if (i >= text.size()) break;
    const size_t start = i;
    while (i < text.size() && !isBlank(text[i])) ++i;
    if (count < expected) fields[count] = text.substr(start, i - start);
    ++count;
  }
  if (count != expected) {
    fail(why, "expected " + std::to_string(expected) + " fields \"" + layout.fieldsText() +
                  "\", got " + std::to_string(count));
    return std::nullopt;
  }
  SensorSample sample;
  if (!parseTime(fields[0], sample.tNs, why)) return std::nullopt;
  std::string names[4];
  fieldNames(layout, names);
  double v[4] = {0, 0, 0, 0};
  for (size_t k = 0; k + 1 < expected; ++k) {
    if (!parseNumber(names[k], fields[k + 1], v[k], why)) return std::nullopt;
  }
  if (layout.kind == SensorLineLayout::Kind::kEulerDeg) {
    for (int k = 0; k < 3; ++k) {
      if (std::fabs(v[k]) > kSensorMaxEulerDeg) {
        fail(why, names[k] + ": " + numberText(v[k]) + " deg is outside +-" +
                      numberText(kSensorMaxEulerDeg));
        return std::nullopt;
      }
    }
    const std::string& a = layout.eulerAxes;
    sample.R_ST = toQuat(elementary(a[0], v[0]) * elementary(a[1], v[1]) * elementary(a[2], v[2]));
  } else {
    // v in line order; the quaternion is (w, x, y, z) either way.
    const bool wFirst = layout.kind == SensorLineLayout::Kind::kQuatWxyz;
    const double w = wFirst ? v[0] : v[3];
    const double x = wFirst ? v[1] : v[0];
    const double y = wFirst ? v[2] : v[1];
    const double z = wFirst ? v[3] : v[2];
    const double norm = std::sqrt(w * w + x * x + y * y + z * z);
    if (!(std::fabs(norm - 1.0) <= kSensorQuatNormTolerance)) {
      fail(why, "quaternion norm " + numberText(norm) + " is not within " +
                    numberText(kSensorQuatNormTolerance) + " of 1");
      return std::nullopt;
    }
    sample.R_ST = Quat(w / norm, x / norm, y / norm, z / norm);
  }
  if (why) why->clear();
  return sample;
}

std::optional<SensorSample> parseSensorLine(std::string_view line, std::string* why) {
  return parseSensorLine(line, SensorLineLayout{}, why);
}

std::string formatSensorLine(const SensorSample& sample) {
  char text[160];
  const Quat& q = sample.R_ST;
  std::snprintf(text, sizeof text, "%lld %.17g %.17g %.17g %.17g",
                static_cast<long long>(sample.tNs), q.w(), q.x(), q.y(), q.z());
  return text;
}

}  // namespace vantage
