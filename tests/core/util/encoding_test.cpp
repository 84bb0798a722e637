// SHA-256 and base64, the encodings of the site file's templates and integrity fields.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "core/util/base64.h"
#include "core/util/sha256.h"

namespace vantage {
namespace {

TEST(Sha256, Fips180Vectors) {
  // FIPS 180-2 appendix B and the empty message.
  EXPECT_EQ(sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(sha256Hex("abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmno"
                      "ijklmnopjklmnopqklmnopqrlmnopqrsmnopqrstnopqrstu"),
            "cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1");
  EXPECT_EQ(sha256Hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, PaddingBoundaries) {
  // Lengths around the 55/56/64-byte padding boundaries, checked against Python's hashlib.
  EXPECT_EQ(sha256Hex(std::string(55, 'a')),
            "9f4390f8d30c2dd92ec9f095b65e2b9ae9b0a925a5258e241c9f1e910f734318");
  EXPECT_EQ(sha256Hex(std::string(56, 'a')),
            "b35439a4ac6f0948b6d6f9e3c6af0f5f590ce20f1bde7090ef7970686ec6738a");
  EXPECT_EQ(sha256Hex(std::string(64, 'a')),
            "ffe054fe7ae0cb6dc65c3af9b61d5209f439851db43d0ba5997337df154668eb");
}

TEST(Sha256, IncrementalEqualsOneShot) {
  std::mt19937 rng(7);
  std::string data(5000, '\0');
  for (char& c : data) c = static_cast<char>(rng());
  const std::string whole = sha256Hex(data);
  for (int trial = 0; trial < 50; ++trial) {
    Sha256 h;
    size_t at = 0;
    while (at < data.size()) {
      const size_t n = std::min<size_t>(rng() % 130, data.size() - at);
      h.update(data.data() + at, n);
      at += n;
    }
    EXPECT_EQ(toHex(h.digest()), whole);
  }
}

TEST(Sha256, FileAndHexForm) {
  const std::string path = ::testing::TempDir() + "sha256_test.bin";
  std::ofstream(path, std::ios::binary) << "abc";
  EXPECT_EQ(sha256FileHex(path).value_or(""),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  std::string why;
  EXPECT_FALSE(sha256FileHex(path + ".missing", &why));
  EXPECT_NE(why.find("cannot open"), std::string::npos);
  std::remove(path.c_str());

  EXPECT_TRUE(isSha256Hex(sha256Hex("x")));
  EXPECT_FALSE(isSha256Hex(std::string(63, 'a')));
  EXPECT_FALSE(isSha256Hex(std::string(64, 'A')));  // lower case only
  EXPECT_FALSE(isSha256Hex(std::string(64, 'g')));
}

TEST(Base64, Rfc4648Vectors) {
  const std::vector<std::pair<std::string, std::string>> vectors = {{"", ""},
                                                                    {"f", "Zg=="},
                                                                    {"fo", "Zm8="},
                                                                    {"foo", "Zm9v"},
                                                                    {"foob", "Zm9vYg=="},
                                                                    {"fooba", "Zm9vYmE="},
                                                                    {"foobar", "Zm9vYmFy"}};
  for (const auto& [plain, encoded] : vectors) {
    EXPECT_EQ(base64Encode(plain.data(), plain.size()), encoded);
    const auto decoded = base64Decode(encoded);
    ASSERT_TRUE(decoded) << encoded;
    EXPECT_EQ(std::string(decoded->begin(), decoded->end()), plain);
  }
}

TEST(Base64, RoundTripsEveryLength) {
  std::mt19937 rng(3);
  for (size_t n = 0; n < 300; ++n) {
    std::vector<uint8_t> bytes(n);
    for (uint8_t& b : bytes) b = static_cast<uint8_t>(rng());
    const std::string text = base64Encode(bytes);
    EXPECT_EQ(text.size(), base64EncodedSize(n));
    EXPECT_LE(n, base64MaxDecodedSize(text.size()));
    const auto back = base64Decode(text);
    ASSERT_TRUE(back) << n;
    EXPECT_EQ(*back, bytes);
  }
}

TEST(Base64, RefusesInvalidInput) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"Zg=", "length 3 is not a multiple of 4"},
      {"Zg==Zg==", "'=' before the end at offset 2"},
      {"Zm9v\nZg==", "length 9 is not a multiple of 4"},
      {"Zm9v Zg=", "invalid character byte 0x20 at offset 4"},
      {"Zm9-", "invalid character '-' at offset 3"},  // the URL alphabet is not accepted
      {"Zm9_", "invalid character '_' at offset 3"},
      {"Zh==", "non-zero unused bits at offset 1"},  // "Zg==" is the one encoding of "f"
      {"Zm9=", "non-zero unused bits at offset 2"},
      {"====", "'=' before the end at offset 0"},
      {"Z===", "'=' before the end at offset 1"},
      {"Zm=v", "'=' before the end at offset 2"},
      {std::string("Zm9\0", 4), "invalid character byte 0x00 at offset 3"},
      {"Zm9\xc3", "invalid character byte 0xc3 at offset 3"},
  };
  for (const auto& [text, message] : cases) {
    std::string why;
    EXPECT_FALSE(base64Decode(text, &why)) << text;
    EXPECT_EQ(why, message) << text;
  }
}

}  // namespace
}  // namespace vantage
