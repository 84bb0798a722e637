// The sensor stream over a serial port (an IMU on /dev/ttyUSB0, /dev/ttyACM0...): the same
// lines as over UDP (docs/sensor-stream.md), one sample a line, read raw at a baud rate.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/io/live_source_error.h"
#include "core/io/sensor_input.h"

namespace vantage {

// The longest line taken; a longer one is malformed (a wrong baud rate gives garbage
// without line ends).
inline constexpr size_t kSerialMaxLineBytes = 4096;

class SerialSensorReader : public SensorInput {
 public:
  // Opens a terminal device raw (8N1, no flow control, no echo) at `baud`. Throws
  // LiveSourceError for a path that is not a terminal, an unsupported baud rate, or a
  // device that cannot be opened.
  SerialSensorReader(const std::string& path, int baud, const SensorLineLayout& layout = {});
  ~SerialSensorReader() override;
  SerialSensorReader(const SerialSensorReader&) = delete;
  SerialSensorReader& operator=(const SerialSensorReader&) = delete;

  std::string name() const override;  // "serial:/dev/ttyUSB0 at 115200 baud"
  bool wait(int timeoutMs) override;
  std::vector<SensorSample> poll() override;
  SensorInputCounts counts() const override;
  std::string failure() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vantage
