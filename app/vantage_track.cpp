// vantage-track: the runtime replayed over a recording or the in-process simulator as fast
// as the machine allows, with the sensor-only and corrected orientation of every frame and,
// where the truth is known, the registration error with and without correction
// (docs/vantage-track.md). The work is core/replay/replay.h; this file reads flags and writes.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "app/cli_common.h"
#include "core/io/recording.h"
#include "core/replay/replay.h"
#include "core/sim/simulator.h"
#include "core/site/site_file.h"
#include "core/util/atomic_file.h"
#include "core/util/message_text.h"

using namespace vantage;
using cli::UsageError;

namespace {

// A run that finished but cannot be trusted (no landmark ever in view): exit code 3.
struct RunProblem : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::string fileName(const std::string& path) {
  return std::filesystem::path(path).filename().string();
}

void writeOutput(const std::filesystem::path& dir, const char* name, const std::string& text) {
  AtomicWriteOptions options;
  options.keepBackup = false;
  writeFileAtomic((dir / name).string(), text, options);
}

int run(int argc, char** argv) {
  CLI::App app{
      "vantage-track: runs the drift compensation over a recording (or the simulator) and "
      "writes the orientation per frame, the registration error against the truth, a summary "
      "and a plot."};
  std::string sitePath, recordingDir, outDir, modeName, scoreName, landmarkRollName,
      azimuthModelName, visualGyroName, panoramaPath;
  cli::SimulatorFlags sim;
  bool simulate = false, bench = false, quiet = false;
  double warnAfterSec = 10.0;
  int checkCols = kCheckCols, checkRows = kCheckRows;

  app.add_option("--site", sitePath, "Site file (calibrated, with landmarks)")->required();
  auto* recordingOpt = app.add_option("--recording", recordingDir, "Recording folder");
  app.add_option("--out", outDir, "Output folder (created; files in it are replaced)");
  app.add_option("--mode", modeName, "Correction mode (default: the site's)")
      ->check(CLI::IsMember({"paper", "full"}));
  app.add_option("--score", scoreName, "Match score (default: the site's)")
      ->check(CLI::IsMember({"ssd", "zncc"}));
  app.add_option("--landmark-roll", landmarkRollName,
                 "Full mode: measure each template's in-plane rotation (default: the site's)")
      ->check(CLI::IsMember({"on", "off"}));
  app.add_option("--azimuth-model", azimuthModelName,
                 "Full mode: estimate the sensor's azimuth gain and drift rate (default: the "
                 "site's)")
      ->check(CLI::IsMember({"on", "off"}));
  app.add_option("--visual-gyro", visualGyroName,
                 "Full mode: bridge frames without landmarks with the camera's own rotation "
                 "(default: the site's)")
      ->check(CLI::IsMember({"on", "off"}));
  auto* simulateOpt =
      app.add_flag("--simulate", simulate, "Run on the in-process simulator, no frames written");
  app.add_option("--panorama", panoramaPath, "With --simulate: the panorama");
  sim.add(app, /*withCamera=*/false);
  app.add_option("--check-grid", checkCols, "Check point grid columns")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  app.add_option("--check-grid-rows", checkRows, "Check point grid rows")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  app.add_option("--warn-after-s", warnAfterSec,
                 "Warn when no landmark was in view within this many seconds")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  app.add_flag("--bench", bench, "Print frames/s and the correction step's cost");
  app.add_flag("--quiet", quiet, "No progress on stderr");
  recordingOpt->excludes(simulateOpt);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    throw UsageError(e.what());
  }
  if (simulate == !recordingDir.empty())
    throw UsageError("give either --recording DIR or --simulate --panorama FILE");
  if (simulate && panoramaPath.empty()) throw UsageError("--simulate needs --panorama FILE");
  if (!simulate && !panoramaPath.empty()) throw UsageError("--panorama needs --simulate");
  if (outDir.empty() && !bench) throw UsageError("--out is required (unless --bench)");

  const Site site = loadSite(sitePath);  // SiteFileError names the file and pointer
  ReplayOptions options;
  CompensatorOptions compensatorOptions = site.matcher.compensator;
  if (modeName == "paper") compensatorOptions.mode = CorrectionMode::kPaper;
  if (modeName == "full") compensatorOptions.mode = CorrectionMode::kFull;
  if (scoreName == "ssd") compensatorOptions.match.score = MatchScore::kSsd;
  if (scoreName == "zncc") compensatorOptions.match.score = MatchScore::kZncc;
  if (!landmarkRollName.empty()) compensatorOptions.landmarkRoll = landmarkRollName == "on";
  if (!azimuthModelName.empty()) compensatorOptions.azimuthModel = azimuthModelName == "on";
  if (!visualGyroName.empty()) compensatorOptions.visualGyro = visualGyroName == "on";
  options.compensator = compensatorOptions;
  options.checkCols = checkCols;
  options.checkRows = checkRows;
  std::unique_ptr<cli::Progress> progress;  // made once the source's length is known
  options.onFrame = [&](int64_t done) {
    if (progress) progress->update(done);
  };
  Replay runner(site, sitePath, options);  // ReplayError: not calibrated, no landmarks

