#include "core/io/udp_sensor_receiver.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "core/io/stream_clock.h"
#include "tests/core/io/live_stream_fixture.h"

namespace vantage {
namespace {

using test::lineAt;
using test::UdpSender;
using ::testing::HasSubstr;

// Polls until `lines` lines have been taken in (received or dropped), or gives up after a
// generous while (the datagrams are on loopback, so this is normally the first poll).
std::vector<SensorSample> pollUntil(UdpSensorReceiver& rx, int64_t lines) {
  std::vector<SensorSample> out;
  auto taken = [&rx] { return rx.received() + rx.malformed() + rx.outOfOrder() + rx.ahead(); };
  for (int i = 0; i < 5000 && taken() < lines; ++i) {
    for (const SensorSample& s : rx.poll()) out.push_back(s);
    if (taken() < lines) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  return out;
}

TEST(UdpSensorReceiver, CountsSamplesMalformedAndOutOfOrderLines) {
  UdpSensorReceiver rx(0);
  ASSERT_GT(rx.port(), 0);
  EXPECT_TRUE(rx.poll().empty());  // never blocks
  UdpSender tx(rx.port());
  const std::string from = "from 127.0.0.1:" + std::to_string(tx.ownPort());

  // Several lines in one datagram: 3 samples, one malformed, a comment and a blank line.
  tx.send("100 1 0 0 0\n200 1 0 0 0\n# comment\n\n300 0.9 0 0 0\n400 0 0 1 0\n");
  std::vector<SensorSample> got = pollUntil(rx, 4);
  EXPECT_EQ(rx.received(), 3);
  EXPECT_EQ(rx.malformed(), 1);
  EXPECT_EQ(rx.lastProblem(), from + ", line 5: quaternion norm 0.9 is not within 0.001 of 1");
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].tNs, 100);
  EXPECT_EQ(got[1].tNs, 200);
  EXPECT_EQ(got[2].tNs, 400);
  EXPECT_EQ(got[2].R_ST.y(), 1.0);

  // Older than the newest sample already taken: dropped and counted.
  tx.send("350 1 0 0 0");
  got = pollUntil(rx, 5);
  EXPECT_TRUE(got.empty());
  EXPECT_EQ(rx.received(), 3);
  EXPECT_EQ(rx.malformed(), 1);
  EXPECT_EQ(rx.outOfOrder(), 1);
  EXPECT_EQ(rx.lastProblem(), from +
                                  ", line 1: t_ns 350 is not after the newest sample's 400 "
                                  "(out of order, dropped)");
  tx.send("400 1 0 0 0\r\n");  // the same time again is not after it either
  got = pollUntil(rx, 6);
  EXPECT_EQ(rx.outOfOrder(), 2);

  // Datagrams one line each, then garbage.
  tx.send("500 0 1 0 0\n");
  tx.send("600 0 0 0 1");
  tx.send("garbage");
  got = pollUntil(rx, 9);
  EXPECT_EQ(rx.received(), 5);
  EXPECT_EQ(rx.malformed(), 2);
  EXPECT_EQ(rx.outOfOrder(), 2);
  EXPECT_EQ(rx.ahead(), 0);
  EXPECT_EQ(rx.lastProblem(), from + ", line 1: expected 5 fields \"t_ns qw qx qy qz\", got 1");
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].tNs, 500);
  EXPECT_EQ(got[0].R_ST.x(), 1.0);
  EXPECT_EQ(got[1].tNs, 600);
  EXPECT_EQ(got[1].R_ST.z(), 1.0);
}

