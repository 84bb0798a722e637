// One line of an orientation sensor's text stream (docs/sensor-stream.md): a time in
// nanoseconds and R_ST, the sensor body S in its reference frame T (paper eq. 4), in one of
// the declared layouts common IMUs write. The UDP receiver and the serial reader read lines
// through here; vantage-sensor-send writes the default layout.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "core/sensor/source.h"

namespace vantage {

// How a line's fields after t_ns give R_ST.
struct SensorLineLayout {
  enum class Kind {
    kQuatWxyz,  // "t_ns qw qx qy qz": Hamilton, w first (the stream's default)
    kQuatXyzw,  // "t_ns qx qy qz qw": the same quaternion, w last (ROS, Unity, many IMUs)
    kEulerDeg,  // "t_ns a1 a2 a3": degrees about the three axes of `eulerAxes`, in field order
  };
  Kind kind = Kind::kQuatWxyz;
  // kEulerDeg: three distinct axes of x, y, z; R_ST = R_a1(f1) R_a2(f2) R_a3(f3) with the
  // passive elementary rotations of docs/conventions.md, in Vantage's axes (y up). "zxy" is
  // (roll, pitch, azimuth) as sensor.csv writes them.
  std::string eulerAxes = "zxy";

  // "quat-wxyz", "quat-xyzw", "euler-deg:zxy": what --sensor-layout takes.
  std::string name() const;
  // The fields of a line, as messages name them: "t_ns qw qx qy qz", "t_ns z_deg x_deg y_deg".
  std::string fieldsText() const;
};

// Reads a layout's name (see SensorLineLayout::name); nullopt with the reason in `why`.
std::optional<SensorLineLayout> parseSensorLineLayout(std::string_view name,
                                                      std::string* why = nullptr);

// How far a sent quaternion's norm may be from 1 (it is normalised; larger errors refused).
inline constexpr double kSensorQuatNormTolerance = 1e-3;
// The largest Euler angle a line may give, in degrees either way.
inline constexpr double kSensorMaxEulerDeg = 360.0;

// Blank lines and lines whose first non-blank character is '#': skipped by the receivers,
// neither samples nor malformed.
bool isSensorLineIgnored(std::string_view line);

// One line in `layout`; nullopt for a malformed line, with the reason in `why`.
std::optional<SensorSample> parseSensorLine(std::string_view line, const SensorLineLayout& layout,
                                            std::string* why = nullptr);
// One line of the default layout: "<t_ns> <qw> <qx> <qy> <qz>".
std::optional<SensorSample> parseSensorLine(std::string_view line, std::string* why = nullptr);

// The line for a sample in the default layout, without '\n': t_ns and the quaternion with
// 17 significant digits.
std::string formatSensorLine(const SensorSample& sample);

}  // namespace vantage
