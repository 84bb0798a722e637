// Small text helpers shared by the readers of line-based files and streams.
#pragma once

#include <string_view>

namespace vantage {

// s without leading and trailing blanks: spaces, tabs, carriage returns and line feeds.
inline std::string_view trim(std::string_view s) {
  auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  while (!s.empty() && blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && blank(s.back())) s.remove_suffix(1);
  return s;
}

}  // namespace vantage