TEST(UdpSensorReceiver, APoisonedStampIsDroppedAndCountedNotAdopted) {
  UdpSensorReceiver rx(0);
  UdpSender tx(rx.port());
  const std::string from = "from 127.0.0.1:" + std::to_string(tx.ownPort());
  // The largest stamp there is; taken as the newest, it would make every later sample
  // "out of order" for good.
  tx.send("9223372036854775807 1 0 0 0\n");
  std::vector<SensorSample> got = pollUntil(rx, 1);
  EXPECT_TRUE(got.empty());
  EXPECT_EQ(rx.ahead(), 1);
  EXPECT_EQ(rx.received(), 0);
  EXPECT_THAT(rx.lastProblem(), HasSubstr(from + ", line 1: t_ns 9223372036854775807 is "));
  EXPECT_THAT(rx.lastProblem(),
              HasSubstr(" s ahead of the local clock (at most 1.0 s; is the sender's clock "
                        "synchronised?), dropped"));

  // A sender whose clock is an hour ahead, in a datagram with samples on time.
  const int64_t now = sensorStreamClockNs();
  tx.send(lineAt(now + 3600'000'000'000) + lineAt(now) + lineAt(now + 1'000'000));
  for (int i = 2; i <= 5; ++i) tx.send(lineAt(now + i * 1'000'000));
  got = pollUntil(rx, 8);
  EXPECT_EQ(rx.ahead(), 2);
  EXPECT_EQ(rx.outOfOrder(), 0);
  EXPECT_EQ(rx.malformed(), 0);
  EXPECT_EQ(rx.received(), 6);
  ASSERT_EQ(got.size(), 6u);
  for (size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i].tNs, now + int64_t(i) * 1'000'000);
  EXPECT_THAT(rx.lastProblem(), HasSubstr("line 1: t_ns " + std::to_string(now + 3600'000'000'000) +
                                          " is 3600.0 s ahead of the local clock"));
}

TEST(UdpSensorReceiver, AStampWithinTheBoundDelaysLaterSamplesOnlyUntilItsTime) {
  UdpSensorReceiver rx(0);
  UdpSender tx(rx.port());
  const int64_t now = sensorStreamClockNs();
  constexpr int64_t kAheadNs = 150'000'000;  // a sender 0.15 s ahead: within the bound
  tx.send(lineAt(now + kAheadNs));
  tx.send(lineAt(now + 1000));  // before it: out of order
  std::vector<SensorSample> got = pollUntil(rx, 2);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].tNs, now + kAheadNs);
  EXPECT_EQ(rx.outOfOrder(), 1);
  std::this_thread::sleep_for(std::chrono::nanoseconds(kAheadNs + 50'000'000));
  const int64_t later = sensorStreamClockNs();
  tx.send(lineAt(later));
  got = pollUntil(rx, 3);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].tNs, later);
  EXPECT_EQ(rx.received(), 2);
  EXPECT_EQ(rx.ahead(), 0);
}

TEST(UdpSensorReceiver, BindProblemsNameTheAddress) {
  try {
    UdpSensorReceiver rx(0, "localhost");
    FAIL() << "bound";
  } catch (const LiveSourceError& e) {
    EXPECT_STREQ(e.what(), "sensor stream: bind address 'localhost' is not an IPv4 address");
  }
  try {
    UdpSensorReceiver rx(70000);
    FAIL() << "bound";
  } catch (const LiveSourceError& e) {
    EXPECT_STREQ(e.what(), "sensor stream: UDP port 70000 is outside 0..65535");
  }
  try {
    UdpSensorReceiver rx(0, "192.0.2.1");  // TEST-NET-1: never a local address
    FAIL() << "bound";
  } catch (const LiveSourceError& e) {
    EXPECT_THAT(e.what(), HasSubstr("sensor stream: cannot bind UDP 192.0.2.1:0: "));
  }
}

TEST(UdpSensorReceiver, ReadsADeclaredLayoutAndWaitsForData) {
  UdpSensorReceiver rx(0, "127.0.0.1", *parseSensorLineLayout("quat-xyzw"));
  EXPECT_EQ(rx.name(), "udp://127.0.0.1:" + std::to_string(rx.port()));
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(rx.wait(30));  // nothing sent: waits, then says so
  EXPECT_GE(std::chrono::steady_clock::now() - start, std::chrono::milliseconds(25));
  UdpSender tx(rx.port());
  tx.send("100 0 1 0 0\n");  // x-first: (x, y, z, w) = (0, 1, 0, 0), a half turn about y
  EXPECT_TRUE(rx.wait(1000));
  const std::vector<SensorSample> got = pollUntil(rx, 1);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].R_ST.y(), 1.0);
  EXPECT_EQ(got[0].R_ST.w(), 0.0);
}

}  // namespace
}  // namespace vantage
