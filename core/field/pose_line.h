// The pose stream vantage-run sends (docs/field-runtime.md, "Pose lines"): one line per
// pose, like the sensor stream's, with the runtime's status in its last fields:
//   t_ns qw qx qy qz sensor_t_ns landmarks_used since_update_s correction_deg faults
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "core/math/rotation.h"

namespace vantage {

struct PoseLine {
  int64_t tNs = 0;                       // the time the pose is for (the stream clock at sending)
  Quat R_VW = Quat::Identity();          // corrected world-to-camera rotation, w first, w >= 0
  int64_t sensorTNs = 0;                 // the newest sensor sample it was predicted from
  int landmarksUsed = 0;                 // in the newest frame matched
  std::optional<double> sinceUpdateSec;  // since the newest correction update; none yet: -1
  double correctionDeg = 0.0;            // the size of the drift correction applied
  uint32_t faults = 0;                   // FieldFault bits, written as faultsText()
};

inline constexpr const char* kPoseLineHeader =
    "# t_ns qw qx qy qz sensor_t_ns landmarks_used since_update_s correction_deg faults";

// The line without '\n'.
std::string formatPoseLine(const PoseLine& pose);
// A line formatPoseLine wrote; nullopt with the reason in `why` otherwise.
std::optional<PoseLine> parsePoseLine(std::string_view line, std::string* why = nullptr);

}  // namespace vantage
