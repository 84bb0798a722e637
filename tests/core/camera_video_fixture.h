// A short grey MJPG video standing in for a live camera (a video file is on the live
// allow-list, core/io/live_camera.h): the tests of what reads a camera's frames.
#pragma once

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <string>

namespace vantage::test {

// Writes three widthPx x heightPx frames to `path` (.avi); fails the test if it cannot.
inline void writeCameraVideo(const std::string& path, int widthPx, int heightPx) {
  cv::VideoWriter writer(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30.0,
                         cv::Size(widthPx, heightPx), /*isColor=*/false);
  ASSERT_TRUE(writer.isOpened()) << path;
  for (int i = 0; i < 3; ++i) writer.write(cv::Mat(heightPx, widthPx, CV_8UC1, cv::Scalar(40 * i)));
}

}  // namespace vantage::test
