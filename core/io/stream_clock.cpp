#include "core/io/stream_clock.h"

#include <ctime>

namespace vantage {

int64_t sensorStreamClockNs() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

}  // namespace vantage
