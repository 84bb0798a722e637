#include "core/authoring/remembered_folders.h"

#include <gtest/gtest.h>

#include "tests/core/recording_fixture.h"

namespace vantage {
namespace {

TEST(RememberedFolders, EachUseKeepsItsFolderAcrossRuns) {
  test::TempDir dir;
  const std::string store = (dir / "state" / "vantage" / "browse-folders.txt").string();
  {
    RememberedFolders f(store);
    EXPECT_EQ(f.folderFor("panorama"), "");
    f.remember("panorama", (dir / "images").string());
    f.remember("model", (dir / "models" / ".." / "models").string());
    EXPECT_TRUE(f.lastProblem().empty()) << f.lastProblem();
  }
  RememberedFolders again(store);
  EXPECT_EQ(again.folderFor("panorama"), (dir / "images").string());
  EXPECT_EQ(again.folderFor("model"), (dir / "models").string());  // normalised
  again.remember("panorama", (dir / "other").string());
  EXPECT_EQ(RememberedFolders(store).folderFor("panorama"), (dir / "other").string());

  // What a hand-edited or foreign file holds that is not a use and a folder is skipped.
  test::writeText(store, "no tab here\n\tempty use\nrecording\t/data/rec\n");
  EXPECT_EQ(RememberedFolders(store).folderFor("recording"), "/data/rec");
}

TEST(RememberedFolders, DefaultStoreLivesWithTheRecentFiles) {
  test::TempDir dir;
  ::setenv("XDG_STATE_HOME", (dir / "xdg").c_str(), 1);
  EXPECT_EQ(RememberedFolders::defaultStorePath(),
            (dir / "xdg" / "vantage" / "browse-folders.txt").string());
  RememberedFolders memory("");
  memory.remember("open", "/tmp");
  EXPECT_EQ(memory.folderFor("open"), "/tmp");
}

}  // namespace
}  // namespace vantage
