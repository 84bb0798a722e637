#include "core/field/pose_line.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <type_traits>
#include <vector>

#include "core/field/field_faults.h"
#include "core/util/message_text.h"
#include "core/util/text.h"

namespace vantage {
namespace {

bool fail(std::string* why, std::string message) {
  if (why) *why = std::move(message);
  return false;
}

template <typename T>
bool parseField(const char* name, std::string_view field, T& out, std::string* why) {
  const auto r = std::from_chars(field.data(), field.data() + field.size(), out);
  if (r.ec != std::errc() || r.ptr != field.data() + field.size())
    return fail(why, std::string(name) + ": not a number (" + inQuotes(field) + ")");
  if constexpr (std::is_floating_point_v<T>) {
    if (!std::isfinite(out)) return fail(why, std::string(name) + ": not finite");
  }
  return true;
}

}  // namespace

std::string formatPoseLine(const PoseLine& pose) {
  Quat q = pose.R_VW.normalized();
  if (q.w() < 0) q.coeffs() *= -1.0;
  char text[256];
  std::snprintf(text, sizeof text, "%lld %.10f %.10f %.10f %.10f %lld %d %.3f %.4f %s",
                static_cast<long long>(pose.tNs), q.w(), q.x(), q.y(), q.z(),
                static_cast<long long>(pose.sensorTNs), pose.landmarksUsed,
                pose.sinceUpdateSec ? *pose.sinceUpdateSec : -1.0, pose.correctionDeg,
                faultsText(pose.faults).c_str());
  return text;
}

std::optional<PoseLine> parsePoseLine(std::string_view line, std::string* why) {
  std::vector<std::string_view> fields;
  const std::string_view text = trim(line);
  size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && (text[i] == ' ' || text[i] == '\t')) ++i;
    const size_t start = i;
    while (i < text.size() && text[i] != ' ' && text[i] != '\t') ++i;
    if (i > start) fields.push_back(text.substr(start, i - start));
  }
  if (fields.size() != 10) {
    fail(why, "expected 10 fields, got " + std::to_string(fields.size()));
    return std::nullopt;
  }
  PoseLine p;
  double q[4];
  long long t = 0, sensorT = 0;
  double since = 0;
  if (!parseField("t_ns", fields[0], t, why) || !parseField("qw", fields[1], q[0], why) ||
      !parseField("qx", fields[2], q[1], why) || !parseField("qy", fields[3], q[2], why) ||
      !parseField("qz", fields[4], q[3], why) ||
      !parseField("sensor_t_ns", fields[5], sensorT, why) ||
      !parseField("landmarks_used", fields[6], p.landmarksUsed, why) ||
      !parseField("since_update_s", fields[7], since, why) ||
      !parseField("correction_deg", fields[8], p.correctionDeg, why))
    return std::nullopt;
  if (!parseFaultsText(std::string(fields[9]), p.faults)) {
    fail(why, "faults: unknown " + inQuotes(fields[9]));
    return std::nullopt;
  }
  p.tNs = t;
  p.sensorTNs = sensorT;
  p.R_VW = Quat(q[0], q[1], q[2], q[3]).normalized();
  if (since >= 0) p.sinceUpdateSec = since;
  if (why) why->clear();
  return p;
}

}  // namespace vantage
