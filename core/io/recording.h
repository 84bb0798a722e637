// Recordings on disk (docs/recording-format.md): a folder with meta.json, the frames
// (PNG sequence or MJPG .avi) with frames.csv, sensor.csv and optional truth.csv.
#pragma once

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/io/png_frame_writer.h"
#include "core/sensor/source.h"
#include "core/util/json_value.h"

namespace vantage {

// Bad recording data. what() names the file, line (when there is one) and field:
// "sensor.csv:17: qw: not a number ('abc')".
class RecordingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The "format" and "version" written into meta.json; the reader accepts only these.
inline constexpr const char* kRecordingFormatName = "vantage-recording";
inline constexpr int kRecordingFormatVersion = 1;

// A quaternion in a recording (and one handed to the writer) may differ from unit norm by
// at most this much; it is normalised, larger errors are refused.
inline constexpr double kRecordingQuatNormTolerance = 1e-6;

enum class FrameStorage { kPngSequence, kMjpgAvi };

// What a simulated recording knows about its own making (ground truth of the mounting).
struct SimulationInfo {
  Mat3 R_VS = Mat3::Identity();  // true sensor mounting
  double thetaTWDeg = 0.0;       // true sensor reference azimuth
  std::string panorama;          // file name of the panorama
  uint64_t seed = 0;
  JsonValue sensorModel;  // the sensor error parameters, as the simulator wrote them
  JsonValue headMotion;   // head-motion parameters
};

struct RecordingMeta {
  CameraIntrinsics camera;
  double fps = 30.0;            // nominal; frames.csv holds the real frame times
  double sensorRateHz = 250.0;  // nominal; 0 when the recording has no sensor stream
  std::string source;           // "simulator", "euroc", "tum", "camera", ...
  FrameStorage storage = FrameStorage::kPngSequence;
  // The frames are colour (8-bit BGR; meta.json "frames.colour"): the reader gives each
  // frame as grey (for matching) and in colour (SourceStep::colour). False: grey frames.
  bool colourFrames = false;
  std::optional<SimulationInfo> simulation;
  // Free-form JSON object from importers: where the data came from and the frame
  // conversions applied (docs/recording-format.md). Null when there is none.
  JsonValue provenance;
  bool complete = false;  // set only by RecordingWriter::finish()
};

struct RecordingWriterOptions {
  // Threads that encode PNG frames while addFrame returns (core/io/png_frame_writer.h); 0
  // encodes each frame in addFrame's caller. Default: one per core, at most 4.
  int pngThreads = defaultPngThreads();
};

// Writes a recording. The folder must not exist or be empty. meta.json says
// "complete": false until finish() succeeds, so an interrupted recording is never taken for
// a finished one. Rows are streamed to disk as they come (nothing is held in memory but the
// few PNG frames waiting for an encoder thread), each PNG frame is written under a temporary
// name and renamed, so a crash leaves whole frames. Bad input (time not strictly increasing
// per stream, wrong image size or type, non-finite or non-unit quaternion, calls after
// finish()) throws RecordingError; so does a PNG frame that could not be written, from the
// addFrame or finish() after it.
class RecordingWriter {
 public:
  RecordingWriter(const std::string& dir, const RecordingMeta& meta,
                  const RecordingWriterOptions& options = {});
  ~RecordingWriter();  // without finish(): files closed, meta.json keeps "complete": false
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  // CV_8UC1 of the meta's size; CV_8UC3 BGR when meta.colourFrames.
  void addFrame(int64_t tNs, const cv::Mat& image);
  void addSensor(const SensorSample& sample);
  void addTruth(const TruthSample& sample);
  // Frame, its sensor samples and truth. The writer numbers frames itself 0, 1, ...;
  // step.frameIndex is not checked. A colour recording stores step.colour (step.image as
  // BGR when the step has no colour).
  void add(const SourceStep& step);
  // Waits for the PNG frames, flushes and closes everything, then replaces meta.json
  // (temporary file + rename) with "complete": true and the row counts. A second call does
  // nothing.
  void finish();

  int64_t frameCount() const;  // frames added so far

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct RecordingOpenOptions {
  // Read a recording whose meta.json says "complete": false (an interrupted writer): an
  // unterminated last line of each CSV is dropped, the frames are cut to those present on
  // disk, and meta.json's "counts" is not required. Off: such a recording is refused.
  bool allowIncomplete = false;
};

// A recording opened for reading; everything but the frames is read and validated at open.
class Recording {
 public:
  static Recording open(const std::string& dir, const RecordingOpenOptions& options = {});

  const RecordingMeta& meta() const { return meta_; }
  const std::string& dir() const { return dir_; }
  const std::vector<int64_t>& frameTimesNs() const { return frameTimesNs_; }
  const std::vector<SensorSample>& sensor() const { return sensor_; }
  const std::vector<TruthSample>& truth() const { return truth_; }  // may be empty
  int64_t frameCount() const { return static_cast<int64_t>(frameTimesNs_.size()); }
  // What is readable but suspect, one line each naming the file: a CSV whose last row has no
  // line end (cut short), colour frames in a grey recording, grey frames in a colour one.
  // Readers print them.
  const std::vector<std::string>& warnings() const { return warnings_; }

  // Frame i, CV_8UC1; throws RecordingError for a missing, unreadable or wrong-sized image
  // and std::out_of_range for i outside [0, frameCount()). For an .avi this opens the video
  // and seeks each time: use FrameReader to read many frames. `colour`, when given, gets
  // the frame in colour (CV_8UC3 BGR) in a colour recording, else it is released.
  cv::Mat readFrame(int64_t index, cv::Mat* colour = nullptr) const;

 private:
  std::string dir_;
  RecordingMeta meta_;
  std::vector<int64_t> frameTimesNs_;
  std::vector<SensorSample> sensor_;
  std::vector<TruthSample> truth_;
  std::vector<std::string> warnings_;
};

// Reads a recording's frames, keeping an .avi open so that reading in order decodes each
// frame once (any order works; a jump backwards or far ahead seeks). It copies what it needs
// from the recording, which need not outlive it. Errors as Recording::readFrame.
class FrameReader {
 public:
  explicit FrameReader(const Recording& recording);
  ~FrameReader();
  FrameReader(FrameReader&&) noexcept;
  FrameReader& operator=(FrameReader&&) noexcept;

  cv::Mat read(int64_t index, cv::Mat* colour = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The truth at tNs, slerped between the samples either side (the sample itself at an exact
// time); nullopt when tNs is outside [first, last] sample time or truth is empty. truth must
// be in strictly increasing time, as Recording::truth() is.
std::optional<TruthSample> interpolateTruth(const std::vector<TruthSample>& truth, int64_t tNs);

// Replays a recording as a Source (frames in order, sensor samples between frames, truth
// interpolated at frame times when the recording has it; colour in a colour recording). Step i
// holds the sensor samples with t in (t_{i-1}, t_i], step 0 all samples with t <= t_0; samples
// after the last frame are not replayed. The source keeps its own copy of the recording (the
// overload taking an rvalue moves it in).
std::unique_ptr<Source> makeRecordingSource(const Recording& recording);
std::unique_ptr<Source> makeRecordingSource(Recording&& recording);

}  // namespace vantage
