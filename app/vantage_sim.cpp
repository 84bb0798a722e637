// vantage-sim: simulates a head camera at the viewing spot (rendered from a panorama) with a
// drifting orientation sensor, and writes a recording with the exact truth
// (docs/simulator.md, docs/recording-format.md). --bench measures the speed instead.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "app/cli_common.h"
#include "core/io/recording.h"
#include "core/sim/simulator.h"
#include "core/util/message_text.h"

using namespace vantage;

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

using cli::UsageError;

int run(int argc, char** argv) {
  CLI::App app{
      "vantage-sim: simulates a head camera at a viewing spot, rendered from an equirectangular "
      "panorama, with a drifting orientation sensor, and writes a recording with the exact "
      "truth."};
  std::string panoramaPath, outDir, frames = "png";
  cli::SimulatorFlags sim;
  bool bench = false, quiet = false, colour = false;

  app.add_option("--panorama", panoramaPath, "Equirectangular 2:1 panorama (JPEG, PNG, EXR)")
      ->required();
  app.add_option("--out", outDir, "Output folder (must not exist or be empty)");
  sim.add(app, /*withCamera=*/true);
  app.add_option("--frames", frames, "Frame storage: png (lossless) or avi (MJPG, lossy)")
      ->check(CLI::IsMember({"png", "avi"}))
      ->capture_default_str();
  RecordingWriterOptions writerOptions;
  app.add_option("--png-threads", writerOptions.pngThreads,
                 "Threads encoding PNG frames (0: in the simulator's thread)")
      ->check(CLI::Range(0, 64))
      ->capture_default_str();
  app.add_flag("--colour", colour,
               "Colour frames (8-bit BGR PNG or MJPG) when the panorama has colour; the grey "
               "frames the reader gives are the same");
  app.add_flag("--bench", bench,
               "Print the speed achieved; writes only when --out is given as well");
  app.add_flag("--quiet", quiet, "No progress on stderr");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    throw UsageError(e.what());
  }
  if (outDir.empty() && !bench) throw UsageError("--out is required (unless --bench)");

  SimulatorOptions o = sim.options(panoramaPath);
  o.renderColour = colour;
  if (const std::string err = o.check(); !err.empty()) throw UsageError("invalid options: " + err);

  const bool write = !outDir.empty();
  if (write) {
    std::error_code ec;
    if (std::filesystem::exists(outDir, ec) &&
        (!std::filesystem::is_directory(outDir, ec) || !std::filesystem::is_empty(outDir, ec)))
      throw UsageError("output folder " + outDir + " exists and is not an empty folder");
  }

  Simulator simulator(o);  // loads the panorama: PanoramaError names the file
  const FrameStorage storage =
      frames == "avi" ? FrameStorage::kMjpgAvi : FrameStorage::kPngSequence;
  std::unique_ptr<RecordingWriter> writer;
  if (write)
    writer =
        std::make_unique<RecordingWriter>(outDir, simulator.recordingMeta(storage), writerOptions);

  cli::Progress progress("vantage-sim", simulator.frameCount(), simulator.fps());
  std::vector<double> renderMs, stepMs, writeMs;
  renderMs.reserve(static_cast<size_t>(simulator.frameCount()));
  stepMs.reserve(renderMs.capacity());
  writeMs.reserve(renderMs.capacity());
  SourceStep step;
  int64_t done = 0, samples = 0;
  const auto start = Clock::now();
  while (simulator.next(step)) {
    renderMs.push_back(simulator.lastRenderMs());
    stepMs.push_back(simulator.lastStepMs());
    samples += static_cast<int64_t>(step.sensor.size());
    if (writer) {
      const auto writeStart = Clock::now();
      writer->add(step);
      writeMs.push_back(1000.0 * secondsSince(writeStart));
    }
    ++done;
    if (!quiet) progress.update(done);
  }
  if (writer) writer->finish();
  const double wallSec = secondsSince(start);

  if (bench) {
    std::printf(
        "vantage-sim bench: %lld frames %dx%d at %g fps (%.1f s simulated, %lld sensor samples) "
        "in %.2f s: %.1f frames/s, %.1fx real time\n",
        static_cast<long long>(done), o.camera.width, o.camera.height, o.fps,
        static_cast<double>(done) / o.fps, static_cast<long long>(samples), wallSec,
        static_cast<double>(done) / wallSec, static_cast<double>(done) / o.fps / wallSec);
    std::printf("median per frame: render %.3f ms, whole step %.3f ms", median(renderMs),
                median(stepMs));
    if (writer && storage == FrameStorage::kPngSequence)
      std::printf(", handing to the writer (png on %d threads, waits included) %.3f ms",
                  writerOptions.pngThreads, median(writeMs));
    else if (writer)
      std::printf(", writing (%s) %.3f ms", frames.c_str(), median(writeMs));
    std::printf("\n");
  }
  if (writer) {
    const EulerZXY sv = toEuler(simulator.R_VS().transpose());
    std::printf(
        "wrote %s: %lld frames, %lld sensor samples; true mounting phi_SV %.3f psi_SV %.3f "
        "theta_SV %.3f theta_TW %.3f deg\n",
        outDir.c_str(), static_cast<long long>(done), static_cast<long long>(samples), sv.rollDeg,
        sv.pitchDeg, sv.azimuthDeg, simulator.thetaTWDeg());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const PanoramaError& e) {
    std::fprintf(stderr, "vantage-sim: error: panorama: %s\n", terminalSafe(e.what()).c_str());
    return 1;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "vantage-sim: error: %s\n", terminalSafe(e.what()).c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vantage-sim: error: %s\n", terminalSafe(e.what()).c_str());
    return 1;
  }
}
