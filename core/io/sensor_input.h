// A live orientation-sensor input, whatever carries its lines (UDP datagrams, a serial
// port): the samples received, what was dropped and why, and a wait that lets a loop sleep
// until data comes. openSensorInput makes one from "udp://ADDR:PORT" or "serial:/dev/ttyX".
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/io/sensor_line.h"
#include "core/sensor/source.h"

namespace vantage {

// What a sensor input has taken in so far.
struct SensorInputCounts {
  int64_t received = 0;     // samples taken
  int64_t malformed = 0;    // lines that are not a sample (parseSensorLine refused them)
  int64_t outOfOrder = 0;   // samples not after the newest taken (late or repeated)
  int64_t ahead = 0;        // samples stamped more than kSensorMaxAheadNs in the future
  std::string lastProblem;  // the newest reason a line was dropped, "" when none
  int64_t dropped() const { return malformed + outOfOrder + ahead; }
};

class SensorInput {
 public:
  virtual ~SensorInput() = default;
  // For messages: "udp://127.0.0.1:5555", "serial:/dev/ttyUSB0 at 115200 baud".
  virtual std::string name() const = 0;
  // Blocks up to timeoutMs until data may be ready; true when it may.
  virtual bool wait(int timeoutMs) = 0;
  // Never blocks: the well-formed samples received since the last call, in time order.
  virtual std::vector<SensorSample> poll() = 0;
  virtual SensorInputCounts counts() const = 0;
  // Not empty when the input broke and will give nothing more (a serial adapter unplugged):
  // the caller opens it again.
  virtual std::string failure() const { return {}; }
};

struct SensorInputOptions {
  SensorLineLayout layout;
  int baud = 115200;  // serial only
};

// "udp://ADDR:PORT" (ADDR an IPv4 address to bind: 127.0.0.1 for this host only, 0.0.0.0
// for the network) or "serial:/dev/ttyX". Throws LiveSourceError naming the input.
std::unique_ptr<SensorInput> openSensorInput(const std::string& spec,
                                             const SensorInputOptions& options = {});

}  // namespace vantage