  std::unique_ptr<Source> source;
  std::string sourceName;
  nlohmann::json extra = {{"site", fileName(sitePath)}, {"site_name", site.name}};
  if (simulate) {
    SimulatorOptions so = sim.options(panoramaPath);
    so.camera = site.camera;  // the site's camera, so the two always agree
    if (const std::string err = so.check(); !err.empty())
      throw UsageError("invalid simulator options: " + err);
    auto simulator = std::make_unique<Simulator>(so);
    sourceName = "simulator (" + fileName(panoramaPath) + ")";
    extra["source"] = "simulator";
    extra["panorama"] = fileName(panoramaPath);
    extra["sensor"] = sim.sensorName;
    extra["seed"] = so.seed;
    extra["simulated_s"] = static_cast<double>(simulator->frameCount()) / so.fps;
    source = std::move(simulator);
  } else {
    Recording recording = Recording::open(recordingDir);  // RecordingError names the file
    for (const std::string& w : recording.warnings())
      std::fprintf(stderr, "vantage-track: warning: %s: %s\n", terminalSafe(recordingDir).c_str(),
                   terminalSafe(w).c_str());
    sourceName = "recording " + recordingDir;
    if (recording.sensor().empty())
      throw ReplayError("recording " + recordingDir +
                        " has no sensor samples (sensor.csv has no rows): nothing to track");
    if (std::string m = cameraMismatch(site.camera, sitePath, recording.meta().camera, sourceName);
        !m.empty())
      throw ReplayError(m);
    extra["source"] = "recording";
    extra["recording"] = fileName(recordingDir);
    source = makeRecordingSource(std::move(recording));
  }

  std::filesystem::path out;
  if (!outDir.empty()) {
    out = outDir;
    std::error_code ec;
    std::filesystem::create_directories(out, ec);
    if (ec || !std::filesystem::is_directory(out))
      throw UsageError("cannot create output folder " + outDir + ": " + ec.message());
  }

  if (!quiet)
    progress =
        std::make_unique<cli::Progress>("vantage-track", source->frameCount(), source->fps());
  runner.run(*source, sourceName);
  const ReplaySummary& s = runner.summary();

  if (!out.empty()) {
    writeOutput(out, "orientation.csv", orientationCsv(runner.records()));
    if (s.framesWithTruth > 0) {
      writeOutput(out, "errors.csv", errorsCsv(runner.records()));
      const std::string where = extra.contains("panorama") ? extra["panorama"].get<std::string>()
                                                           : fileName(recordingDir);
      std::string title = "Registration error, " + site.name;
      if (where != site.name) title += " (" + where + ")";
      if (extra.contains("sensor")) title += ", " + extra["sensor"].get<std::string>() + " sensor";
      title += std::string(", ") +
               (compensatorOptions.mode == CorrectionMode::kFull ? "full" : "paper") + " mode";
      writeOutput(out, "error.svg", errorSvg(runner.records(), title));
    }
    writeOutput(out, "summary.json", summaryJson(runner, extra).dump(2) + "\n");
  }

  std::printf("%lld frames, %lld updates, %d landmarks, %.1f frames/s\n",
              static_cast<long long>(s.frames), static_cast<long long>(s.updates),
              runner.enabledLandmarks(), s.framesPerSec);
  if (s.framesWithTruth > 0)
    std::printf(
        "registration error (mean over check points per frame): corrected median %.3f p99 %.3f "
        "max %.3f px; uncorrected median %.3f p99 %.3f max %.3f px; uncorrected drift %.2f "
        "deg/h\n",
        s.corrected.px.median, s.corrected.px.p99, s.corrected.px.max, s.uncorrected.px.median,
        s.uncorrected.px.p99, s.uncorrected.px.max, s.uncorrectedDriftDegPerHour);
  if (bench)
    std::printf(
        "vantage-track bench: %lld frames in %.2f s: %.1f frames/s; correction step per frame: "
        "median %.1f us, p99 %.1f us\n",
        static_cast<long long>(s.frames), s.wallSec, s.framesPerSec, s.costUs.median, s.costUs.p99);
  if (!out.empty()) std::printf("wrote %s\n", outDir.c_str());

  if (!s.firstLandmarkVisibleSec)
    throw RunProblem("no landmark of site " + sitePath + " was in view in any frame of " +
                     sourceName + " (outputs written; the correction never ran)");
  if (*s.firstLandmarkVisibleSec > warnAfterSec)
    std::fprintf(stderr,
                 "vantage-track: warning: no landmark of site %s in view during the first %.1f "
                 "s of %s (first at %.1f s)\n",
                 sitePath.c_str(), warnAfterSec, sourceName.c_str(), *s.firstLandmarkVisibleSec);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "vantage-track: error: %s\n", terminalSafe(e.what()).c_str());
    return 2;
  } catch (const RunProblem& e) {
    std::fprintf(stderr, "vantage-track: error: %s\n", terminalSafe(e.what()).c_str());
    return 3;
  } catch (const PanoramaError& e) {
    std::fprintf(stderr, "vantage-track: error: panorama: %s\n", terminalSafe(e.what()).c_str());
    return 1;
  } catch (const std::exception& e) {  // SiteFileError, RecordingError, ReplayError...
    std::fprintf(stderr, "vantage-track: error: %s\n", terminalSafe(e.what()).c_str());
    return 1;
  }
}
