#include "core/io/serial_sensor_reader.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <mutex>

#include "core/io/sensor_intake.h"
#include "core/io/stream_clock.h"

namespace vantage {
namespace {

// The termios constant of a baud rate; 0 when there is none.
speed_t baudConstant(int baud) {
  switch (baud) {
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    case 460800:
      return B460800;
    case 921600:
      return B921600;
    case 1000000:
      return B1000000;
    case 2000000:
      return B2000000;
    case 3000000:
      return B3000000;
    case 4000000:
      return B4000000;
    default:
      return 0;
  }
}

}  // namespace

struct SerialSensorReader::Impl {
  explicit Impl(const SensorLineLayout& layout) : intake(layout) {}
  std::string path;
  int baud = 0;
  int fd = -1;
  SensorIntake intake;
  std::string partial;    // bytes of the line being received
  bool overlong = false;  // the current line passed kSerialMaxLineBytes: skip to its end
  size_t lineNo = 0;      // lines since open, for messages
  bool hungUp = false;    // poll() saw the other end go
  mutable std::mutex failureMutex;
  std::string failure;

  void fail(std::string why) {
    std::lock_guard<std::mutex> lock(failureMutex);
    if (failure.empty()) failure = std::move(why);
  }
};

SerialSensorReader::SerialSensorReader(const std::string& path, int baud,
                                       const SensorLineLayout& layout)
    : impl_(std::make_unique<Impl>(layout)) {
  impl_->path = path;
  impl_->baud = baud;
  const std::string name = "serial port '" + path + "'";  // the operator's own string, in full
  const speed_t speed = baudConstant(baud);
  if (speed == 0) {
    throw LiveSourceError(name + ": baud rate " + std::to_string(baud) +
                          " is not one of 9600, 19200, 38400, 57600, 115200, 230400, 460800, "
                          "921600, 1000000, 2000000, 3000000, 4000000");
  }
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    throw LiveSourceError("cannot open " + name + ": " + std::strerror(errno));
  }
  if (!S_ISCHR(st.st_mode)) {
    throw LiveSourceError("cannot open " + name +
                          ": not a character device (a serial port is "
                          "/dev/ttyUSB0, /dev/ttyACM0, ...)");
  }
  // Non-blocking: opening must not wait for a modem's carrier, reading never blocks.
  impl_->fd = ::open(path.c_str(), O_RDONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (impl_->fd < 0) throw LiveSourceError("cannot open " + name + ": " + std::strerror(errno));
  termios tio{};
  if (!::isatty(impl_->fd) || ::tcgetattr(impl_->fd, &tio) != 0) {
    ::close(impl_->fd);
    throw LiveSourceError("cannot open " + name + ": not a terminal device");
  }
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | CRTSCTS);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  ::cfsetispeed(&tio, speed);
  ::cfsetospeed(&tio, speed);
  if (::tcsetattr(impl_->fd, TCSANOW, &tio) != 0) {
    const int err = errno;
    ::close(impl_->fd);
    throw LiveSourceError("cannot set up " + name + " at " + std::to_string(baud) +
                          " baud: " + std::strerror(err));
  }
}

SerialSensorReader::~SerialSensorReader() {
  if (impl_ && impl_->fd >= 0) ::close(impl_->fd);
}

std::string SerialSensorReader::name() const {
  return "serial:" + impl_->path + " at " + std::to_string(impl_->baud) + " baud";
}

bool SerialSensorReader::wait(int timeoutMs) {
  pollfd p{impl_->fd, POLLIN, 0};
  const int n = ::poll(&p, 1, timeoutMs);
  // Bytes may still be waiting; poll() reads them before it reports the hang-up.
  if (n > 0 && (p.revents & (POLLHUP | POLLERR | POLLNVAL))) impl_->hungUp = true;
  return n > 0;
}

std::vector<SensorSample> SerialSensorReader::poll() {
  std::vector<SensorSample> out;
  char buffer[4096];
  const std::string from = impl_->path;
  // Bounded, so that a device streaming faster than this is read cannot hold the caller.
  for (int reads = 0; reads < 256; ++reads) {
    const ssize_t n = ::read(impl_->fd, buffer, sizeof buffer);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno != EAGAIN && errno != EWOULDBLOCK)
        impl_->fail(name() + ": reading failed: " + std::strerror(errno) + " (unplugged?)");
      else if (impl_->hungUp)
        impl_->fail(name() + ": the device hung up (unplugged?)");
      break;
    }
    if (n == 0) {  // nothing more for now (raw mode, VMIN 0), or ever after a hang-up
      if (impl_->hungUp) impl_->fail(name() + ": the device hung up (unplugged?)");
      break;
    }
    const int64_t nowNs = sensorStreamClockNs();
    for (ssize_t i = 0; i < n; ++i) {
      const char c = buffer[i];
      if (c != '\n') {
        if (impl_->overlong) continue;
        if (impl_->partial.size() >= kSerialMaxLineBytes) {
          impl_->overlong = true;
          impl_->partial.clear();
          continue;
        }
        impl_->partial += c;
        continue;
      }
      ++impl_->lineNo;
      if (impl_->overlong) {
        impl_->overlong = false;
        impl_->intake.refuse(from, impl_->lineNo,
                             "longer than " + std::to_string(kSerialMaxLineBytes) +
                                 " bytes (is the baud rate right?)");
        continue;
      }
      if (std::optional<SensorSample> s =
              impl_->intake.take(impl_->partial, from, impl_->lineNo, nowNs))
        out.push_back(*s);
      impl_->partial.clear();
    }
  }
  return out;
}

SensorInputCounts SerialSensorReader::counts() const { return impl_->intake.counts(); }

std::string SerialSensorReader::failure() const {
  std::lock_guard<std::mutex> lock(impl_->failureMutex);
  return impl_->failure;
}

}  // namespace vantage
