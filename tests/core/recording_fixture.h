// Temporary folders and small file edits for the recording and importer tests.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace vantage::test {

namespace fs = std::filesystem;

// A fresh folder under the system temp dir, named after the running test; removed at the end.
class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = "vantage-test-" + std::to_string(::getpid()) + "-" +
                       std::to_string(counter++) + "-" + (info ? info->name() : "none");
    for (char& c : name)
      if (c == '/') c = '_';
    path_ = fs::temp_directory_path() / name;
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const fs::path& path() const { return path_; }
  fs::path operator/(const std::string& rel) const { return path_ / rel; }

 private:
  fs::path path_;
};

inline std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void writeText(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
}

// Lines without their '\n'; a final line without '\n' is kept.
inline std::vector<std::string> readLines(const fs::path& p) {
  std::vector<std::string> lines;
  std::istringstream in(readText(p));
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

inline void writeLines(const fs::path& p, const std::vector<std::string>& lines) {
  std::string text;
  for (const std::string& l : lines) text += l + "\n";
  writeText(p, text);
}

// Replaces field col (0-based) of line lineNo (1-based, as in error messages) of a CSV file.
inline void setCsvField(const fs::path& p, size_t lineNo, size_t col, const std::string& value) {
  std::vector<std::string> lines = readLines(p);
  ASSERT_LT(lineNo - 1, lines.size());
  std::vector<std::string> fields;
  std::stringstream ss(lines[lineNo - 1]);
  std::string f;
  while (std::getline(ss, f, ',')) fields.push_back(f);
  ASSERT_LT(col, fields.size());
  fields[col] = value;
  std::string joined;
  for (size_t i = 0; i < fields.size(); ++i) joined += (i ? "," : "") + fields[i];
  lines[lineNo - 1] = joined;
  writeLines(p, lines);
}

// Field col of line lineNo of a CSV file.
inline std::string csvField(const fs::path& p, size_t lineNo, size_t col) {
  const std::vector<std::string> lines = readLines(p);
  std::stringstream ss(lines.at(lineNo - 1));
  std::string f;
  for (size_t i = 0; i <= col; ++i) std::getline(ss, f, ',');
  return f;
}

}  // namespace vantage::test
