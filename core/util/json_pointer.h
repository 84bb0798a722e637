// JSON Pointers (RFC 6901) for messages that say where in a document a problem is:
// "/landmarks/3/template".
#pragma once

#include <string>
#include <string_view>

namespace vantage {

// A reference token with '~' and '/' escaped as "~0" and "~1".
inline std::string escapeToken(std::string_view token) {
  std::string out;
  out.reserve(token.size());
  for (char c : token) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

// The pointer of a member or element below `pointer`.
inline std::string child(const std::string& pointer, std::string_view key) {
  return pointer + "/" + escapeToken(key);
}
inline std::string child(const std::string& pointer, size_t index) {
  return pointer + "/" + std::to_string(index);
}

}  // namespace vantage
