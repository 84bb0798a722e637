#include "core/io/recording.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "tests/core/recording_fixture.h"
#include "tests/core/test_random.h"

namespace vantage {
namespace {

using test::TempDir;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

constexpr int64_t kT0 = 1'000'000'000;        // first frame, ns
constexpr int64_t kFramePeriod = 33'333'333;  // 30 fps
constexpr int64_t kSensorPeriod = 4'000'000;  // 250 Hz
constexpr int64_t kTruthPeriod = 10'000'000;  // 100 Hz
constexpr double kYawRateDegPerSec = 20.0;    // the truth turns left at this rate

RecordingMeta smallMeta(FrameStorage storage) {
  RecordingMeta m;
  m.camera = CameraIntrinsics::fromFov(64, 48, 60.0);
  m.camera.distortion = {-0.1, 0.01, 0.001, -0.002, 0.0005};
  m.fps = 30.0;
  m.sensorRateHz = 250.0;
  m.source = "test";
  m.storage = storage;
  return m;
}

// A smooth pattern that changes with i (smooth so that MJPG keeps it well).
cv::Mat frameImage(int64_t i, int width = 64, int height = 48) {
  cv::Mat m(height, width, CV_8UC1);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      m.at<uchar>(y, x) = static_cast<uchar>(
          128 + 90 * std::sin(0.15 * x + 0.3 * static_cast<double>(i)) * std::cos(0.1 * y));
  return m;
}

Quat sensorAt(int64_t tNs) {
  const double s = static_cast<double>(tNs - kT0) * 1e-9;
  return toQuat(fromEuler(3 + 10 * std::sin(s), -5 + 4 * s, 170 + 30 * s));  // crosses 180
}

Quat truthAt(int64_t tNs) {
  return toQuat(Ry(kYawRateDegPerSec * static_cast<double>(tNs - kT0) * 1e-9));
}

int64_t frameTime(int64_t i) { return kT0 + i * kFramePeriod; }

struct Written {
  std::vector<int64_t> frameTimes;
  std::vector<SensorSample> sensor;
  std::vector<TruthSample> truth;
};

// A recording with `frames` frames, sensor samples from 10 ms before the first frame to 20 ms
// after the last, truth from 20 ms before the first to 20 ms after the last.
Written writeRecording(const fs::path& dir, RecordingMeta meta, int64_t frames,
                       bool withTruth = true, bool finish = true) {
  Written w;
  RecordingWriter writer(dir.string(), meta);
  for (int64_t t = kT0 - 10'000'000; t <= frameTime(frames - 1) + 20'000'000; t += kSensorPeriod) {
    w.sensor.push_back({t, sensorAt(t)});
    writer.addSensor(w.sensor.back());
  }
  if (withTruth) {
    for (int64_t t = kT0 - 20'000'000; t <= frameTime(frames - 1) + 20'000'000; t += kTruthPeriod) {
      w.truth.push_back({t, truthAt(t)});
      writer.addTruth(w.truth.back());
    }
  }
  for (int64_t i = 0; i < frames; ++i) {
    w.frameTimes.push_back(frameTime(i));
    writer.addFrame(frameTime(i), frameImage(i));
  }
  if (finish) writer.finish();
  return w;
}

std::string openError(const fs::path& dir, const RecordingOpenOptions& options = {}) {
  try {
    Recording::open(dir.string(), options);
  } catch (const RecordingError& e) {
    return e.what();
  }
  return "(no error)";
}

nlohmann::json readJson(const fs::path& p) { return nlohmann::json::parse(test::readText(p)); }
void writeJson(const fs::path& p, const nlohmann::json& j) { test::writeText(p, j.dump(2)); }

TEST(Recording, PngRoundTripKeepsEverything) {
  TempDir tmp;
  const fs::path dir = tmp / "rec";
  RecordingMeta meta = smallMeta(FrameStorage::kPngSequence);
  SimulationInfo sim;
  sim.R_VS = fromEuler(2.5, -1.25, 33.3);
  sim.thetaTWDeg = -47.125;
  sim.panorama = "valley.exr";
  sim.seed = 18446744073709551615ull;
  sim.sensorModel.get() = {{"gyro_drift_deg_per_hour", 12.5}, {"noise_deg", 0.05}};
  sim.headMotion.get() = {{"amplitude_deg", 30}};
  meta.simulation = sim;
  meta.provenance.get() = {{"note", "unit test"}};
  const Written w = writeRecording(dir, meta, 7);

  const Recording rec = Recording::open(dir.string());
  EXPECT_TRUE(rec.meta().complete);
  EXPECT_EQ(rec.meta().source, "test");
  EXPECT_EQ(rec.meta().storage, FrameStorage::kPngSequence);
  const CameraIntrinsics& c = rec.meta().camera;
  EXPECT_EQ(c.width, 64);
  EXPECT_EQ(c.height, 48);
  EXPECT_EQ(c.fx, meta.camera.fx);
  EXPECT_EQ(c.fy, meta.camera.fy);
  EXPECT_EQ(c.cx, meta.camera.cx);
  EXPECT_EQ(c.cy, meta.camera.cy);
  EXPECT_EQ(c.distortion.k1, -0.1);
  EXPECT_EQ(c.distortion.p2, -0.002);
  EXPECT_EQ(c.distortion.k3, 0.0005);
  EXPECT_EQ(rec.meta().fps, 30.0);
  EXPECT_EQ(rec.meta().sensorRateHz, 250.0);
  ASSERT_TRUE(rec.meta().simulation);
  const SimulationInfo& s = *rec.meta().simulation;
  EXPECT_TRUE(s.R_VS.isApprox(sim.R_VS, 1e-14));
  EXPECT_EQ(s.thetaTWDeg, -47.125);
  EXPECT_EQ(s.panorama, "valley.exr");
  EXPECT_EQ(s.seed, sim.seed);
  EXPECT_EQ(s.sensorModel.get(), sim.sensorModel.get());
  EXPECT_EQ(s.headMotion.get(), sim.headMotion.get());
  EXPECT_EQ(rec.meta().provenance.get(), meta.provenance.get());

  EXPECT_EQ(rec.frameTimesNs(), w.frameTimes);
  ASSERT_EQ(rec.sensor().size(), w.sensor.size());
  for (size_t i = 0; i < w.sensor.size(); ++i) {
    EXPECT_EQ(rec.sensor()[i].tNs, w.sensor[i].tNs);
    EXPECT_TRUE(rec.sensor()[i].R_ST.coeffs().isApprox(w.sensor[i].R_ST.coeffs(), 1e-15)) << i;
    EXPECT_GE(rec.sensor()[i].R_ST.w(), 0.0);
  }
  ASSERT_EQ(rec.truth().size(), w.truth.size());
  for (size_t i = 0; i < w.truth.size(); ++i) {
    EXPECT_EQ(rec.truth()[i].tNs, w.truth[i].tNs);
    EXPECT_TRUE(rec.truth()[i].R_VW.coeffs().isApprox(w.truth[i].R_VW.coeffs(), 1e-15));
  }
  for (int64_t i = 0; i < rec.frameCount(); ++i) {
    const cv::Mat f = rec.readFrame(i);
    ASSERT_EQ(f.type(), CV_8UC1);
    EXPECT_EQ(cv::norm(f, frameImage(i), cv::NORM_INF), 0.0) << i;
  }
  EXPECT_THROW(rec.readFrame(7), std::out_of_range);
  EXPECT_FALSE(fs::exists(dir / "meta.json.tmp"));
}

// Grey noise, seeded: PNG's hardest content, and a frame read in the wrong place shows.
cv::Mat noiseImage(unsigned seed, int width = 64, int height = 48) {
  cv::Mat m(height, width, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  return m;
}

// PNG frames are encoded on several threads by default; whatever the threads, every frame
// reads back exactly, in its place, and each file is what the single-threaded writer (and
// so every earlier recording) holds: cv::imwrite's default PNG.
TEST(Recording, PngFramesAreExactOnEveryThreadCountAndAsBefore) {
  for (const int threads : {0, 2, 4}) {
    TempDir tmp;
    const fs::path dir = tmp / "rec";
    RecordingWriterOptions options;
    options.pngThreads = threads;
    {
      RecordingWriter writer(dir.string(), smallMeta(FrameStorage::kPngSequence), options);
      for (int64_t i = 0; i < 40; ++i)
        writer.addFrame(frameTime(i), noiseImage(static_cast<unsigned>(i)));
      writer.finish();
    }
    const Recording rec = Recording::open(dir.string());
    ASSERT_EQ(rec.frameCount(), 40);
    EXPECT_EQ(readJson(dir / "meta.json")["frames"]["storage"], "png");
    FrameReader reader(rec);
    for (int64_t i = 0; i < 40; ++i) {
      const cv::Mat expected = noiseImage(static_cast<unsigned>(i));
      EXPECT_EQ(cv::norm(reader.read(i), expected, cv::NORM_INF), 0.0) << threads << " " << i;
      const fs::path old = tmp / "old.png";
      ASSERT_TRUE(cv::imwrite(old.string(), expected));
      char name[32];
      std::snprintf(name, sizeof name, "frames/%06lld.png", static_cast<long long>(i));
      EXPECT_EQ(test::readText(dir / name), test::readText(old)) << threads << " " << i;
    }
  }
}

TEST(RecordingWriter, RefusesABadThreadCount) {
  TempDir tmp;
  RecordingWriterOptions options;
  options.pngThreads = -1;
  try {
    RecordingWriter((tmp / "rec").string(), smallMeta(FrameStorage::kPngSequence), options);
    FAIL() << "accepted";
  } catch (const RecordingError& e) {
    EXPECT_STREQ(e.what(), "RecordingWriter: options.pngThreads: must be 0 to 64, got -1");
  }
}

// A frame the encoder threads could not write fails the recording: a later addFrame or
// finish() says which file, and meta.json never says complete.
TEST(RecordingWriter, AFrameThatCannotBeWrittenFailsTheRecording) {
  TempDir tmp;
  const fs::path dir = tmp / "rec";
  std::string error;
  {
    RecordingWriter writer(dir.string(), smallMeta(FrameStorage::kPngSequence));
    fs::create_directory(dir / "frames" / "tmp-000003.png");  // the frame's temporary name
    try {
      for (int64_t i = 0; i < 30; ++i) writer.addFrame(frameTime(i), frameImage(i));
      writer.finish();
    } catch (const RecordingError& e) {
      error = e.what();
    }
    EXPECT_THROW(writer.finish(), RecordingError);
  }
  EXPECT_THAT(error, HasSubstr("frames/tmp-000003.png: cannot create: "));
  EXPECT_THAT(error, ::testing::StartsWith("RecordingWriter: "));
  EXPECT_EQ(readJson(dir / "meta.json")["complete"], false);
}

TEST(Recording, QuaternionsAreWrittenWithNonNegativeWAndReadBackExactly) {
  TempDir tmp;
  const fs::path dir = tmp / "rec";
  test::Random r(5);
  std::vector<Quat> written;
  {
    RecordingWriter writer(dir.string(), smallMeta(FrameStorage::kPngSequence));
    for (int i = 0; i < 500; ++i) {
      Quat q(r.rotation());
      if (q.w() > 0) q.coeffs() *= -1.0;  // hand the writer the negative form
      written.push_back(q);
      writer.addSensor({i * 1000, q});
    }
    writer.finish();
  }
  const std::vector<std::string> lines = test::readLines(dir / "sensor.csv");
  ASSERT_EQ(lines.size(), 501u);
  EXPECT_EQ(lines[0], "t_ns,qw,qx,qy,qz,roll_deg,pitch_deg,azimuth_deg");
  const Recording rec = Recording::open(dir.string());
  for (size_t i = 0; i < written.size(); ++i) {
    EXPECT_GE(std::stod(test::csvField(dir / "sensor.csv", i + 2, 1)), 0.0);
    const Quat& q = rec.sensor()[i].R_ST;
    // Shortest round-trip digits: the reader sees the writer's normalised values exactly,
    // up to the reader's own renormalisation.
    EXPECT_TRUE(q.coeffs().isApprox(-written[i].normalized().coeffs(), 1e-15)) << i;
    const EulerZXY e = toEuler(toMatrix(q));
    EXPECT_NEAR(std::stod(test::csvField(dir / "sensor.csv", i + 2, 7)), e.azimuthDeg, 1e-6);
  }
}

TEST(Recording, AviRoundTripIsCloseAndSeeksExactly) {
  TempDir tmp;
  const fs::path dir = tmp / "rec";
  const Written w = writeRecording(dir, smallMeta(FrameStorage::kMjpgAvi), 24);
  ASSERT_TRUE(fs::exists(dir / "frames.avi"));
  EXPECT_FALSE(fs::exists(dir / "frames"));
  const Recording rec = Recording::open(dir.string());
  EXPECT_EQ(rec.meta().storage, FrameStorage::kMjpgAvi);
  ASSERT_EQ(rec.frameCount(), 24);
  EXPECT_EQ(rec.frameTimesNs(), w.frameTimes);

  FrameReader reader(rec);
  std::vector<cv::Mat> sequential;
  for (int64_t i = 0; i < rec.frameCount(); ++i) {
    const cv::Mat f = reader.read(i);
    ASSERT_EQ(f.type(), CV_8UC1);
    ASSERT_EQ(f.size(), cv::Size(64, 48));
    // MJPG is lossy: close to the original, and clearly closer to it than to its neighbour.
    const double err = cv::norm(f, frameImage(i), cv::NORM_L1) / f.total();
    EXPECT_LT(err, 4.0) << i;
    EXPECT_LT(err, cv::norm(f, frameImage(i + 1), cv::NORM_L1) / f.total()) << i;
    sequential.push_back(f);
  }
  // Jumps backwards and far ahead (seeks) and one-off reads give the same decoded frames.
  FrameReader jumper(rec);
  for (int64_t i : {20, 3, 17, 0, 23, 22, 9}) {
    EXPECT_EQ(cv::norm(jumper.read(i), sequential[static_cast<size_t>(i)], cv::NORM_INF), 0.0) << i;
  }
  EXPECT_EQ(cv::norm(rec.readFrame(13), sequential[13], cv::NORM_INF), 0.0);
  EXPECT_THROW(reader.read(24), std::out_of_range);
}

// A colour frame: frameImage(i) in B, its mirror in G, a constant-ish ramp in R.
cv::Mat colourFrame(int64_t i) {
  const cv::Mat b = frameImage(i);
  cv::Mat g, r(b.size(), CV_8UC1);
  cv::flip(b, g, 1);
  for (int y = 0; y < r.rows; ++y)
    for (int x = 0; x < r.cols; ++x) r.at<uchar>(y, x) = static_cast<uchar>(60 + 2 * y);
  cv::Mat bgr;
  cv::merge(std::vector<cv::Mat>{b, g, r}, bgr);
  return bgr;
}

// A colour recording (meta.json "frames.colour") reads back as grey for matching and in
// colour for the view: PNG exactly, MJPG within its loss; a grey one has no colour.
TEST(Recording, ColourRecordingReadsBackAsColourAndGrey) {
  for (const FrameStorage storage : {FrameStorage::kPngSequence, FrameStorage::kMjpgAvi}) {
    TempDir tmp;
    const fs::path dir = tmp / "rec";
    RecordingMeta meta = smallMeta(storage);
    meta.colourFrames = true;
    {
      RecordingWriter writer(dir.string(), meta);
      EXPECT_THROW(writer.addFrame(frameTime(0), frameImage(0)), RecordingError);  // grey
      for (int64_t i = 0; i < 6; ++i) {
        SourceStep step;
        step.frameTNs = frameTime(i);
        step.image = frameImage(i);  // what a source gives: grey beside its colour
        step.colour = colourFrame(i);
        writer.add(step);
      }
      writer.finish();
    }
    EXPECT_EQ(readJson(dir / "meta.json")["frames"]["colour"], true);
    const Recording rec = Recording::open(dir.string());
    EXPECT_TRUE(rec.meta().colourFrames);
    EXPECT_TRUE(rec.warnings().empty());
    const std::unique_ptr<Source> source = makeRecordingSource(rec);
    SourceStep step;
    for (int64_t i = 0; i < 6; ++i) {
      ASSERT_TRUE(source->next(step));
      ASSERT_EQ(step.image.type(), CV_8UC1);
      ASSERT_EQ(step.colour.type(), CV_8UC3);
      cv::Mat grey;
      cv::cvtColor(colourFrame(i), grey, cv::COLOR_BGR2GRAY);
      if (storage == FrameStorage::kPngSequence) {
        EXPECT_EQ(cv::norm(step.colour, colourFrame(i), cv::NORM_INF), 0) << i;
        EXPECT_EQ(cv::norm(step.image, grey, cv::NORM_INF), 0) << i;
      } else {
        EXPECT_LT(cv::norm(step.colour, colourFrame(i), cv::NORM_L1) / step.colour.total() / 3, 6.0)
            << i;
        EXPECT_LT(cv::norm(step.image, grey, cv::NORM_L1) / step.image.total(), 4.0) << i;
      }
    }
    cv::Mat colour;
    EXPECT_EQ(cv::norm(rec.readFrame(2, &colour), rec.readFrame(2), cv::NORM_INF), 0);
    EXPECT_EQ(colour.type(), CV_8UC3);
  }
  // Grey recordings, as written before colour existed: no key, no colour.
  TempDir tmp;
  writeRecording(tmp / "grey", smallMeta(FrameStorage::kPngSequence), 3);
  EXPECT_FALSE(readJson(tmp / "grey" / "meta.json")["frames"].contains("colour"));
  const Recording rec = Recording::open((tmp / "grey").string());
  EXPECT_FALSE(rec.meta().colourFrames);
  SourceStep step;
  step.colour = cv::Mat(2, 2, CV_8UC3);
  ASSERT_TRUE(makeRecordingSource(rec)->next(step));
  EXPECT_TRUE(step.colour.empty());
  EXPECT_EQ(cv::norm(step.image, frameImage(0), cv::NORM_INF), 0);
}

TEST(Recording, SourceReplaysSamplesBetweenFramesAndInterpolatesTruth) {
  TempDir tmp;
  const fs::path dir = tmp / "rec";
  const Written w = writeRecording(dir, smallMeta(FrameStorage::kPngSequence), 9);
  std::unique_ptr<Source> src = makeRecordingSource(Recording::open(dir.string()));
  EXPECT_EQ(src->frameCount(), 9);
  EXPECT_EQ(src->fps(), 30.0);
  EXPECT_EQ(src->camera().width, 64);

  SourceStep step;
  int64_t frames = 0;
  std::vector<int64_t> replayed;
  while (src->next(step)) {
    EXPECT_EQ(step.frameIndex, frames);
    EXPECT_EQ(step.frameTNs, frameTime(frames));
    EXPECT_EQ(cv::norm(step.image, frameImage(frames), cv::NORM_INF), 0.0);
    for (const SensorSample& s : step.sensor) {
      EXPECT_LE(s.tNs, step.frameTNs);
      if (frames > 0) {
        EXPECT_GT(s.tNs, frameTime(frames - 1));
      }
      replayed.push_back(s.tNs);
    }
    ASSERT_TRUE(step.truth) << frames;
    EXPECT_EQ(step.truth->tNs, step.frameTNs);
    // The truth turns at a constant rate about y: slerp between samples is exact.
    const double expectedDeg = kYawRateDegPerSec * static_cast<double>(step.frameTNs - kT0) * 1e-9;
    EXPECT_NEAR(toEuler(toMatrix(step.truth->R_VW)).azimuthDeg, expectedDeg, 1e-9);
    ++frames;
  }
  EXPECT_EQ(frames, 9);
  EXPECT_FALSE(src->next(step));
  // Every sample up to the last frame, once, in order; the later ones are not replayed.
  std::vector<int64_t> expected;
  for (const SensorSample& s : w.sensor)
    if (s.tNs <= frameTime(8)) expected.push_back(s.tNs);
  EXPECT_EQ(replayed, expected);
  EXPECT_LT(expected.size(), w.sensor.size());
  EXPECT_EQ(expected.front(), kT0 - 10'000'000);  // the first step has the earlier samples
}

TEST(Recording, SourceWithoutTruthHasNone) {
  TempDir tmp;
  const fs::path dir = tmp / "rec";
  writeRecording(dir, smallMeta(FrameStorage::kPngSequence), 3, /*withTruth=*/false);
  EXPECT_FALSE(fs::exists(dir / "truth.csv"));
  const Recording rec = Recording::open(dir.string());
  EXPECT_TRUE(rec.truth().empty());
  std::unique_ptr<Source> src = makeRecordingSource(rec);
  SourceStep step;
  ASSERT_TRUE(src->next(step));
  EXPECT_FALSE(step.truth);
}

TEST(Recording, InterpolateTruthSlerpsInsideAndRefusesOutside) {
  const std::vector<TruthSample> truth = {
      {100, toQuat(Ry(10))}, {200, toQuat(Ry(30))}, {400, toQuat(Ry(-30))}};
  EXPECT_FALSE(interpolateTruth({}, 100));
  EXPECT_FALSE(interpolateTruth(truth, 99));
  EXPECT_FALSE(interpolateTruth(truth, 401));
  auto azimuth = [&](int64_t t) { return toEuler(toMatrix(interpolateTruth(truth, t)->R_VW)); };
  EXPECT_NEAR(azimuth(100).azimuthDeg, 10, 1e-12);
  EXPECT_NEAR(azimuth(150).azimuthDeg, 20, 1e-12);
  EXPECT_NEAR(azimuth(200).azimuthDeg, 30, 1e-12);
  EXPECT_NEAR(azimuth(250).azimuthDeg, 15, 1e-12);
  EXPECT_NEAR(azimuth(400).azimuthDeg, -30, 1e-12);
  EXPECT_GE(interpolateTruth(truth, 333)->R_VW.w(), 0.0);
}

TEST(RecordingWriter, MetaSaysIncompleteUntilFinish) {
  TempDir tmp;
  const fs::path dir = tmp / "rec";
  {
    RecordingWriter writer(dir.string(), smallMeta(FrameStorage::kPngSequence));
    EXPECT_EQ(readJson(dir / "meta.json")["complete"], false);
    writer.addFrame(5, frameImage(0));
    EXPECT_EQ(writer.frameCount(), 1);
    EXPECT_EQ(readJson(dir / "meta.json")["complete"], false);
    writer.finish();
    const nlohmann::json j = readJson(dir / "meta.json");
    EXPECT_EQ(j["complete"], true);
    EXPECT_EQ(j["format"], kRecordingFormatName);
    EXPECT_EQ(j["version"], kRecordingFormatVersion);
    EXPECT_EQ(j["counts"]["frames"], 1);
    EXPECT_TRUE(j["conventions"].contains("quaternions"));
    writer.finish();  // a second call does nothing
    EXPECT_THROW(writer.addFrame(6, frameImage(1)), RecordingError);
  }
  EXPECT_EQ(Recording::open(dir.string()).frameCount(), 1);
}

TEST(RecordingWriter, RefusesAnExistingNonEmptyFolder) {
  TempDir tmp;
  test::writeText(tmp / "full" / "notes.txt", "keep me");
  try {
    RecordingWriter writer((tmp / "full").string(), smallMeta(FrameStorage::kPngSequence));
    FAIL() << "no error";
  } catch (const RecordingError& e) {
    EXPECT_THAT(e.what(), HasSubstr("full: folder exists and is not empty"));
  }
  EXPECT_EQ(test::readText(tmp / "full" / "notes.txt"), "keep me");
  EXPECT_FALSE(fs::exists(tmp / "full" / "meta.json"));
  // An existing empty folder is fine, a file is not.
  fs::create_directories(tmp / "empty");
  EXPECT_NO_THROW(RecordingWriter((tmp / "empty").string(), smallMeta(FrameStorage::kPngSequence)));
  test::writeText(tmp / "file", "x");
  EXPECT_THROW(RecordingWriter((tmp / "file").string(), smallMeta(FrameStorage::kPngSequence)),
               RecordingError);
}

TEST(RecordingWriter, RefusesBadInput) {
  TempDir tmp;
  RecordingMeta bad = smallMeta(FrameStorage::kPngSequence);
  bad.camera.fx = -1;
  EXPECT_THROW(RecordingWriter((tmp / "a").string(), bad), RecordingError);
  bad = smallMeta(FrameStorage::kPngSequence);
  bad.fps = std::nan("");
  EXPECT_THROW(RecordingWriter((tmp / "b").string(), bad), RecordingError);

  RecordingWriter writer((tmp / "c").string(), smallMeta(FrameStorage::kPngSequence));
  writer.addFrame(100, frameImage(0));
  EXPECT_THROW(writer.addFrame(100, frameImage(1)), RecordingError);          // time not after
  EXPECT_THROW(writer.addFrame(200, frameImage(1, 32, 24)), RecordingError);  // size
  EXPECT_THROW(writer.addFrame(200, cv::Mat(48, 64, CV_8UC3)), RecordingError);
  writer.addSensor({100, Quat::Identity()});
  EXPECT_THROW(writer.addSensor({50, Quat::Identity()}), RecordingError);
  EXPECT_THROW(writer.addSensor({200, Quat(1.01, 0, 0, 0)}), RecordingError);
  EXPECT_THROW(writer.addTruth({200, Quat(std::nan(""), 0, 0, 0)}), RecordingError);
  try {
    writer.addSensor({300, Quat(2, 0, 0, 0)});
  } catch (const RecordingError& e) {
    EXPECT_THAT(e.what(), HasSubstr("quaternion norm 2 is not 1"));
  }
  writer.finish();
  EXPECT_EQ(Recording::open((tmp / "c").string()).sensor().size(), 1u);
}

TEST(RecordingWriter, DestructorWithoutFinishLeavesAnIncompleteRecording) {
  for (FrameStorage storage : {FrameStorage::kPngSequence, FrameStorage::kMjpgAvi}) {
    TempDir tmp;
    const fs::path dir = tmp / "rec";
    const Written w =
        writeRecording(dir, smallMeta(storage), 5, /*withTruth=*/true, /*finish=*/false);
    EXPECT_EQ(readJson(dir / "meta.json")["complete"], false);
    EXPECT_THAT(openError(dir),
                HasSubstr("meta.json: \"complete\" is false: the recording was interrupted"));
    RecordingOpenOptions partial;
    partial.allowIncomplete = true;
    const Recording rec = Recording::open(dir.string(), partial);
    EXPECT_FALSE(rec.meta().complete);
    EXPECT_EQ(rec.frameTimesNs(), w.frameTimes);
    EXPECT_EQ(rec.sensor().size(), w.sensor.size());
    EXPECT_EQ(rec.truth().size(), w.truth.size());
    EXPECT_LT(cv::norm(rec.readFrame(4), frameImage(4), cv::NORM_L1) / (64 * 48), 4.0);
  }
}

TEST(Recording, PartialReadDropsACutLastLineAndMissingFrames) {
  TempDir tmp;
  const fs::path dir = tmp / "rec";
  const Written w = writeRecording(dir, smallMeta(FrameStorage::kPngSequence), 6, true, false);
  // As if killed mid-write: sensor.csv ends inside a row, the last PNG never appeared.
  std::string sensor = test::readText(dir / "sensor.csv");
  sensor.resize(sensor.size() - 30);
  test::writeText(dir / "sensor.csv", sensor);
  fs::remove(dir / "frames" / "000005.png");
  RecordingOpenOptions partial;
  partial.allowIncomplete = true;
  const Recording rec = Recording::open(dir.string(), partial);
  EXPECT_EQ(rec.sensor().size(), w.sensor.size() - 1);
  EXPECT_EQ(rec.frameCount(), 5);
  ASSERT_EQ(rec.warnings().size(), 1u);
  EXPECT_THAT(rec.warnings()[0], HasSubstr(": the last row has no line end and was dropped"));
}

// Each bad input names its file, line and field.
class RecordingBadInput : public ::testing::Test {
 protected:
  void SetUp() override { writeRecording(dir(), smallMeta(FrameStorage::kPngSequence), 6); }
  fs::path dir() const { return tmp_ / "rec"; }
  fs::path file(const std::string& name) const { return dir() / name; }
  void editMeta(const std::function<void(nlohmann::json&)>& edit) const {
    nlohmann::json j = readJson(file("meta.json"));
    edit(j);
    writeJson(file("meta.json"), j);
  }
  TempDir tmp_;
};

TEST_F(RecordingBadInput, TheFixtureItselfIsGood) { EXPECT_EQ(openError(dir()), "(no error)"); }

// meta.json nested 100k deep is refused by the bounded parser, not copied
// recursively until the stack runs out.
TEST_F(RecordingBadInput, DeeplyNestedMetaIsRefused) {
  std::string text = test::readText(file("meta.json"));
  const int depth = 100000;
  text.insert(text.rfind('}'),
              ", \"nested\": " + std::string(depth, '[') + std::string(depth, ']'));
  test::writeText(file("meta.json"), text);
  EXPECT_THAT(openError(dir()), HasSubstr("meta.json: not valid JSON: /nested/0"));
  EXPECT_THAT(openError(dir()), HasSubstr("nested deeper than 64 levels"));
}

// Readers disagree on which of two equal keys counts: "complete": false then true is refused.
TEST_F(RecordingBadInput, DuplicateKeysInMetaAreRefused) {
  std::string text = test::readText(file("meta.json"));
  text.insert(text.find('{') + 1, "\"complete\": false, ");
  test::writeText(file("meta.json"), text);
  EXPECT_EQ(openError(dir()),
            "meta.json: not valid JSON: /complete: duplicate key (each key may appear once per "
            "object)");
}

// A FIFO (or a folder) in place of a recording's file is refused at once instead of blocking
// the reader forever.
TEST_F(RecordingBadInput, FilesThatAreNotRegularAreRefusedWithoutBlocking) {
  for (const char* name : {"meta.json", "sensor.csv", "truth.csv", "frames/000003.png"}) {
    const fs::path saved = tmp_ / "saved";
    fs::rename(file(name), saved);
    ASSERT_EQ(::mkfifo(file(name).c_str(), 0600), 0) << name;
    const auto start = std::chrono::steady_clock::now();
    // open() reads every frame's header, so a FIFO frame is refused there too.
    EXPECT_EQ(openError(dir()), std::string(name) + ": not a regular file");
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(2)) << name;
    fs::remove(file(name));
    fs::rename(saved, file(name));
  }
  fs::remove(file("sensor.csv"));
  fs::create_directory(file("sensor.csv"));
  EXPECT_EQ(openError(dir()), "sensor.csv: not a regular file");
}

TEST_F(RecordingBadInput, TruncatedCsvRow) {
  std::vector<std::string> lines = test::readLines(file("sensor.csv"));
  lines[2] = lines[2].substr(0, lines[2].rfind(','));
  test::writeLines(file("sensor.csv"), lines);
  EXPECT_THAT(openError(dir()), HasSubstr("sensor.csv:3: expected 8 columns"));
}

TEST_F(RecordingBadInput, NaNInCsv) {
  test::setCsvField(file("sensor.csv"), 4, 2, "nan");
  EXPECT_THAT(openError(dir()), HasSubstr("sensor.csv:4: qx: not finite ('nan')"));
  test::setCsvField(file("sensor.csv"), 4, 2, "-inf");
  EXPECT_THAT(openError(dir()), HasSubstr("sensor.csv:4: qx: not finite ('-inf')"));
}

TEST_F(RecordingBadInput, NonNumericField) {
  test::setCsvField(file("truth.csv"), 3, 1, "abc");
  EXPECT_EQ(openError(dir()), "truth.csv:3: qw: not a number ('abc')");
  test::setCsvField(file("truth.csv"), 3, 1, "");
  EXPECT_EQ(openError(dir()), "truth.csv:3: qw: empty");
}

TEST_F(RecordingBadInput, NonIntegerTime) {
  test::setCsvField(file("frames.csv"), 2, 1, "1.5e9");
  EXPECT_EQ(openError(dir()), "frames.csv:2: t_ns: not an integer ('1.5e9')");
}

TEST_F(RecordingBadInput, NonMonotonicTime) {
  test::setCsvField(file("sensor.csv"), 6, 0, test::csvField(file("sensor.csv"), 5, 0));
  EXPECT_THAT(openError(dir()), HasSubstr("sensor.csv:6: t_ns: "));
  EXPECT_THAT(openError(dir()), HasSubstr("is not after the previous row's"));
  test::setCsvField(file("sensor.csv"), 6, 0, test::csvField(file("sensor.csv"), 7, 0));
  test::setCsvField(file("frames.csv"), 4, 1, "5");
  EXPECT_THAT(openError(dir()), HasSubstr("frames.csv:4: t_ns: 5 is not after"));
}

TEST_F(RecordingBadInput, FrameIndexOutOfOrder) {
  test::setCsvField(file("frames.csv"), 3, 0, "2");
  EXPECT_THAT(openError(dir()), HasSubstr("frames.csv:3: index: expected 1, got 2"));
}

TEST_F(RecordingBadInput, NonUnitQuaternion) {
  const double qw = std::stod(test::csvField(file("truth.csv"), 2, 1));
  test::setCsvField(file("truth.csv"), 2, 1, std::to_string(qw + 1e-3));
  EXPECT_THAT(openError(dir()), HasSubstr("truth.csv:2: qw..qz: quaternion norm"));
  EXPECT_THAT(openError(dir()), HasSubstr("is not 1 (tolerance 1e-06)"));
}

TEST_F(RecordingBadInput, NearlyUnitQuaternionIsNormalised) {
  const fs::path truth = file("truth.csv");
  std::vector<std::string> f;
  for (size_t c = 1; c <= 4; ++c) f.push_back(test::csvField(truth, 2, c));
  for (size_t c = 1; c <= 4; ++c) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", std::stod(f[c - 1]) * (1 + 4e-7));
    test::setCsvField(truth, 2, c, buf);
  }
  const Recording rec = Recording::open(dir().string());
  EXPECT_NEAR(rec.truth()[0].R_VW.norm(), 1.0, 1e-15);
}

TEST_F(RecordingBadInput, EulerColumnsDisagreeingWithTheQuaternion) {
  const double az = std::stod(test::csvField(file("sensor.csv"), 3, 7));
  test::setCsvField(file("sensor.csv"), 3, 7, std::to_string(az + 0.5));
  EXPECT_THAT(openError(dir()),
              HasSubstr("sensor.csv:3: roll_deg,pitch_deg,azimuth_deg: disagree with the "
                        "quaternion by 0.5 deg"));
  // Rounded for people (0.001 deg) is fine.
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", az);
  test::setCsvField(file("sensor.csv"), 3, 7, buf);
  EXPECT_EQ(openError(dir()), "(no error)");
}

TEST_F(RecordingBadInput, WrongHeaderAndEmptyLines) {
  std::vector<std::string> lines = test::readLines(file("truth.csv"));
  lines[0] = "t_ns,qx,qy,qz,qw";
  test::writeLines(file("truth.csv"), lines);
  EXPECT_THAT(openError(dir()), HasSubstr("truth.csv:1: expected the header 't_ns,qw,qx,qy,qz'"));
  lines[0] = "t_ns,qw,qx,qy,qz";
  lines.insert(lines.begin() + 3, "");
  test::writeLines(file("truth.csv"), lines);
  EXPECT_EQ(openError(dir()), "truth.csv:4: empty line inside the file");
  // Trailing blank lines and CRLF line ends are fine.
  lines.erase(lines.begin() + 3);
  std::string text;
  for (const std::string& l : lines) text += l + "\r\n";
  test::writeText(file("truth.csv"), text + "\r\n\n");
  EXPECT_EQ(openError(dir()), "(no error)");
}

TEST_F(RecordingBadInput, MissingFiles) {
  fs::remove(file("sensor.csv"));
  EXPECT_EQ(openError(dir()), "sensor.csv: missing");
  test::writeText(file("sensor.csv"), "");
  EXPECT_THAT(openError(dir()), HasSubstr("sensor.csv: empty, expected the header"));
  fs::remove(file("meta.json"));
  EXPECT_THAT(openError(dir()), HasSubstr("meta.json: missing"));
  EXPECT_THAT(openError(tmp_ / "nowhere"), HasSubstr("no such folder"));
}

// open() reads every frame's header: a frame of another size is refused before decoding,
// one whose header claims a huge image before anything is allocated for it.
TEST_F(RecordingBadInput, WrongImageSize) {
  cv::imwrite(file("frames/000002.png").string(), frameImage(2, 32, 24));
  EXPECT_EQ(openError(dir()), "frames/000002.png: image is 32x24, meta.json camera is 64x48");
  std::string png = test::readText(file("frames/000002.png"));
  png.replace(16, 8, std::string("\x00\x01\x86\xA0\x00\x01\x86\xA0", 8));  // 100000x100000
  test::writeText(file("frames/000002.png"), png);
  EXPECT_EQ(openError(dir()),
            "frames/000002.png: image is 100000x100000, meta.json camera is 64x48");
  cv::Mat sixteen;
  frameImage(2).convertTo(sixteen, CV_16U, 256);
  cv::imwrite(file("frames/000002.png").string(), sixteen);
  EXPECT_EQ(openError(dir()),
            "frames/000002.png: expected an 8-bit grey image, got PNG 64x48, 16-bit grey");
}

// Readable but suspect: a colour frame (read as grey) and a CSV whose last row has no line
// end open with a warning naming the file.
TEST_F(RecordingBadInput, ColourFramesAndAnUnterminatedLastRowAreWarnedAbout) {
  EXPECT_TRUE(Recording::open(dir().string()).warnings().empty());
  cv::Mat colour;
  cv::cvtColor(frameImage(3, 64, 48), colour, cv::COLOR_GRAY2BGR);
  cv::imwrite(file("frames/000003.png").string(), colour);
  std::string sensor = test::readText(file("sensor.csv"));
  sensor.pop_back();  // the last '\n'
  test::writeText(file("sensor.csv"), sensor);
  const Recording rec = Recording::open(dir().string());
  const int64_t lastLine = static_cast<int64_t>(rec.sensor().size()) + 1;
  EXPECT_THAT(rec.warnings(),
              ::testing::ElementsAre(
                  "sensor.csv:" + std::to_string(lastLine) +
                      ": the last row has no line end (the file may have been cut short)",
                  "1 of 6 frames are colour images in a grey recording (first: "
                  "frames/000003.png); they are read converted to grey"));
  EXPECT_EQ(cv::norm(rec.readFrame(3), frameImage(3, 64, 48), cv::NORM_INF), 0);
}

// A grey frame in a colour recording: read, shown grey, warned about.
TEST_F(RecordingBadInput, GreyFramesInAColourRecordingAreWarnedAbout) {
  nlohmann::json meta = readJson(file("meta.json"));
  meta["frames"]["colour"] = true;
  writeJson(file("meta.json"), meta);
  for (int64_t i = 0; i < 6; ++i) {
    cv::Mat colour;
    cv::cvtColor(frameImage(i, 64, 48), colour, cv::COLOR_GRAY2BGR);
    if (i != 4) cv::imwrite(file("frames/00000" + std::to_string(i) + ".png").string(), colour);
  }
  const Recording rec = Recording::open(dir().string());
  EXPECT_THAT(rec.warnings(),
              ::testing::ElementsAre("1 of 6 frames are grey images in a colour recording (first: "
                                     "frames/000004.png); they have no colour to show"));
  cv::Mat colour;
  EXPECT_EQ(cv::norm(rec.readFrame(4, &colour), frameImage(4, 64, 48), cv::NORM_INF), 0);
  EXPECT_TRUE(colour.empty());
  EXPECT_EQ(cv::norm(rec.readFrame(3, &colour), frameImage(3, 64, 48), cv::NORM_INF), 0);
  EXPECT_EQ(colour.type(), CV_8UC3);
  meta["frames"]["colour"] = "yes";
  writeJson(file("meta.json"), meta);
  EXPECT_EQ(openError(dir()), "meta.json: frames.colour: expected true or false, got string");
}

TEST_F(RecordingBadInput, FrameFilesAgainstFramesCsv) {
  fs::rename(file("frames/000003.png"), file("frames/000009.png"));
  EXPECT_EQ(openError(dir()), "frames/000003.png: missing (frames.csv lists 6 frames)");
  fs::rename(file("frames/000009.png"), file("frames/000003.png"));
  fs::copy_file(file("frames/000003.png"), file("frames/000006.png"));
  EXPECT_EQ(openError(dir()), "frames/000006.png: not listed in frames.csv (it lists 6 frames)");
  fs::remove(file("frames/000006.png"));
  test::writeText(file("frames/000004.png"), "not a png");
  EXPECT_EQ(openError(dir()),
            "frames/000004.png: not a PNG, JPEG or OpenEXR image (unrecognised signature)");
  // A good header on bad data passes open() and is refused when the frame is read.
  std::string png = test::readText(file("frames/000003.png"));
  test::writeText(file("frames/000004.png"), png.substr(0, 40));
  EXPECT_EQ(openError(dir()), "(no error)");
  EXPECT_THROW(Recording::open(dir().string()).readFrame(4), RecordingError);
}

// A PNG cut short (a copy interrupted, a full disk) is named as such before it is decoded;
// one with damaged data inside is refused by the decoder. Neither crashes.
TEST_F(RecordingBadInput, TruncatedAndCorruptPngFrames) {
  const std::string png = test::readText(file("frames/000003.png"));
  const std::string size = std::to_string(png.size() / 2);
  test::writeText(file("frames/000003.png"), png.substr(0, png.size() / 2));
  EXPECT_EQ(openError(dir()), "(no error)");  // open() reads the headers only
  const Recording rec = Recording::open(dir().string());
  EXPECT_EQ(cv::norm(rec.readFrame(2), frameImage(2), cv::NORM_INF), 0.0);
  try {
    rec.readFrame(3);
    FAIL() << "read";
  } catch (const RecordingError& e) {
    EXPECT_EQ(std::string(e.what()),
              "frames/000003.png: cut short: " + size +
                  " bytes without the IEND chunk that ends a PNG (the file was truncated)");
  }
  // Frame 0 is decoded by open() itself.
  test::writeText(file("frames/000000.png"), png.substr(0, png.size() - 1));
  EXPECT_THAT(openError(dir()), HasSubstr("frames/000000.png: cut short: "));
  test::writeText(file("frames/000000.png"), png.substr(0, 20));
  EXPECT_EQ(openError(dir()), "frames/000000.png: PNG header cut short");
  // Whole, but the compressed pixels damaged (the chunk's CRC no longer matches).
  std::string damaged = png;
  for (size_t i = 45; i + 16 < damaged.size(); i += 7) damaged[i] = static_cast<char>(~damaged[i]);
  test::writeText(file("frames/000000.png"), damaged);
  EXPECT_EQ(openError(dir()), "frames/000000.png: cannot be decoded (corrupt PNG data)");
}

TEST_F(RecordingBadInput, CountsInMetaCatchACutFile) {
  std::vector<std::string> lines = test::readLines(file("sensor.csv"));
  lines.pop_back();
  test::writeLines(file("sensor.csv"), lines);
  EXPECT_THAT(openError(dir()), HasSubstr("meta.json: counts.sensor: "));
  EXPECT_THAT(openError(dir()), HasSubstr("but sensor.csv has"));
}

TEST_F(RecordingBadInput, MissingMetaField) {
  editMeta([](nlohmann::json& j) { j["camera"].erase("fx"); });
  EXPECT_EQ(openError(dir()), "meta.json: camera.fx: missing");
}

TEST_F(RecordingBadInput, MissingNestedMetaField) {
  editMeta([](nlohmann::json& j) { j["camera"]["distortion"].erase("k3"); });
  EXPECT_EQ(openError(dir()), "meta.json: camera.distortion.k3: missing");
}

TEST_F(RecordingBadInput, WrongMetaTypes) {
  editMeta([](nlohmann::json& j) { j["camera"]["width"] = "64"; });
  EXPECT_EQ(openError(dir()), "meta.json: camera.width: expected an integer, got string");
  editMeta([](nlohmann::json& j) { j["camera"]["width"] = 64.5; });
  EXPECT_EQ(openError(dir()), "meta.json: camera.width: expected an integer, got the number 64.5");
  editMeta([](nlohmann::json& j) {
    j["camera"]["width"] = 64;
    j["complete"] = "yes";
  });
  EXPECT_EQ(openError(dir()), "meta.json: complete: expected true or false, got string");
  editMeta([](nlohmann::json& j) {
    j["complete"] = true;
    j["frames"]["storage"] = "mp4";
  });
  EXPECT_EQ(openError(dir()), "meta.json: frames.storage: expected 'png' or 'avi', got 'mp4'");
}

TEST_F(RecordingBadInput, NonFiniteAndOutOfRangeMetaNumbers) {
  const std::string good = test::readText(file("meta.json"));
  // JSON has no NaN or infinity: a number too large to be finite is refused by the parser.
  std::string text = good;
  const size_t at = text.find("\"fps\": 30.0");
  ASSERT_NE(at, std::string::npos) << text;
  text.replace(at, 11, "\"fps\": 1e999");
  test::writeText(file("meta.json"), text);
  EXPECT_THAT(openError(dir()), HasSubstr("meta.json: not valid JSON"));
  EXPECT_THAT(openError(dir()), HasSubstr("'1e999'"));
  text.replace(at, 12, "\"fps\": NaN");
  test::writeText(file("meta.json"), text);
  EXPECT_THAT(openError(dir()), HasSubstr("meta.json: not valid JSON"));
  test::writeText(file("meta.json"), good);
  editMeta([](nlohmann::json& j) { j["fps"] = nullptr; });
  EXPECT_EQ(openError(dir()), "meta.json: fps: expected a number, got null");
  editMeta([](nlohmann::json& j) { j["fps"] = 0; });
  EXPECT_EQ(openError(dir()), "meta.json: fps: must be positive, got 0");
  editMeta([](nlohmann::json& j) {
    j["fps"] = 30;
    j["camera"]["fy"] = -2;
  });
  EXPECT_THAT(openError(dir()), HasSubstr("meta.json: camera: fy must be positive"));
}

TEST_F(RecordingBadInput, FormatVersionAndJson) {
  editMeta([](nlohmann::json& j) { j["version"] = 2; });
  EXPECT_EQ(openError(dir()), "meta.json: version: 2 is not supported (this build reads 1)");
  editMeta([](nlohmann::json& j) {
    j["version"] = 1;
    j["format"] = "something-else";
  });
  EXPECT_EQ(openError(dir()),
            "meta.json: format: expected 'vantage-recording', got 'something-else'");
  test::writeText(file("meta.json"), "{\"format\": \"vantage-recording\",\n \"version\": }");
  EXPECT_THAT(openError(dir()), HasSubstr("meta.json: not valid JSON"));
  EXPECT_THAT(openError(dir()), HasSubstr("line 2"));
}

TEST_F(RecordingBadInput, SimulationBlockIsChecked) {
  TempDir tmp;
  RecordingMeta meta = smallMeta(FrameStorage::kPngSequence);
  meta.simulation = SimulationInfo{};
  meta.simulation->R_VS = fromEuler(1, 2, 3);
  writeRecording(tmp / "sim", meta, 2);
  const fs::path metaFile = tmp / "sim" / "meta.json";
  nlohmann::json j = readJson(metaFile);
  EXPECT_EQ(j["simulation"]["sensor_model"], nlohmann::json::object());
  j["simulation"]["R_VS"][0][0] = 0.5;
  writeJson(metaFile, j);
  EXPECT_THAT(openError(tmp / "sim"),
              HasSubstr("meta.json: simulation.R_VS: not a rotation matrix"));
  j["simulation"]["R_VS"] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  writeJson(metaFile, j);
  EXPECT_THAT(openError(tmp / "sim"),
              HasSubstr("meta.json: simulation.q_VS_wxyz: disagrees with simulation.R_VS"));
  j["simulation"]["q_VS_wxyz"] = {1, 0, 0, 0};
  j["simulation"].erase("seed");
  writeJson(metaFile, j);
  EXPECT_EQ(openError(tmp / "sim"), "meta.json: simulation.seed: missing");
}

TEST_F(RecordingBadInput, AviFrameCountAgainstFramesCsv) {
  TempDir tmp;
  writeRecording(tmp / "avi", smallMeta(FrameStorage::kMjpgAvi), 4);
  const fs::path d = tmp / "avi";
  std::vector<std::string> lines = test::readLines(d / "frames.csv");
  lines.push_back("4," + std::to_string(frameTime(4)));
  test::writeLines(d / "frames.csv", lines);
  nlohmann::json j = readJson(d / "meta.json");
  j["counts"]["frames"] = 5;
  writeJson(d / "meta.json", j);
  EXPECT_EQ(openError(d), "frames.avi: has 4 frames, frames.csv lists 5");
}

}  // namespace
}  // namespace vantage
