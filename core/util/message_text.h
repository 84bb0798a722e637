// Small helpers for error messages about bad input: quoting what was found, and numbers
// in the shortest text that reads back to the same value.
#pragma once

#include <charconv>
#include <string>
#include <string_view>

namespace vantage {

// 'text', cut to 60 characters with "..." so a huge field cannot flood a message.
inline std::string inQuotes(std::string_view s) {
  constexpr size_t kMax = 60;
  std::string out = "'";
  out.append(s.substr(0, kMax));
  if (s.size() > kMax) out += "...";
  return out + "'";
}

inline std::string numberText(double v) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace vantage
