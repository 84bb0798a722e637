#include "core/io/udp_sensor_receiver.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string_view>

#include "core/io/stream_clock.h"
#include "core/util/message_text.h"

namespace vantage {
namespace {

std::string endpointText(const sockaddr_in& a) {
  char host[INET_ADDRSTRLEN] = "?";
  ::inet_ntop(AF_INET, &a.sin_addr, host, sizeof host);
  return std::string(host) + ":" + std::to_string(ntohs(a.sin_port));
}

}  // namespace

struct UdpSensorReceiver::Impl {
  explicit Impl(const SensorLineLayout& layout) : intake(layout) {}
  int fd = -1;
  int port = 0;
  std::string bindAddress;
  SensorIntake intake;
  std::vector<char> buffer = std::vector<char>(65536);  // the largest UDP payload fits

  void takeDatagram(std::string_view data, const std::string& from, int64_t nowNs,
                    std::vector<SensorSample>& out) {
    size_t lineNo = 0;
    size_t start = 0;
    while (start <= data.size()) {
      size_t end = data.find('\n', start);
      if (end == std::string_view::npos) end = data.size();
      const std::string_view line = data.substr(start, end - start);
      start = end + 1;
      ++lineNo;
      if (std::optional<SensorSample> s = intake.take(line, from, lineNo, nowNs)) out.push_back(*s);
    }
  }
};

UdpSensorReceiver::UdpSensorReceiver(int port, const std::string& bindAddress,
                                     const SensorLineLayout& layout)
    : impl_(std::make_unique<Impl>(layout)) {
  const std::string where = bindAddress + ":" + std::to_string(port);
  if (port < 0 || port > 65535) {
    throw LiveSourceError("sensor stream: UDP port " + std::to_string(port) +
                          " is outside 0..65535");
  }
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  if (::inet_pton(AF_INET, bindAddress.c_str(), &addr.sin_addr) != 1) {
    throw LiveSourceError("sensor stream: bind address " + inQuotes(bindAddress) +
                          " is not an IPv4 address");
  }
  impl_->bindAddress = bindAddress;
  impl_->fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (impl_->fd < 0) {
    throw LiveSourceError("sensor stream: cannot create a UDP socket: " +
                          std::string(std::strerror(errno)));
  }
  const int one = 1;
  ::setsockopt(impl_->fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  const int bufferBytes = 1 << 20;  // ~4 s of a 250 Hz stream even if polling stalls
  ::setsockopt(impl_->fd, SOL_SOCKET, SO_RCVBUF, &bufferBytes, sizeof bufferBytes);
  if (::bind(impl_->fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    const int err = errno;
    ::close(impl_->fd);
    throw LiveSourceError("sensor stream: cannot bind UDP " + where + ": " + std::strerror(err));
  }
  sockaddr_in bound{};
  socklen_t len = sizeof bound;
  ::getsockname(impl_->fd, reinterpret_cast<sockaddr*>(&bound), &len);
  impl_->port = ntohs(bound.sin_port);
}

UdpSensorReceiver::~UdpSensorReceiver() {
  if (impl_ && impl_->fd >= 0) ::close(impl_->fd);
}

std::string UdpSensorReceiver::name() const {
  return "udp://" + impl_->bindAddress + ":" + std::to_string(impl_->port);
}

bool UdpSensorReceiver::wait(int timeoutMs) {
  pollfd p{impl_->fd, POLLIN, 0};
  return ::poll(&p, 1, timeoutMs) > 0;
}

std::vector<SensorSample> UdpSensorReceiver::poll() {
  std::vector<SensorSample> out;
  std::vector<char>& buffer = impl_->buffer;
  // Bounded, so a flooding sender cannot keep the caller here for ever.
  for (int datagrams = 0; datagrams < 100000; ++datagrams) {
    sockaddr_in from{};
    socklen_t len = sizeof from;
    const ssize_t n = ::recvfrom(impl_->fd, buffer.data(), buffer.size(), MSG_DONTWAIT,
                                 reinterpret_cast<sockaddr*>(&from), &len);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno != EAGAIN && errno != EWOULDBLOCK)
        impl_->intake.noteProblem(std::string("receiving failed: ") + std::strerror(errno));
      break;
    }
    impl_->takeDatagram(std::string_view(buffer.data(), static_cast<size_t>(n)), endpointText(from),
                        sensorStreamClockNs(), out);
  }
  return out;
}

SensorInputCounts UdpSensorReceiver::counts() const { return impl_->intake.counts(); }
int UdpSensorReceiver::port() const { return impl_->port; }
int64_t UdpSensorReceiver::received() const { return counts().received; }
int64_t UdpSensorReceiver::malformed() const { return counts().malformed; }
int64_t UdpSensorReceiver::outOfOrder() const { return counts().outOfOrder; }
int64_t UdpSensorReceiver::ahead() const { return counts().ahead; }
std::string UdpSensorReceiver::lastProblem() const { return counts().lastProblem; }

}  // namespace vantage
