// Live inputs for the tests: a UDP sender on loopback, sensor lines, and video files of a
// pattern that changes from frame to frame (a camera for the live source and vantage-run).
#pragma once

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>

#include "core/io/sensor_line.h"

namespace vantage::test {

// UDP

// A UDP socket on loopback that sends datagrams to a port.
class UdpSender {
 public:
  explicit UdpSender(int port) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    EXPECT_GE(fd_, 0);
    sockaddr_in self{};
    self.sin_family = AF_INET;
    self.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    EXPECT_EQ(::bind(fd_, reinterpret_cast<sockaddr*>(&self), sizeof self), 0);
    socklen_t len = sizeof self;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&self), &len);
    ownPort_ = ntohs(self.sin_port);
    to_.sin_family = AF_INET;
    to_.sin_port = htons(static_cast<uint16_t>(port));
    to_.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  }
  ~UdpSender() { ::close(fd_); }
  void send(const std::string& datagram) {
    EXPECT_EQ(::sendto(fd_, datagram.data(), datagram.size(), 0,
                       reinterpret_cast<const sockaddr*>(&to_), sizeof to_),
              static_cast<ssize_t>(datagram.size()));
  }
  int ownPort() const { return ownPort_; }

 private:
  int fd_ = -1;
  int ownPort_ = 0;
  sockaddr_in to_{};
};

// A line for a sample at tNs (identity orientation).
inline std::string lineAt(int64_t tNs) {
  SensorSample s;
  s.tNs = tNs;
  return formatSensorLine(s) + "\n";
}

// The grey level of frame i at (x, y): a pattern that changes from frame to frame.
inline cv::Mat patternFrame(int width, int height, int i) {
  cv::Mat grey(height, width, CV_8UC1);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      grey.at<uint8_t>(y, x) = static_cast<uint8_t>(40 + ((x / 16 + y / 16 + i) % 2) * 150);
    }
  }
  return grey;
}

inline void writeVideo(const std::string& path, int width, int height, int frames) {
  cv::VideoWriter writer(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30.0,
                         cv::Size(width, height), true);
  ASSERT_TRUE(writer.isOpened()) << path;
  for (int i = 0; i < frames; ++i) {
    cv::Mat bgr;
    cv::cvtColor(patternFrame(width, height, i), bgr, cv::COLOR_GRAY2BGR);
    writer.write(bgr);
  }
}

}  // namespace vantage::test
