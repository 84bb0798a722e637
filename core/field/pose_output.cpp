#include "core/field/pose_output.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "core/io/live_source_error.h"
#include "core/util/message_text.h"

namespace vantage {

struct PoseOutput::Address {
  sockaddr_in addr{};
};

PoseOutput::PoseOutput(const std::string& spec) : name_(spec) {
  if (spec == "-") {
    name_ = "stdout";
    return;
  }
  const std::string udp = "udp://";
  const std::string rest = spec.compare(0, udp.size(), udp) == 0 ? spec.substr(udp.size()) : "";
  const size_t colon = rest.rfind(':');
  const std::string host = colon == std::string::npos ? "" : rest.substr(0, colon);
  const std::string port = colon == std::string::npos ? "" : rest.substr(colon + 1);
  to_ = std::make_unique<Address>();
  to_->addr.sin_family = AF_INET;
  const bool portOk =
      !port.empty() && port.size() <= 5 &&
      std::all_of(port.begin(), port.end(), [](char c) { return c >= '0' && c <= '9'; }) &&
      std::stoi(port) >= 1 && std::stoi(port) <= 65535;
  if (!portOk || ::inet_pton(AF_INET, host.c_str(), &to_->addr.sin_addr) != 1) {
    throw LiveSourceError("pose output " + inQuotes(spec) +
                          ": expected udp://IPV4:PORT (e.g. udp://127.0.0.1:5556) or - for "
                          "standard output");
  }
  to_->addr.sin_port = htons(static_cast<uint16_t>(std::stoi(port)));
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0)
    throw LiveSourceError("pose output " + spec +
                          ": cannot create a UDP socket: " + std::strerror(errno));
}

PoseOutput::~PoseOutput() {
  if (fd_ >= 0) ::close(fd_);
}

void PoseOutput::send(const std::string& line) {
  buffer_.assign(line);
  buffer_ += '\n';
  if (fd_ < 0) {
    if (std::fwrite(buffer_.data(), 1, buffer_.size(), stdout) != buffer_.size() ||
        std::fflush(stdout) != 0) {
      ++failed_;
      lastError_ = std::strerror(errno);
      return;
    }
    ++sent_;
    return;
  }
  if (::sendto(fd_, buffer_.data(), buffer_.size(), 0,
               reinterpret_cast<const sockaddr*>(&to_->addr), sizeof to_->addr) < 0) {
    ++failed_;
    lastError_ = std::strerror(errno);
    return;
  }
  ++sent_;
}

}  // namespace vantage
