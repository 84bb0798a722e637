#include "core/util/file_lock.h"

#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>
#include <thread>

#include "tests/core/recording_fixture.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;
using test::TempDir;
using ::testing::HasSubstr;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

TEST(FileLock, ASecondWriterWaitsThenRefusesNamingTheHolder) {
  TempDir tmp;
  const std::string site = (tmp / "site.json").string();
  std::optional<FileLock> first(std::in_place, site, milliseconds(0));
  EXPECT_EQ(first->lockPath(), site + ".lock");
  EXPECT_EQ(test::readText(site + ".lock"), std::to_string(::getpid()) + "\n");

  // A second open file description (what another process would have) is kept out.
  const auto start = Clock::now();
  try {
    FileLock second(site, milliseconds(150));
    FAIL() << "locked twice";
  } catch (const FileLockError& e) {
    EXPECT_EQ(std::string(e.what()), site + " is being written by another process (pid " +
                                         std::to_string(::getpid()) + ", holding " + site +
                                         ".lock); try again when it has finished");
  }
  const auto waited = Clock::now() - start;
  EXPECT_GE(waited, milliseconds(150));
  EXPECT_LT(waited, milliseconds(1000));
  EXPECT_FALSE(fs::exists(site));  // nothing but the lock file written

  first.reset();
  const auto again = Clock::now();
  FileLock second(site, milliseconds(0));
  EXPECT_LT(Clock::now() - again, milliseconds(100));
}

TEST(FileLock, AWaitingWriterGetsTheLockWhenTheHolderLetsGo) {
  TempDir tmp;
  const std::string site = (tmp / "site.json").string();
  std::optional<FileLock> holder(std::in_place, site, milliseconds(0));
  std::thread release([&] {
    std::this_thread::sleep_for(milliseconds(100));
    holder.reset();
  });
  const auto start = Clock::now();
  FileLock waiter(site, milliseconds(2000));
  const auto waited = Clock::now() - start;
  release.join();
  EXPECT_GE(waited, milliseconds(80));
  EXPECT_LT(waited, milliseconds(1000));
}

TEST(FileLock, AnotherProcessHoldingItKeepsThisOneOut) {
  TempDir tmp;
  const std::string site = (tmp / "site.json").string();
  const std::string lockPath = site + ".lock";
  int ready[2], done[2];
  ASSERT_EQ(::pipe(ready), 0);
  ASSERT_EQ(::pipe(done), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {  // system calls only between fork and _exit
    const int fd = ::open(lockPath.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0 || ::flock(fd, LOCK_EX) != 0) ::_exit(1);
    char c = 1;
    if (::write(ready[1], &c, 1) != 1) ::_exit(1);
    if (::read(done[0], &c, 1) < 0) ::_exit(1);
    ::_exit(0);
  }
  char c = 0;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  EXPECT_THROW(FileLock(site, milliseconds(100)), FileLockError);
  ASSERT_EQ(::write(done[1], &c, 1), 1);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  FileLock mine(site, milliseconds(0));  // released when the holder exited
  for (int fd : {ready[0], ready[1], done[0], done[1]}) ::close(fd);
}

TEST(FileLock, ASymbolicLinkAsTheLockFileIsNotFollowed) {
  TempDir tmp;
  const std::string site = (tmp / "site.json").string();
  const fs::path elsewhere = tmp / "elsewhere.txt";
  fs::create_symlink(elsewhere, site + ".lock");
  try {
    FileLock lock(site, milliseconds(0));
    FAIL() << "locked through a symbolic link";
  } catch (const FileLockError& e) {
    EXPECT_EQ(std::string(e.what()), "cannot lock " + site + " for writing: cannot open " + site +
                                         ".lock: it is a symbolic link");
  }
  EXPECT_FALSE(fs::exists(elsewhere));
}

}  // namespace
}  // namespace vantage
