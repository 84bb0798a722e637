#include "core/util/image_header.h"

#include <algorithm>
#include <cstring>

#include "core/util/bounded_file.h"

namespace vantage {

namespace {

uint32_t be16(std::string_view b, size_t at) {
  return (uint32_t(uint8_t(b[at])) << 8) | uint32_t(uint8_t(b[at + 1]));
}
uint32_t be32(std::string_view b, size_t at) { return (be16(b, at) << 16) | be16(b, at + 2); }
int32_t le32(std::string_view b, size_t at) {
  uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | uint8_t(b[at + static_cast<size_t>(i)]);
  int32_t s;
  std::memcpy(&s, &v, sizeof s);
  return s;
}

std::optional<ImageHeader> fail(std::string* why, const std::string& reason) {
  if (why) *why = reason;
  return std::nullopt;
}

// PNG spec 11.2.2: the signature, then IHDR (length 13) first.
std::optional<ImageHeader> readPng(std::string_view b, std::string* why) {
  if (b.size() < 33) return fail(why, "PNG header cut short");
  if (be32(b, 8) != 13 || b.substr(12, 4) != "IHDR")
    return fail(why, "PNG without an IHDR chunk first");
  ImageHeader h;
  h.format = ImageFormat::kPng;
  h.width = be32(b, 16);
  h.height = be32(b, 20);
  h.bitDepth = uint8_t(b[24]);
  h.pngColourType = uint8_t(b[25]);
  switch (uint8_t(b[25])) {
    case 0:
      h.channels = 1;
      break;
    case 2:
      h.channels = 3;
      break;
    case 3:
      h.channels = 3;
      break;  // palette: decoded as colour
    case 4:
      h.channels = 2;
      break;
    case 6:
      h.channels = 4;
      break;
    default:
      return fail(why, "PNG colour type " + std::to_string(uint8_t(b[25])) + " is invalid");
  }
  return h;
}

// JPEG: markers from SOI; the first start-of-frame segment (SOF0-SOF15 but DHT, JPG and
// DAC, which share the range) holds precision, height, width and the component count.
std::optional<ImageHeader> readJpeg(std::string_view b, std::string* why) {
  size_t at = 2;
  while (at + 2 <= b.size()) {
    if (uint8_t(b[at]) != 0xFF) return fail(why, "JPEG segment without a marker");
    const uint8_t marker = uint8_t(b[at + 1]);
    if (marker == 0xFF) {  // fill byte
      ++at;
      continue;
    }
    if (marker == 0xD8 || marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) {
      at += 2;  // markers without a length
      continue;
    }
    if (marker == 0xD9 || marker == 0xDA) return fail(why, "JPEG without a frame header");
    if (at + 4 > b.size()) break;
    const size_t length = be16(b, at + 2);
    if (length < 2) return fail(why, "JPEG segment of length " + std::to_string(length));
    const bool frame =
        marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (frame) {
      if (length < 8 || at + 2 + 8 > b.size()) return fail(why, "JPEG frame header cut short");
      ImageHeader h;
      h.format = ImageFormat::kJpeg;
      h.bitDepth = uint8_t(b[at + 4]);
      h.height = be16(b, at + 5);
      h.width = be16(b, at + 7);
      h.channels = uint8_t(b[at + 9]);
      if (h.channels == 4) h.channels = 3;  // CMYK / YCCK: decoded as colour
      if (h.channels != 1 && h.channels != 3)
        return fail(why, "JPEG with " + std::to_string(h.channels) + " components");
      if (h.height == 0) return fail(why, "JPEG with its height in a later DNL segment");
      return h;
    }
    at += 2 + length;
  }
  return fail(why,
              "JPEG frame header not found in the first " + std::to_string(b.size()) + " bytes");
}

// OpenEXR 2 header: magic, version, then attributes (name, type, int32 size, value) up to
// an empty name; the image's size is its dataWindow (box2i), its channels the chlist.
std::optional<ImageHeader> readOpenExr(std::string_view b, std::string* why) {
  size_t at = 8;
  auto cString = [&](std::string& out) {
    const size_t end = b.find('\0', at);
    if (end == std::string_view::npos || end - at > 255) return false;
    out.assign(b.substr(at, end - at));
    at = end + 1;
    return true;
  };
  ImageHeader h;
  h.format = ImageFormat::kOpenExr;
  bool haveWindow = false;
  for (;;) {
    std::string name, type;
    if (!cString(name)) return fail(why, "OpenEXR header cut short or malformed");
    if (name.empty()) break;
    if (!cString(type) || at + 4 > b.size())
      return fail(why, "OpenEXR attribute '" + name + "' cut short");
    const int32_t size = le32(b, at);
    at += 4;
    if (size < 0 || static_cast<size_t>(size) > b.size() - at)
      return fail(why, "OpenEXR attribute '" + name + "' cut short");
    const std::string_view value = b.substr(at, static_cast<size_t>(size));
    at += static_cast<size_t>(size);
    if (name == "dataWindow" && type == "box2i" && value.size() == 16) {
      const int64_t xMin = le32(value, 0), yMin = le32(value, 4);
      const int64_t xMax = le32(value, 8), yMax = le32(value, 12);
      h.width = xMax - xMin + 1;
      h.height = yMax - yMin + 1;
      haveWindow = true;
    } else if (name == "channels" && type == "chlist") {
      // Each channel: name, int32 pixel type (0 uint, 1 half, 2 float), 12 more bytes.
      size_t c = 0;
      while (c < value.size() && value[c] != '\0') {
        const size_t end = value.find('\0', c);
        if (end == std::string_view::npos || end + 17 > value.size())
          return fail(why, "OpenEXR channel list malformed");
        const int32_t pixelType = le32(value, end + 1);
        h.bitDepth = std::max(h.bitDepth, pixelType == 1 ? 16 : 32);
        ++h.channels;
        c = end + 17;
      }
    }
  }
  if (!haveWindow) return fail(why, "OpenEXR header without a dataWindow");
  if (h.width <= 0 || h.height <= 0) return fail(why, "OpenEXR dataWindow is empty or inverted");
  if (h.channels == 0) return fail(why, "OpenEXR header without channels");
  h.channels = std::min(h.channels, 4);
  return h;
}

}  // namespace

const char* imageFormatName(ImageFormat format) {
  switch (format) {
    case ImageFormat::kPng:
      return "PNG";
    case ImageFormat::kJpeg:
      return "JPEG";
    case ImageFormat::kOpenExr:
      return "OpenEXR";
  }
  return "image";
}

std::string describeImage(const ImageHeader& h) {
  static const char* const kChannels[] = {"", "grey", "grey + alpha", "colour", "colour + alpha"};
  const int c = h.channels >= 1 && h.channels <= 4 ? h.channels : 0;
  return std::string(imageFormatName(h.format)) + " " + std::to_string(h.width) + "x" +
         std::to_string(h.height) + ", " + std::to_string(h.bitDepth) + "-bit " + kChannels[c];
}

std::optional<ImageHeader> readImageHeader(std::string_view bytes, std::string* why) {
  static const char kPng[8] = {'\x89', 'P', 'N', 'G', '\r', '\n', '\x1a', '\n'};
  if (bytes.size() >= 8 && bytes.compare(0, 8, std::string_view(kPng, 8)) == 0)
    return readPng(bytes, why);
  if (bytes.size() >= 3 && uint8_t(bytes[0]) == 0xFF && uint8_t(bytes[1]) == 0xD8 &&
      uint8_t(bytes[2]) == 0xFF)
    return readJpeg(bytes, why);
  if (bytes.size() >= 8 && bytes.compare(0, 4, "\x76\x2f\x31\x01") == 0)
    return readOpenExr(bytes, why);
  return fail(why, "not a PNG, JPEG or OpenEXR image (unrecognised signature)");
}

std::optional<ImageHeader> readImageFileHeader(const std::string& path, size_t maxFileBytes,
                                               std::string* why) {
  return readImageHeader(readFilePrefix(path, maxFileBytes, kImageHeaderPrefixBytes), why);
}

}  // namespace vantage
