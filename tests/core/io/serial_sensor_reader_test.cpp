// The serial sensor reader on a pseudo-terminal: the test writes to the master side what an
// IMU would send down its cable, the reader opens the slave side as it opens /dev/ttyUSB0.
#include "core/io/serial_sensor_reader.h"

#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "tests/core/recording_fixture.h"

namespace vantage {
namespace {

using ::testing::HasSubstr;

class Pty {
 public:
  Pty() {
    master_ = ::posix_openpt(O_RDWR | O_NOCTTY);
    EXPECT_GE(master_, 0);
    EXPECT_EQ(::grantpt(master_), 0);
    EXPECT_EQ(::unlockpt(master_), 0);
    path_ = ::ptsname(master_);
  }
  ~Pty() { closeMaster(); }
  const std::string& path() const { return path_; }
  void write(const std::string& bytes) {
    EXPECT_EQ(::write(master_, bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size()));
  }
  void closeMaster() {
    if (master_ >= 0) ::close(master_);
    master_ = -1;
  }

 private:
  int master_ = -1;
  std::string path_;
};

// Polls until `lines` lines were taken in or dropped, or a generous while has passed.
std::vector<SensorSample> pollUntil(SerialSensorReader& reader, int64_t lines) {
  std::vector<SensorSample> out;
  for (int i = 0; i < 200; ++i) {
    reader.wait(10);
    for (const SensorSample& s : reader.poll()) out.push_back(s);
    const SensorInputCounts c = reader.counts();
    if (c.received + c.dropped() >= lines) break;
  }
  return out;
}

TEST(SerialSensorReader, ReadsLinesSplitAcrossReadsAndCountsBadOnes) {
  Pty pty;
  SerialSensorReader reader(pty.path(), 115200);
  EXPECT_EQ(reader.name(), "serial:" + pty.path() + " at 115200 baud");
  EXPECT_TRUE(reader.poll().empty());
  // A line arriving in pieces, as bytes come down a cable; CRLF ends.
  pty.write("100 1 0 0");
  pty.write(" 0\r\n200 0 1 0 0\r\n# a comment\r\nnot a sample\r\n");
  std::vector<SensorSample> got = pollUntil(reader, 3);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].tNs, 100);
  EXPECT_EQ(got[1].tNs, 200);
  EXPECT_EQ(got[1].R_ST.x(), 1.0);
  SensorInputCounts c = reader.counts();
  EXPECT_EQ(c.received, 2);
  EXPECT_EQ(c.malformed, 1);
  EXPECT_EQ(c.lastProblem,
            "from " + pty.path() + ", line 4: expected 5 fields \"t_ns qw qx qy qz\", got 3");

  // The wrong baud rate gives bytes without line ends: a line too long, refused whole.
  pty.write(std::string(kSerialMaxLineBytes + 10, 'x') + "\n150 1 0 0 0\n300 1 0 0 0\n");
  got = pollUntil(reader, 6);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].tNs, 300);
  c = reader.counts();
  EXPECT_EQ(c.malformed, 2);
  EXPECT_EQ(c.outOfOrder, 1);  // 150 after 200
  EXPECT_TRUE(reader.failure().empty());
}

TEST(SerialSensorReader, ADeviceThatGoesAwayIsAFailure) {
  Pty pty;
  SerialSensorReader reader(pty.path(), 9600);
  pty.write("100 1 0 0 0\n");
  EXPECT_EQ(pollUntil(reader, 1).size(), 1u);
  pty.closeMaster();  // the adapter unplugged: reads fail with EIO
  for (int i = 0; i < 100 && reader.failure().empty(); ++i) {
    reader.wait(10);
    reader.poll();
  }
  EXPECT_THAT(reader.failure(), HasSubstr("serial:" + pty.path()));
}

TEST(SerialSensorReader, OnlyATerminalAtAKnownBaudRateOpens) {
  test::TempDir tmp;
  const std::string file = (tmp / "imu.txt").string();
  test::writeText(file, "100 1 0 0 0\n");
  auto refusal = [](const std::string& path, int baud) {
    try {
      SerialSensorReader reader(path, baud);
    } catch (const LiveSourceError& e) {
      return std::string(e.what());
    }
    return std::string("(opened)");
  };
  EXPECT_EQ(refusal(file, 115200),
            "cannot open serial port '" + file +
                "': not a character device (a serial port is /dev/ttyUSB0, /dev/ttyACM0, ...)");
  EXPECT_EQ(refusal("/dev/null", 115200),
            "cannot open serial port '/dev/null': not a terminal device");
  EXPECT_EQ(refusal("/dev/ttyUSB97", 115200),
            "cannot open serial port '/dev/ttyUSB97': No such file or directory");
  Pty pty;
  EXPECT_THAT(refusal(pty.path(), 12345), HasSubstr("baud rate 12345 is not one of 9600"));
}

}  // namespace
}  // namespace vantage
