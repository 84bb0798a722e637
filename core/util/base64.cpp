#include "core/util/base64.h"

#include <array>

namespace vantage {
namespace {

constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

// Value of each character in the alphabet, -1 for any other byte.
std::array<int8_t, 256> decodeTable() {
  std::array<int8_t, 256> t;
  t.fill(-1);
  for (int i = 0; i < 64; ++i) t[static_cast<unsigned char>(kAlphabet[i])] = int8_t(i);
  return t;
}

std::string describeChar(char c) {
  const unsigned char u = static_cast<unsigned char>(c);
  if (u >= 0x21 && u < 0x7f) return std::string("'") + c + "'";
  static const char* kDigits = "0123456789abcdef";
  return std::string("byte 0x") + kDigits[u >> 4] + kDigits[u & 15];
}

}  // namespace

std::string base64Encode(const void* data, size_t size) {
  const uint8_t* p = static_cast<const uint8_t*>(data);
  std::string out;
  out.reserve(base64EncodedSize(size));
  size_t i = 0;
  for (; i + 3 <= size; i += 3) {
    const uint32_t v = (uint32_t(p[i]) << 16) | (uint32_t(p[i + 1]) << 8) | p[i + 2];
    out += kAlphabet[v >> 18];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (size - i == 1) {
    const uint32_t v = uint32_t(p[i]) << 16;
    out += kAlphabet[v >> 18];
    out += kAlphabet[(v >> 12) & 63];
    out += "==";
  } else if (size - i == 2) {
    const uint32_t v = (uint32_t(p[i]) << 16) | (uint32_t(p[i + 1]) << 8);
    out += kAlphabet[v >> 18];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

std::string base64Encode(const std::vector<uint8_t>& bytes) {
  return base64Encode(bytes.data(), bytes.size());
}

std::optional<std::vector<uint8_t>> base64Decode(std::string_view text, std::string* why) {
  static const std::array<int8_t, 256> table = decodeTable();
  auto fail = [&](std::string message) -> std::optional<std::vector<uint8_t>> {
    if (why) *why = std::move(message);
    return std::nullopt;
  };
  if (text.size() % 4 != 0) {
    return fail("length " + std::to_string(text.size()) + " is not a multiple of 4");
  }
  size_t padding = 0;
  if (!text.empty() && text.back() == '=') padding = text[text.size() - 2] == '=' ? 2 : 1;
  const size_t dataChars = text.size() - padding;
  std::vector<uint8_t> out;
  out.reserve(text.size() / 4 * 3);
  uint32_t acc = 0;
  int accChars = 0;
  for (size_t i = 0; i < dataChars; ++i) {
    const int8_t v = table[static_cast<unsigned char>(text[i])];
    if (v < 0) {
      if (text[i] == '=') return fail("'=' before the end at offset " + std::to_string(i));
      return fail("invalid character " + describeChar(text[i]) + " at offset " + std::to_string(i));
    }
    acc = (acc << 6) | uint32_t(v);
    if (++accChars == 4) {
      out.push_back(uint8_t(acc >> 16));
      out.push_back(uint8_t(acc >> 8));
      out.push_back(uint8_t(acc));
      acc = 0;
      accChars = 0;
    }
  }
  // The last group: 2 characters carry 1 byte (4 spare bits), 3 carry 2 (2 spare bits).
  if (accChars == 2) {
    if (acc & 0xf) return fail("non-zero unused bits at offset " + std::to_string(dataChars - 1));
    out.push_back(uint8_t(acc >> 4));
  } else if (accChars == 3) {
    if (acc & 0x3) return fail("non-zero unused bits at offset " + std::to_string(dataChars - 1));
    out.push_back(uint8_t(acc >> 10));
    out.push_back(uint8_t(acc >> 2));
  }
  return out;
}

}  // namespace vantage
