// The error of a live input (camera, sensor stream, serial port) that cannot be opened or
// has failed; what() names the device, file, address or port.
#pragma once

#include <stdexcept>

namespace vantage {

class LiveSourceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace vantage
