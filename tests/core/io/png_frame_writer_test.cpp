#include "core/io/png_frame_writer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <random>

#include "core/io/recording.h"
#include "tests/core/recording_fixture.h"

namespace vantage {
namespace {

using test::TempDir;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

// Grey noise: the hardest content for PNG, and any mix-up of frames shows.
cv::Mat noiseFrame(unsigned seed, int width = 64, int height = 48) {
  std::mt19937 rng(seed);
  cv::Mat m(height, width, CV_8UC1);
  for (uchar& v : cv::Mat_<uchar>(m)) v = static_cast<uchar>(rng() & 0xff);
  return m;
}

std::string name(int i) { return "frame-" + std::to_string(i) + ".png"; }

// The threads change when a file appears, not what it holds: every file is what one thread
// writing with OpenCV's default PNG settings writes (cv::imwrite, the writer before threads).
TEST(PngFrameWriter, FilesAreThoseOfOneThreadByteForByte) {
  for (const int threads : {0, 1, 3}) {
    TempDir tmp;
    std::vector<cv::Mat> frames;
    {
      PngFrameWriter writer(tmp.path(), threads);
      cv::Mat reused(48, 64, CV_8UC1);
      for (int i = 0; i < 30; ++i) {
        frames.push_back(noiseFrame(static_cast<unsigned>(i)));
        frames.back().copyTo(reused);  // the caller overwrites its image at once
        writer.write(name(i), reused);
      }
      writer.write(name(30), noiseFrame(30, 640, 480));
      frames.push_back(noiseFrame(30, 640, 480));
      writer.finish();
    }
    for (size_t i = 0; i < frames.size(); ++i) {
      const fs::path p = tmp / name(static_cast<int>(i));
      const fs::path old = tmp / ("old-" + name(static_cast<int>(i)));
      ASSERT_TRUE(cv::imwrite(old.string(), frames[i]));
      EXPECT_EQ(test::readText(p), test::readText(old)) << threads << " threads, frame " << i;
      EXPECT_EQ(cv::norm(cv::imread(p.string(), cv::IMREAD_UNCHANGED), frames[i], cv::NORM_INF),
                0.0);
    }
    for (const fs::directory_entry& e : fs::directory_iterator(tmp.path()))
      EXPECT_NE(e.path().filename().string().rfind("tmp-", 0), 0u) << e.path();
  }
}

// A frame that cannot be written (here its temporary name is taken by a folder) is reported
// by a later write() or by finish(), naming the file, and the failure stays.
TEST(PngFrameWriter, AFailedFrameIsReportedNamingItsFile) {
  for (const int threads : {0, 2}) {
    TempDir tmp;
    fs::create_directory(tmp / ("tmp-" + name(2)));
    PngFrameWriter writer(tmp.path(), threads);
    std::string error;
    try {
      for (int i = 0; i < 20; ++i) writer.write(name(i), noiseFrame(static_cast<unsigned>(i)));
      writer.finish();
    } catch (const RecordingError& e) {
      error = e.what();
    }
    EXPECT_THAT(error, HasSubstr("tmp-" + name(2) + ": cannot create: ")) << threads;
    if (threads == 0) {
      EXPECT_FALSE(fs::exists(tmp / name(3)));  // it stopped there
    }
    EXPECT_THROW(writer.write(name(20), noiseFrame(20)), RecordingError);
    EXPECT_THROW(writer.finish(), RecordingError);
    EXPECT_TRUE(fs::exists(tmp / name(0)));
  }
}

TEST(PngFrameWriter, TheDefaultUsesTheCoresUpToFour) {
  const int n = defaultPngThreads();
  EXPECT_GE(n, 1);
  EXPECT_LE(n, 4);
}

}  // namespace
}  // namespace vantage
