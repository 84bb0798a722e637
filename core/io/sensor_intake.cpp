#include "core/io/sensor_intake.h"

#include <cstdio>

namespace vantage {
namespace {

std::string secondsText(int64_t ns) {
  char text[64];
  std::snprintf(text, sizeof text, "%.1f s", static_cast<double>(ns) * 1e-9);
  return text;
}

}  // namespace

std::optional<SensorSample> SensorIntake::take(std::string_view line, std::string_view from,
                                               size_t lineNo, int64_t nowNs) {
  if (isSensorLineIgnored(line)) return std::nullopt;
  // Built only for a drop, so that a sample taken costs no allocation for it.
  auto where = [&] {
    return "from " + std::string(from) + ", line " + std::to_string(lineNo) + ": ";
  };
  std::string why;
  const std::optional<SensorSample> sample = parseSensorLine(line, layout_, &why);
  if (!sample) {
    drop(malformed_, where() + why);
    return std::nullopt;
  }
  if (sample->tNs > nowNs && sample->tNs - nowNs > kSensorMaxAheadNs) {
    // Taken as the newest, it would make every sample of the next (tNs - now) "out of
    // order": a sender's clock far ahead, or a forged stamp.
    drop(ahead_, where() + "t_ns " + std::to_string(sample->tNs) + " is " +
                     secondsText(sample->tNs - nowNs) + " ahead of the local clock (at most " +
                     secondsText(kSensorMaxAheadNs) +
                     "; is the sender's clock synchronised?), dropped");
    return std::nullopt;
  }
  if (haveNewest_ && sample->tNs <= newestTNs_) {
    drop(outOfOrder_, where() + "t_ns " + std::to_string(sample->tNs) +
                          " is not after the newest sample's " + std::to_string(newestTNs_) +
                          " (out of order, dropped)");
    return std::nullopt;
  }
  haveNewest_ = true;
  newestTNs_ = sample->tNs;
  ++received_;
  return sample;
}

void SensorIntake::refuse(std::string_view from, size_t lineNo, const std::string& why) {
  drop(malformed_, "from " + std::string(from) + ", line " + std::to_string(lineNo) + ": " + why);
}

void SensorIntake::noteProblem(std::string problem) {
  std::lock_guard<std::mutex> lock(problemMutex_);
  lastProblem_ = std::move(problem);
}

void SensorIntake::drop(std::atomic<int64_t>& counter, std::string problem) {
  ++counter;
  noteProblem(std::move(problem));
}

SensorInputCounts SensorIntake::counts() const {
  SensorInputCounts c;
  c.received = received_;
  c.malformed = malformed_;
  c.outOfOrder = outOfOrder_;
  c.ahead = ahead_;
  std::lock_guard<std::mutex> lock(problemMutex_);
  c.lastProblem = lastProblem_;
  return c;
}

}  // namespace vantage
