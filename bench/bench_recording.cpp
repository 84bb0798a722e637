// Timings of writing a recording: the same simulated frames (640 x 480 grey at 30 fps, the
// city panorama with the simulator's default noise) through RecordingWriter with each frame
// storage. The baseline is the PNG writer as it was, encoding each frame in addFrame's caller
// (pngThreads = 0; the files are byte for byte those of the threaded writer); the default
// encodes on one thread per core. FFV1 in Matroska (lossless, through OpenCV's FFmpeg
// backend) is timed too: it was the other lossless candidate (docs/recording-format.md).
//
// Run: build/bench/vantage_bench --benchmark_filter=Write. Each iteration writes kFrames
// frames into a fresh folder, finish() included (every frame on disk); the median of 7
// repetitions is reported (CPU is the calling thread's alone), with x_real_time = seconds of
// video written per second of writing, and the file size per frame.
#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "core/io/recording.h"
#include "core/sim/simulator.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

constexpr int kFrames = 90;  // 3 s of video
constexpr double kFps = 30.0;

struct Frames {
  RecordingMeta meta;
  std::vector<SourceStep> steps;
  std::string error;
};

const Frames& frames() {
  static const Frames f = [] {
    Frames out;
    SimulatorOptions o;
    o.panoramaPath = std::string(VANTAGE_DATA_DIR) + "/city.exr";
    o.fps = kFps;
    o.durationSec = kFrames / kFps;
    try {
      Simulator sim(o);
      out.meta = sim.recordingMeta(FrameStorage::kPngSequence);
      SourceStep step;
      while (sim.next(step)) {
        out.steps.push_back(step);
        out.steps.back().image = step.image.clone();
      }
    } catch (const std::exception& e) {
      out.error = e.what();
    }
    return out;
  }();
  return f;
}

// A folder under the temp dir, emptied before each iteration.
fs::path benchDir() { return fs::temp_directory_path() / "vantage-bench-recording"; }

uint64_t folderBytes(const fs::path& dir) {
  uint64_t n = 0;
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) n += e.file_size();
  return n;
}

using Clock = std::chrono::steady_clock;

// One iteration's time, and what it says: seconds of video written per second of writing.
void record(benchmark::State& state, Clock::time_point start, uint64_t bytes) {
  const double sec = std::chrono::duration<double>(Clock::now() - start).count();
  state.SetIterationTime(sec);
  state.counters["x_real_time"] = kFrames / kFps / sec;
  state.counters["KiB_per_frame"] = static_cast<double>(bytes) / kFrames / 1024.0;
}

void writeRecording(benchmark::State& state, FrameStorage storage, int pngThreads) {
  const Frames& f = frames();
  if (!f.error.empty()) {
    state.SkipWithError(f.error.c_str());
    return;
  }
  RecordingMeta meta = f.meta;
  meta.storage = storage;
  RecordingWriterOptions options;
  options.pngThreads = pngThreads;
  const fs::path dir = benchDir();
  for (auto _ : state) {
    fs::remove_all(dir);
    const Clock::time_point start = Clock::now();
    {
      RecordingWriter writer(dir.string(), meta, options);
      for (const SourceStep& step : f.steps) writer.add(step);
      writer.finish();
    }
    record(state, start, folderBytes(dir));
  }
  fs::remove_all(dir);
}

void BM_WritePng_BaselineOneThread(benchmark::State& state) {
  writeRecording(state, FrameStorage::kPngSequence, 0);
}
void BM_WritePng_Default(benchmark::State& state) {
  writeRecording(state, FrameStorage::kPngSequence, defaultPngThreads());
}
void BM_WriteMjpgAvi(benchmark::State& state) { writeRecording(state, FrameStorage::kMjpgAvi, 0); }

// Not a storage of the format: the frames alone, as a Matroska FFV1 video.
void BM_WriteFfv1Mkv_NotAStorage(benchmark::State& state) {
  const Frames& f = frames();
  if (!f.error.empty()) {
    state.SkipWithError(f.error.c_str());
    return;
  }
  const fs::path dir = benchDir();
  for (auto _ : state) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    const Clock::time_point start = Clock::now();
    cv::VideoWriter video((dir / "frames.mkv").string(), cv::CAP_FFMPEG,
                          cv::VideoWriter::fourcc('F', 'F', 'V', '1'), kFps,
                          f.steps.front().image.size(), {cv::VIDEOWRITER_PROP_IS_COLOR, 0});
    if (!video.isOpened()) {
      state.SkipWithError("no FFV1 writer in OpenCV's FFmpeg backend");
      break;
    }
    for (const SourceStep& step : f.steps) video.write(step.image);
    video.release();
    record(state, start, folderBytes(dir));
  }
  fs::remove_all(dir);
}

#define VANTAGE_WRITE_BENCH(fn)       \
  BENCHMARK(fn)                       \
      ->Unit(benchmark::kMillisecond) \
      ->UseManualTime()               \
      ->Iterations(1)                 \
      ->Repetitions(7)                \
      ->ReportAggregatesOnly(true)

VANTAGE_WRITE_BENCH(BM_WritePng_BaselineOneThread);
VANTAGE_WRITE_BENCH(BM_WritePng_Default);
VANTAGE_WRITE_BENCH(BM_WriteMjpgAvi);
VANTAGE_WRITE_BENCH(BM_WriteFfv1Mkv_NotAStorage);

}  // namespace
}  // namespace vantage
