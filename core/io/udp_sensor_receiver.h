// The sensor stream over UDP (docs/sensor-stream.md): one or more lines per datagram, on a
// port bound to loopback unless another address is given.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/io/live_source_error.h"
#include "core/io/sensor_input.h"
#include "core/io/sensor_intake.h"

namespace vantage {

class UdpSensorReceiver : public SensorInput {
 public:
  // port 0 picks a free port (see port()). Throws LiveSourceError when binding fails.
  explicit UdpSensorReceiver(int port, const std::string& bindAddress = "127.0.0.1",
                             const SensorLineLayout& layout = {});
  ~UdpSensorReceiver() override;
  UdpSensorReceiver(const UdpSensorReceiver&) = delete;
  UdpSensorReceiver& operator=(const UdpSensorReceiver&) = delete;

  std::string name() const override;  // "udp://127.0.0.1:5555"
  bool wait(int timeoutMs) override;
  // Never blocks: the well-formed samples received since the last call, in time order
  // (samples not after the newest one already returned, and samples stamped more than
  // kSensorMaxAheadNs after sensorStreamClockNs() on arrival, are dropped and counted).
  std::vector<SensorSample> poll() override;
  SensorInputCounts counts() const override;

  int port() const;
  int64_t received() const;         // samples taken
  int64_t malformed() const;        // lines that are not a sample (parseSensorLine refused them)
  int64_t outOfOrder() const;       // samples not after the newest taken (late or repeated)
  int64_t ahead() const;            // samples stamped more than kSensorMaxAheadNs in the future
  std::string lastProblem() const;  // the newest reason a line was dropped, "" when none

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vantage
