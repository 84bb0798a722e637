// Where vantage-run sends its pose lines: a UDP address ("udp://HOST:PORT", one line per
// datagram) or standard output ("-", flushed each line). Sending never blocks the pose
// loop: a datagram that cannot go is counted, not retried.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

namespace vantage {

class PoseOutput {
 public:
  // Throws LiveSourceError for a spec that is neither "-" nor udp://IPV4:PORT.
  explicit PoseOutput(const std::string& spec);
  ~PoseOutput();
  PoseOutput(const PoseOutput&) = delete;
  PoseOutput& operator=(const PoseOutput&) = delete;

  // One line, without its '\n'.
  void send(const std::string& line);
  const std::string& name() const { return name_; }
  int64_t sent() const { return sent_; }
  int64_t failed() const { return failed_; }
  std::string lastError() const { return lastError_; }

 private:
  std::string name_;
  int fd_ = -1;  // the UDP socket; -1 for stdout
  struct Address;
  std::unique_ptr<Address> to_;
  std::string buffer_;
  int64_t sent_ = 0, failed_ = 0;
  std::string lastError_;
};

}  // namespace vantage
