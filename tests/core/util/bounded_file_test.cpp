#include "core/util/bounded_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

namespace vantage {
namespace {

namespace fs = std::filesystem;

class BoundedFile : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = ::testing::TempDir() + "bounded_file_XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name, std::ios::binary) << text;
    return (dir_ / name).string();
  }
  // The reason readFileBounded gives, or "(read N bytes)".
  static std::string reasonReading(const std::string& path, size_t maxBytes) {
    try {
      return "(read " + std::to_string(readFileBounded(path, maxBytes).size()) + " bytes)";
    } catch (const FileReadError& e) {
      EXPECT_EQ(e.path(), path);
      EXPECT_EQ(std::string(e.what()), path + ": " + e.reason());
      return e.reason();
    }
  }
  fs::path dir_;
};

TEST_F(BoundedFile, ReadsARegularFileWhole) {
  std::string text(200000, '\0');
  for (size_t i = 0; i < text.size(); ++i) text[i] = static_cast<char>(i * 31 % 251);
  const std::string path = write("data.bin", text);
  EXPECT_EQ(readFileBounded(path, text.size()), text);
  EXPECT_NO_THROW(checkRegularFile(path, text.size()));
  EXPECT_EQ(readFileBounded(write("empty", ""), 10), "");
}

TEST_F(BoundedFile, FollowsASymbolicLinkToARegularFile) {
  const std::string target = write("target.txt", "hello");
  fs::create_symlink(target, dir_ / "link.txt");
  EXPECT_EQ(readFileBounded((dir_ / "link.txt").string(), 100), "hello");
}

TEST_F(BoundedFile, RefusesMoreThanTheLimitBeforeReading) {
  const std::string path = write("big.txt", std::string(1001, 'x'));
  EXPECT_EQ(reasonReading(path, 1000), "the file is 1001 bytes, more than the limit of 1000");
  EXPECT_THROW(checkRegularFile(path, 1000), FileReadError);
  EXPECT_EQ(reasonReading(path, 1001), "(read 1001 bytes)");
}

// A FIFO would block open() and read() forever; a folder and a device are not files either.
TEST_F(BoundedFile, RefusesWhatIsNotARegularFileWithoutBlocking) {
  const std::string fifo = (dir_ / "fifo").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(reasonReading(fifo, 100), "not a regular file");
  EXPECT_THROW(checkRegularFile(fifo, 100), FileReadError);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(2));
  EXPECT_EQ(reasonReading(dir_.string(), 100), "not a regular file");
  EXPECT_EQ(reasonReading("/dev/zero", 100), "not a regular file");
  fs::create_symlink(dir_ / "nowhere", dir_ / "dangling");
  EXPECT_EQ(reasonReading((dir_ / "dangling").string(), 100),
            "cannot open: No such file or directory");
  EXPECT_EQ(reasonReading((dir_ / "missing").string(), 100),
            "cannot open: No such file or directory");
}

}  // namespace
}  // namespace vantage
