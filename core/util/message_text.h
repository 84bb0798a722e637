// Small helpers for error messages about bad input: quoting what was found, text from files
// made safe to print, and numbers in the shortest text that reads back to the same value.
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

// Printable ASCII copy of text from a file, for messages and terminals: every other byte
// (control characters, escape sequences, UTF-8) as \xNN, cut to maxChars with "...".
inline std::string printable(std::string_view text, size_t maxChars = 80) {
  static const char* kDigits = "0123456789abcdef";
  std::string out;
  for (size_t i = 0; i < text.size(); ++i) {
    if (out.size() >= maxChars) {
      out += "...";
      break;
    }
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      out += "\\x";
      out += kDigits[c >> 4];
      out += kDigits[c & 15];
    }
  }
  return out;
}

// Text from a file in double quotes, made printable (as printable()) and cut short.
inline std::string quote(std::string_view text) { return "\"" + printable(text) + "\""; }

// Text from a file made safe for a terminal: control characters (ESC and its sequences, CR,
// BEL...) as \xNN; printable ASCII and UTF-8 stay as they are.
inline std::string terminalSafe(std::string_view text) {
  static const char* kDigits = "0123456789abcdef";
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f) {
      out += "\\x";
      out += kDigits[c >> 4];
      out += kDigits[c & 15];
    } else {
      out += ch;
    }
  }
  return out;
}

// Text from a file for a window (the tool's messages, labels, titles): as terminalSafe, but
// line ends stay, for messages that list one problem a line.
inline std::string displaySafe(std::string_view text) {
  std::string out;
  size_t from = 0;
  for (size_t nl; (nl = text.find('\n', from)) != std::string_view::npos; from = nl + 1)
    out += terminalSafe(text.substr(from, nl - from)) + "\n";
  return out + terminalSafe(text.substr(from));
}

inline std::string numberText(double v) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace vantage
