#include "core/field/field_faults.h"

#include <sstream>

namespace vantage {
namespace {

struct FaultName {
  uint32_t bit;
  const char* name;
};
constexpr FaultName kNames[] = {
    {kFaultSensorSilent, "sensor_silent"}, {kFaultSensorRejected, "sensor_rejected"},
    {kFaultCameraSilent, "camera_silent"}, {kFaultCameraLost, "camera_lost"},
    {kFaultCameraEnded, "camera_ended"},   {kFaultFrameRefused, "frame_refused"},
};

}  // namespace

std::string faultsText(uint32_t faults) {
  std::string text;
  for (const FaultName& f : kNames) {
    if (!(faults & f.bit)) continue;
    if (!text.empty()) text += ',';
    text += f.name;
  }
  return text.empty() ? "ok" : text;
}

bool parseFaultsText(const std::string& text, uint32_t& faults) {
  faults = 0;
  if (text == "ok") return true;
  std::stringstream in(text);
  std::string name;
  while (std::getline(in, name, ',')) {
    bool known = false;
    for (const FaultName& f : kNames) {
      if (name == f.name) {
        faults |= f.bit;
        known = true;
      }
    }
    if (!known) return false;
  }
  return faults != 0;
}

}  // namespace vantage
