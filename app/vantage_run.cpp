// vantage-run: the field runtime (docs/field-runtime.md). Opens a site, a live camera and a
// sensor stream, runs the drift compensation live and sends the corrected orientation at
// the sensor's rate, each pose predicted to the moment it goes out, over UDP and/or to
// standard output. Faults are reported as they come and go and flagged in every pose; the
// poses go on from the sensor alone. SIGINT or SIGTERM ends it, the recording complete.
// The work is core/field/field_session.h; this file reads flags and prints.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <string>
#include <vector>

#include "core/field/field_session.h"
#include "core/field/pose_line.h"
#include "core/util/message_text.h"

using namespace vantage;

namespace {

std::atomic<bool> gStop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "set from a signal handler");

extern "C" void onSignal(int) { gStop = true; }

// Bad command-line input: reported as one line, exit code 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The live status line on stderr: redrawn in place on a terminal, else (with --status) a
// line a second. Messages go above it.
class StatusLine {
 public:
  StatusLine(bool show, bool terminal) : show_(show), terminal_(terminal) {}

  void message(const std::string& text) {
    if (drawn_) std::fputs("\r\033[K", stderr);
    drawn_ = false;
    // Messages carry text from the network and from files: never raw to a terminal.
    std::fprintf(stderr, "vantage-run: %s\n", terminalSafe(text).c_str());
  }

  void update(const FieldSessionStatus& s) {
    if (!show_) return;
    if (!terminal_) {
      if (++ticks_ % 4 != 0) return;  // status() comes about four times a second
    }
    const FieldStatus& r = s.runtime;
    char since[32] = "no update yet";
    if (r.sinceUpdateSec)
      std::snprintf(since, sizeof since, "update %.2f s ago", *r.sinceUpdateSec);
    char line[512];
    std::snprintf(line, sizeof line,
                  "sensor %.0f Hz (%lld refused) | camera %.1f fps (%lld dropped, %lld refused) "
                  "| landmarks %d of %d | %s | correction %.3f deg | %s",
                  s.sensorRateHz, static_cast<long long>(s.sensor.dropped() + r.samplesRefused),
                  s.cameraFps, static_cast<long long>(r.framesDropped),
                  static_cast<long long>(r.framesRefused), r.landmarksUsed, r.landmarksEnabled,
                  since, r.correctionDeg, faultsText(s.faults).c_str());
    if (terminal_) {
      std::fprintf(stderr, "\r\033[K%s", line);
      drawn_ = true;
    } else {
      std::fprintf(stderr, "vantage-run: status: %s\n", line);
    }
    std::fflush(stderr);
  }

  void end() {
    if (drawn_) std::fputc('\n', stderr);
    drawn_ = false;
  }

 private:
  bool show_, terminal_;
  bool drawn_ = false;
  int ticks_ = 0;
};

