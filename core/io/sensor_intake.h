// The checks every sensor input applies to its lines (docs/sensor-stream.md): each line
// parsed in the input's layout; malformed lines, samples not after the newest one taken and
// samples stamped too far ahead of the local clock dropped, counted, and the newest reason
// kept. The UDP receiver and the serial reader share it.
#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>

#include "core/io/sensor_input.h"
#include "core/io/sensor_line.h"

namespace vantage {

// How far ahead of the local stream clock a sample may be stamped (a sender's clock offset
// on a synchronised network is far below this); a sample further ahead is dropped, never
// taken as the newest, so that one bad stamp cannot make every later sample out of order.
inline constexpr int64_t kSensorMaxAheadNs = 1'000'000'000;

class SensorIntake {
 public:
  explicit SensorIntake(SensorLineLayout layout = {}) : layout_(std::move(layout)) {}

  // One line as it arrived at nowNs (the stream clock); a sample when it is taken. A drop's
  // reason names where the line came from: "from 127.0.0.1:40211, line 2: ...".
  std::optional<SensorSample> take(std::string_view line, std::string_view from, size_t lineNo,
                                   int64_t nowNs);
  // A line the transport could not deliver whole (longer than it takes): malformed.
  void refuse(std::string_view from, size_t lineNo, const std::string& why);
  // A problem of the transport itself (a failed receive), kept as the newest reason.
  void noteProblem(std::string problem);

  const SensorLineLayout& layout() const { return layout_; }
  SensorInputCounts counts() const;  // safe from any thread

 private:
  void drop(std::atomic<int64_t>& counter, std::string problem);

  SensorLineLayout layout_;
  std::atomic<int64_t> received_{0}, malformed_{0}, outOfOrder_{0}, ahead_{0};
  mutable std::mutex problemMutex_;
  std::string lastProblem_;
  bool haveNewest_ = false;  // the taking thread's alone
  int64_t newestTNs_ = 0;
};

}  // namespace vantage
