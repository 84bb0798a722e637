#include "core/util/atomic_file.h"

#include <dirent.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

namespace vantage {
namespace {

std::string readAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

bool exists(const std::string& path) {
  struct stat st {};
  return ::lstat(path.c_str(), &st) == 0;
}

std::vector<std::string> listDir(const std::string& dir) {
  std::vector<std::string> names;
  if (DIR* d = ::opendir(dir.c_str())) {
    while (const dirent* e = ::readdir(d)) {
      const std::string n = e->d_name;
      if (n != "." && n != "..") names.push_back(n);
    }
    ::closedir(d);
  }
  std::sort(names.begin(), names.end());
  return names;
}

class AtomicFile : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = ::testing::TempDir() + "atomic_file_XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override {
    for (const std::string& n : listDir(dir_)) ::unlink((dir_ + "/" + n).c_str());
    ::rmdir(dir_.c_str());
  }
  std::string dir_;
};

TEST_F(AtomicFile, WritesANewFileWithTheUmaskMode) {
  const std::string path = dir_ + "/a.json";
  writeFileAtomic(path, "hello");
  EXPECT_EQ(readAll(path), "hello");
  EXPECT_FALSE(exists(path + ".bak"));  // nothing was replaced
  const mode_t mask = ::umask(0);
  ::umask(mask);
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0666 & ~mask);
  EXPECT_EQ(listDir(dir_), std::vector<std::string>{"a.json"});
}

TEST_F(AtomicFile, ReplacesAndKeepsTheOldFileAsBackup) {
  const std::string path = dir_ + "/a.json";
  writeFileAtomic(path, "one");
  ASSERT_EQ(::chmod(path.c_str(), 0640), 0);
  writeFileAtomic(path, "two");
  EXPECT_EQ(readAll(path), "two");
  EXPECT_EQ(readAll(path + ".bak"), "one");
  writeFileAtomic(path, "three");
  EXPECT_EQ(readAll(path), "three");
  EXPECT_EQ(readAll(backupPathFor(path)), "two");
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0640u);  // a replaced file keeps its mode
  // No temporary files are left behind.
  EXPECT_EQ(listDir(dir_), (std::vector<std::string>{"a.json", "a.json.bak"}));

  AtomicWriteOptions noBackup;
  noBackup.keepBackup = false;
  writeFileAtomic(path, "four", noBackup);
  EXPECT_EQ(readAll(path), "four");
  EXPECT_EQ(readAll(path + ".bak"), "two");
}

TEST_F(AtomicFile, ReportsProgressInChunks) {
  const std::string path = dir_ + "/big.bin";
  const std::string data(10000, 'x');
  AtomicWriteOptions o;
  o.chunkBytes = 4096;
  std::vector<size_t> seen;
  o.onProgress = [&](size_t written, size_t total) {
    EXPECT_EQ(total, data.size());
    seen.push_back(written);
  };
  writeFileAtomic(path, data, o);
  EXPECT_EQ(seen, (std::vector<size_t>{4096, 8192, 10000}));
  EXPECT_EQ(readAll(path), data);
}

TEST_F(AtomicFile, AFailedWriteLeavesTheTargetAlone) {
  const std::string path = dir_ + "/a.json";
  writeFileAtomic(path, "old");
  AtomicWriteOptions o;
  o.chunkBytes = 2;
  o.onProgress = [](size_t written, size_t) {
    if (written >= 4) throw std::runtime_error("disk on fire");
  };
  EXPECT_THROW(writeFileAtomic(path, "new contents", o), std::runtime_error);
  EXPECT_EQ(readAll(path), "old");
  EXPECT_EQ(listDir(dir_), std::vector<std::string>{"a.json"});  // the temporary is gone
}

TEST_F(AtomicFile, ErrorsNameTheFile) {
  try {
    writeFileAtomic(dir_ + "/no/such/folder/a.json", "x");
    FAIL() << "expected std::system_error";
  } catch (const std::system_error& e) {
    EXPECT_EQ(e.code().value(), ENOENT);
    EXPECT_NE(std::string(e.what()).find("no/such/folder"), std::string::npos) << e.what();
  }
  ASSERT_EQ(::mkdir((dir_ + "/sub").c_str(), 0755), 0);
  EXPECT_THROW(writeFileAtomic(dir_ + "/sub", "x"), std::system_error);
  ::rmdir((dir_ + "/sub").c_str());
}

TEST_F(AtomicFile, ReplacesASymbolicLinkItself) {
  const std::string target = dir_ + "/real.json";
  const std::string link = dir_ + "/link.json";
  writeFileAtomic(target, "real");
  ASSERT_EQ(::symlink(target.c_str(), link.c_str()), 0);
  writeFileAtomic(link, "via link");
  EXPECT_EQ(readAll(link), "via link");
  EXPECT_EQ(readAll(target), "real");
  struct stat st {};
  ASSERT_EQ(::lstat(link.c_str(), &st), 0);
  EXPECT_TRUE(S_ISREG(st.st_mode));
}

}  // namespace
}  // namespace vantage