int run(int argc, char** argv) {
  CLI::App app{
      "vantage-run: the field runtime. Runs the drift compensation of a site live on a camera "
      "and an orientation sensor, and sends the corrected orientation at the sensor's rate "
      "(docs/field-runtime.md)."};
  FieldSessionOptions o;
  std::string layoutName = "quat-wxyz", modeName, scoreName, recordFrames = "png";
  bool status = false, quiet = false, bench = false;
  int baud = 115200;
  double sensorTimeoutMs = 200, cameraTimeoutMs = 1000;
  app.add_option("--site", o.sitePath, "Site file (calibrated, with landmarks)")->required();
  app.add_option("--camera", o.camera.camera,
                 "Camera: a device index (0), a device /dev/videoN or a video file")
      ->required();
  app.add_flag("--allow-camera-pipeline", o.camera.allowPipeline,
               "Let --camera be a GStreamer pipeline or a URL (it can run any element)");
  app.add_option("--camera-latency-ms", o.camera.latencyMs,
                 "Subtracted from a device's frame times (its exposure-to-delivery delay)")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  app.add_option("--sensor", o.sensor, "Sensor stream: udp://ADDR:PORT or serial:/dev/ttyX")
      ->required();
  auto* baudOpt = app.add_option("--baud", baud, "Serial port baud rate")->capture_default_str();
  app.add_option("--sensor-layout", layoutName,
                 "Sample layout: quat-wxyz, quat-xyzw or euler-deg:AXES (e.g. euler-deg:zxy)")
      ->capture_default_str();
  app.add_option("--pose-out", o.poseOutputs,
                 "Where poses go: udp://HOST:PORT, or - for standard output (repeatable)");
  app.add_option("--record", o.recordDir, "Write what comes in as a recording to this folder");
  app.add_option("--record-frames", recordFrames,
                 "Frame storage of the recording: png (lossless) or avi (MJPG, lossy)")
      ->check(CLI::IsMember({"png", "avi"}))
      ->capture_default_str();
  app.add_option("--mode", modeName, "Correction mode (default: the site's)")
      ->check(CLI::IsMember({"paper", "full"}));
  app.add_option("--score", scoreName, "Match score (default: the site's)")
      ->check(CLI::IsMember({"ssd", "zncc"}));
  app.add_option("--sensor-timeout-ms", sensorTimeoutMs, "Sensor silent after this long")
      ->check(CLI::Range(1.0, 60000.0))
      ->capture_default_str();
  app.add_option("--camera-timeout-ms", cameraTimeoutMs, "Camera silent after this long")
      ->check(CLI::Range(1.0, 60000.0))
      ->capture_default_str();
  app.add_option("--duration-s", o.durationSec, "Stop after this long (default: at SIGINT)")
      ->check(CLI::Range(0.0, 1e7));
  app.add_flag("--status", status, "Print the status line even when stderr is not a terminal");
  app.add_flag("--quiet", quiet, "No status line");
  app.add_flag("--bench", bench,
               "At the end, the pose output latency (sensor sample in to pose out) against the "
               "1 ms budget");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    throw UsageError(e.what());
  }
  std::string why;
  const std::optional<SensorLineLayout> layout = parseSensorLineLayout(layoutName, &why);
  if (!layout) throw UsageError("--sensor-layout: " + why);
  o.sensorInput.layout = *layout;
  o.sensorInput.baud = baud;
  if (baudOpt->count() && o.sensor.rfind("serial:", 0) != 0)
    throw UsageError("--baud is for a serial sensor (--sensor serial:/dev/ttyX)");
  o.recordStorage = recordFrames == "png" ? FrameStorage::kPngSequence : FrameStorage::kMjpgAvi;
  o.runtime.sensorTimeoutNs = static_cast<int64_t>(sensorTimeoutMs * 1e6);
  o.runtime.cameraTimeoutNs = static_cast<int64_t>(cameraTimeoutMs * 1e6);
  o.measureLatency = bench;
  if (o.poseOutputs.empty() && o.recordDir.empty())
    std::fprintf(stderr,
                 "vantage-run: warning: no --pose-out and no --record: the poses go nowhere\n");

  if (!modeName.empty() || !scoreName.empty()) {
    // The site's own settings, overridden: read the site once more for them.
    CompensatorOptions c = FieldRuntime::open(o.sitePath)->compensatorOptions();
    if (modeName == "paper") c.mode = CorrectionMode::kPaper;
    if (modeName == "full") c.mode = CorrectionMode::kFull;
    if (scoreName == "ssd") c.match.score = MatchScore::kSsd;
    if (scoreName == "zncc") c.match.score = MatchScore::kZncc;
    o.runtime.compensator = c;
  }

  StatusLine line(!quiet && (status || isatty(STDERR_FILENO)), isatty(STDERR_FILENO) != 0);
  FieldSession session(o, [&](const std::string& m) { line.message(m); });

  struct sigaction action {};
  action.sa_handler = onSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);

  std::string outputs;
  for (const std::string& p : o.poseOutputs) outputs += (outputs.empty() ? "" : ", ") + p;
  line.message("running site " + o.sitePath + " (" +
               std::to_string(session.runtime().status(0).landmarksEnabled) + " landmarks) on " +
               o.camera.camera + " and " + session.sensorName() +
               (outputs.empty() ? "" : ", poses to " + outputs));
  session.run(gStop, [&](const FieldSessionStatus& s) { line.update(s); });
  line.end();
  const FieldSessionStatus end = session.status();
  int exitCode = 0;
  try {
    session.finish();
  } catch (const std::exception& e) {
    line.message(std::string("error: ") + e.what());
    exitCode = 1;
  }
  const FieldStatus& r = end.runtime;
  char summary[512];
  std::snprintf(summary, sizeof summary,
                "stopped: %lld poses from %lld samples (%lld refused), %lld frames (%lld matched, "
                "%lld dropped, %lld refused), %lld updates",
                static_cast<long long>(end.poses), static_cast<long long>(r.samples),
                static_cast<long long>(end.sensor.dropped() + r.samplesRefused),
                static_cast<long long>(r.frames), static_cast<long long>(r.framesProcessed),
                static_cast<long long>(r.framesDropped), static_cast<long long>(r.framesRefused),
                static_cast<long long>(r.updates));
  line.message(summary);
  if (end.recording && exitCode == 0) {
    const BackgroundRecordingCounts c = *end.recording;
    line.message("recording " + o.recordDir + " complete: " + std::to_string(c.framesWritten) +
                 " frames, " + std::to_string(c.samplesWritten) + " sensor samples" +
                 (c.framesLeftOut > 0 ? " (" + std::to_string(c.framesLeftOut) +
                                            " frames left out: the disk was too slow)"
                                      : ""));
  }
  if (bench) {
    const LatencyReport l = session.latencyReport();
    char text[512];
    std::snprintf(text, sizeof text,
                  "bench: %lld poses; pose output latency (sensor sample in to pose out): median "
                  "%.1f us, p99 %.1f us, max %.1f us; budget 1000 us: %s. From the sample's "
                  "stamp (the sender's clock, with the network): median %.1f us, p99 %.1f us",
                  static_cast<long long>(l.poses), l.inToOutUs.median, l.inToOutUs.p99,
                  l.inToOutUs.max, l.inToOutUs.p99 <= 1000.0 ? "met at p99" : "MISSED at p99",
                  l.stampToOutUs.median, l.stampToOutUs.p99);
    line.message(text);
  }
  return exitCode;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "vantage-run: error: %s\n", terminalSafe(e.what()).c_str());
    return 2;
  } catch (const std::exception& e) {  // SiteFileError, FieldRuntimeError, LiveSourceError...
    std::fprintf(stderr, "vantage-run: error: %s\n", terminalSafe(e.what()).c_str());
    return 1;
  }
}
