// What can be wrong with the field runtime's inputs, as bits: the pose line's last field
// (docs/field-runtime.md) and the C interface's status flags use the same values.
#pragma once

#include <cstdint>
#include <string>

namespace vantage {

enum FieldFault : uint32_t {
  kFaultSensorSilent = 1u << 0,    // no sensor sample for longer than the sensor timeout
  kFaultSensorRejected = 1u << 1,  // a sensor line or sample was refused in the last second
  kFaultCameraSilent = 1u << 2,    // no frame for longer than the camera timeout
  kFaultCameraLost = 1u << 3,      // the camera failed; it is being opened again
  kFaultCameraEnded = 1u << 4,     // the camera's video file or stream has ended
  kFaultFrameRefused = 1u << 5,    // a frame was refused (wrong size or type) in the last second
};

// "ok" for none, else the names joined by ',': "sensor_silent,camera_silent".
std::string faultsText(uint32_t faults);
// The bits of a faultsText() string; false for a name it does not know.
bool parseFaultsText(const std::string& text, uint32_t& faults);

}  // namespace vantage
