#include "core/util/folder_listing.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "tests/core/recording_fixture.h"

namespace vantage {
namespace {

std::vector<std::string> names(const FolderListing& l) {
  std::vector<std::string> out;
  for (const FolderEntry& e : l.entries) out.push_back((e.isFolder ? "/" : "") + e.name);
  return out;
}

TEST(FolderListing, FoldersFirstThenTheWantedFilesSortedByName) {
  test::TempDir dir;
  test::writeText(dir / "b.GLTF", "x");
  test::writeText(dir / "a.glb", "xyz");
  test::writeText(dir / "c.png", "x");
  test::writeText(dir / ".hidden.gltf", "x");
  std::filesystem::create_directories(dir / "Zeta");
  std::filesystem::create_directories(dir / "alpha");
  std::filesystem::create_directories(dir / ".git");
  std::filesystem::create_symlink(dir / "alpha", dir / "link-to-alpha");

  const FolderListing l = listFolder(dir.path().string() + "/", {".gltf", ".glb"});
  EXPECT_EQ(l.folder, dir.path().string());
  EXPECT_TRUE(l.problem.empty()) << l.problem;
  EXPECT_EQ(names(l),
            (std::vector<std::string>{"/alpha", "/link-to-alpha", "/Zeta", "a.glb", "b.GLTF"}));
  EXPECT_EQ(l.entries[3].sizeBytes, 3u);
  EXPECT_EQ(names(listFolder(dir.path().string(), {})).size(), 6u);  // every file
}

TEST(FolderListing, AFolderThatCannotBeReadSaysWhy) {
  test::TempDir dir;
  const FolderListing l = listFolder((dir / "none").string(), {});
  EXPECT_TRUE(l.entries.empty());
  EXPECT_NE(l.problem.find((dir / "none").string() + ": "), std::string::npos) << l.problem;
  for (int i = 0; i < 5; ++i) test::writeText(dir / ("f" + std::to_string(i)), "x");
  const FolderListing cut = listFolder(dir.path().string(), {}, 3);
  EXPECT_EQ(cut.entries.size(), 3u);
  EXPECT_EQ(cut.problem, "more than 3 entries: only the first shown");
}

TEST(FolderListing, ExtensionsMatchCaseInsensitively) {
  EXPECT_TRUE(hasExtension("Court.EXR", {".exr"}));
  EXPECT_TRUE(hasExtension("data.tar.gz", {".tar.gz"}));
  EXPECT_FALSE(hasExtension(".exr", {".exr"}));
  EXPECT_FALSE(hasExtension("model.gltf.bak", {".gltf"}));
  EXPECT_TRUE(hasExtension("anything", {}));
}

}  // namespace
}  // namespace vantage
