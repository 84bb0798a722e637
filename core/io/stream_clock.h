// The clock of live input (docs/sensor-stream.md, "Clock contract"): CLOCK_REALTIME in
// nanoseconds. Live frames are stamped with it, senders stamp sensor samples with it, and
// the field runtime's poses carry it.
#pragma once

#include <cstdint>

namespace vantage {

int64_t sensorStreamClockNs();

}  // namespace vantage
