#include "core/io/sensor_input.h"

#include <algorithm>

#include "core/io/serial_sensor_reader.h"
#include "core/io/udp_sensor_receiver.h"
#include "core/util/message_text.h"

namespace vantage {

std::unique_ptr<SensorInput> openSensorInput(const std::string& spec,
                                             const SensorInputOptions& options) {
  const std::string udp = "udp://", serial = "serial:";
  if (spec.compare(0, udp.size(), udp) == 0) {
    const std::string rest = spec.substr(udp.size());
    const size_t colon = rest.rfind(':');
    const std::string portText = colon == std::string::npos ? "" : rest.substr(colon + 1);
    const bool digits =
        !portText.empty() && portText.size() <= 5 &&
        std::all_of(portText.begin(), portText.end(), [](char c) { return c >= '0' && c <= '9'; });
    if (colon == std::string::npos || colon == 0 || !digits) {
      throw LiveSourceError("sensor " + inQuotes(spec) +
                            ": expected udp://ADDR:PORT, e.g. udp://127.0.0.1:5555 (ADDR the "
                            "IPv4 address to receive on: 0.0.0.0 for the network)");
    }
    return std::make_unique<UdpSensorReceiver>(std::stoi(portText), rest.substr(0, colon),
                                               options.layout);
  }
  if (spec.compare(0, serial.size(), serial) == 0 && spec.size() > serial.size()) {
    return std::make_unique<SerialSensorReader>(spec.substr(serial.size()), options.baud,
                                                options.layout);
  }
  throw LiveSourceError("sensor " + inQuotes(spec) +
                        ": expected udp://ADDR:PORT (e.g. udp://127.0.0.1:5555) or "
                        "serial:/dev/ttyX (e.g. serial:/dev/ttyUSB0)");
}

}  // namespace vantage
