// vantage-sensor-send: replays a recording's sensor.csv over UDP as a live sensor stream
// (docs/sensor-stream.md), at real time or --speed times it, so the tool's live source can
// be tried without a sensor. Each sample is stamped with the stream clock (CLOCK_REALTIME)
// at the moment it is due to be sent.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "core/io/live_source.h"
#include "core/io/recording.h"
#include "core/util/message_text.h"

using namespace vantage;

namespace {

using Clock = std::chrono::steady_clock;

// Bad command-line input: reported as one line, exit code 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The longest a replay may take at its speed: a longer one is a wrong t_ns, not a log.
constexpr double kMaxReplaySec = 24 * 3600.0;

// Errors after which a later datagram may get through (a receiver not yet listening, a
// full buffer); any other send error stops the replay.
bool isTransientSendError(int err) {
  return err == ECONNREFUSED || err == ENOBUFS || err == EAGAIN || err == EWOULDBLOCK ||
         err == EINTR;
}

std::string durationText(double sec) {
  char text[64];
  if (sec < 3 * 86400.0)
    std::snprintf(text, sizeof text, "%.1f h", sec / 3600);
  else if (sec < 3 * 365.25 * 86400)
    std::snprintf(text, sizeof text, "%.1f days", sec / 86400);
  else
    std::snprintf(text, sizeof text, "%.3g years", sec / (365.25 * 86400));
  return text;
}

// Refuses samples whose times would have the replay sleep for longer than kMaxReplaySec,
// naming the rows (sensor.csv row i + 2: the header is line 1) and the largest gap.
void checkReplayLength(const std::string& dir, const std::vector<SensorSample>& samples,
                       double speed) {
  // In double: the difference of two int64 stamps can overflow.
  auto secondsBetween = [&](size_t a, size_t b) {
    return (static_cast<double>(samples[b].tNs) - static_cast<double>(samples[a].tNs)) * 1e-9;
  };
  const double spanSec = secondsBetween(0, samples.size() - 1);
  if (spanSec / speed <= kMaxReplaySec) return;
  size_t gapAfter = 0;
  for (size_t i = 1; i + 1 < samples.size(); ++i) {
    if (secondsBetween(i, i + 1) > secondsBetween(gapAfter, gapAfter + 1)) gapAfter = i;
  }
  const double gapSec = secondsBetween(gapAfter, gapAfter + 1);
  char numbers[256];
  std::snprintf(numbers, sizeof numbers,
                "would take %s (at most %s): its samples run from t_ns %lld (line 2) to %lld "
                "(line %zu), and the largest gap, %.6g s, is between lines %zu and %zu",
                durationText(spanSec / speed).c_str(), durationText(kMaxReplaySec).c_str(),
                static_cast<long long>(samples.front().tNs),
                static_cast<long long>(samples.back().tNs), samples.size() + 1, gapSec,
                gapAfter + 2, gapAfter + 3);
  char speedText[32];
  std::snprintf(speedText, sizeof speedText, "%g", speed);
  throw UsageError(dir + "/sensor.csv: replaying it at --speed " + speedText + " " + numbers +
                   " (a wrong t_ns?)");
}

int run(int argc, char** argv) {
  CLI::App app{"Replays a recording's sensor samples over UDP as a live sensor stream"};
  std::string recordingDir;
  std::string host = "127.0.0.1";
  int port = 5555;
  double speed = 1.0;
  int linesPerDatagram = 1;
  bool loop = false;
  bool quiet = false;
  app.add_option("recording", recordingDir, "Recording folder (docs/recording-format.md)")
      ->required();
  app.add_option("--host", host, "IPv4 address to send to")->capture_default_str();
  app.add_option("--port", port, "UDP port to send to")
      ->check(CLI::Range(1, 65535))
      ->capture_default_str();
  app.add_option("--speed", speed, "Replay speed (2: twice real time)")->capture_default_str();
  app.add_option("--lines-per-datagram", linesPerDatagram, "Samples sent together")
      ->check(CLI::Range(1, 500))
      ->capture_default_str();
  app.add_flag("--loop", loop, "Start again after the last sample, until interrupted");
  app.add_flag("--quiet", quiet, "No summary on stderr");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    throw UsageError(e.what());
  }
  if (!(speed > 0) || !std::isfinite(speed)) throw UsageError("--speed must be above 0");

  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<uint16_t>(port));
  if (::inet_pton(AF_INET, host.c_str(), &to.sin_addr) != 1) {
    throw UsageError("--host " + host + ": not an IPv4 address");
  }

  const Recording recording = Recording::open(recordingDir, {});
  for (const std::string& w : recording.warnings())
    std::fprintf(stderr, "vantage-sensor-send: warning: %s: %s\n",
                 terminalSafe(recordingDir).c_str(), terminalSafe(w).c_str());
  const std::vector<SensorSample>& samples = recording.sensor();
  if (samples.empty()) throw UsageError(recordingDir + ": the recording has no sensor samples");
  checkReplayLength(recordingDir, samples, speed);

  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error(std::string("cannot create a socket: ") + strerror(errno));

  // Sample i is due at start + (t_i - t_0) / speed on both clocks: the steady clock paces
  // the sending, the stream clock stamps it. A loop continues one sample period on.
  const int64_t t0 = samples.front().tNs;
  const int64_t periodNs =
      samples.size() > 1 ? (samples.back().tNs - t0) / static_cast<int64_t>(samples.size() - 1)
                         : 4000000;
  const int64_t spanNs = samples.back().tNs - t0 + periodNs;
  const Clock::time_point startSteady = Clock::now();
  const int64_t startStreamNs = sensorStreamClockNs();
  int64_t sent = 0, datagrams = 0, failed = 0;
  int lastError = 0;
  std::string datagram;
  int pending = 0;
  for (int64_t pass = 0; pass == 0 || loop; ++pass) {
    for (size_t i = 0; i < samples.size(); ++i) {
      const double offsetNs = (static_cast<double>(samples[i].tNs - t0) +
                               static_cast<double>(pass) * static_cast<double>(spanNs)) /
                              speed;
      std::this_thread::sleep_until(startSteady +
                                    std::chrono::nanoseconds(static_cast<int64_t>(offsetNs)));
      SensorSample s = samples[i];
      s.tNs = startStreamNs + static_cast<int64_t>(offsetNs);
      datagram += formatSensorLine(s);
      datagram += '\n';
      ++sent;
      if (++pending < linesPerDatagram && i + 1 < samples.size()) continue;
      if (::sendto(fd, datagram.data(), datagram.size(), 0, reinterpret_cast<sockaddr*>(&to),
                   sizeof to) < 0) {
        const int err = errno;
        ++failed;
        lastError = err;
        // Nothing would ever get through (a broadcast address, no route): stop now
        // rather than replay the whole recording into the void.
        if (!isTransientSendError(err)) {
          ::close(fd);
          throw std::runtime_error("cannot send to --host " + host + " --port " +
                                   std::to_string(port) + ": " + std::strerror(err) +
                                   (err == EACCES ? " (a broadcast address? this tool does "
                                                    "not send broadcasts)"
                                                  : "") +
                                   "; nothing was sent");
        }
      }
      ++datagrams;
      datagram.clear();
      pending = 0;
    }
  }
  ::close(fd);
  if (!quiet) {
    const double seconds = std::chrono::duration<double>(Clock::now() - startSteady).count();
    std::fprintf(stderr,
                 "vantage-sensor-send: sent %lld samples in %lld datagrams to %s:%d in %.2f s "
                 "(%lld datagrams could not be sent)\n",
                 static_cast<long long>(sent), static_cast<long long>(datagrams), host.c_str(),
                 port, seconds, static_cast<long long>(failed));
  }
  if (failed > 0) {
    std::fprintf(stderr,
                 "vantage-sensor-send: error: %lld of %lld datagrams to %s:%d could not be sent "
                 "(the last: %s)\n",
                 static_cast<long long>(failed), static_cast<long long>(datagrams), host.c_str(),
                 port, std::strerror(lastError));
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "vantage-sensor-send: error: %s\n", terminalSafe(e.what()).c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vantage-sensor-send: error: %s\n", terminalSafe(e.what()).c_str());
    return 1;
  }
}
