#include "core/util/confined_path.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace vantage {
namespace {

namespace fs = std::filesystem;

class ConfinedPath : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = ::testing::TempDir() + "confined_path_XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    root_ = fs::canonical(tmpl);
    folder_ = root_ / "site";
    fs::create_directories(folder_ / "models");
    std::ofstream(folder_ / "models" / "a.gltf") << "{}";
    std::ofstream(root_ / "secret.txt") << "secret";
  }
  void TearDown() override { fs::remove_all(root_); }
  std::optional<std::string> leaves(const std::string& relative) const {
    return pathLeavesFolder(folder_, relative, "the site's folder");
  }
  fs::path root_, folder_;
};

TEST_F(ConfinedPath, PathsInsideStayInside) {
  EXPECT_FALSE(leaves("models/a.gltf"));
  EXPECT_FALSE(leaves("models/not-yet-written.gltf"));
  EXPECT_TRUE(isInsideFolder(folder_, folder_ / "models" / "a.gltf"));
  fs::create_symlink(folder_ / "models" / "a.gltf", folder_ / "inside-link.gltf");
  EXPECT_FALSE(leaves("inside-link.gltf"));
}

TEST_F(ConfinedPath, ParentsAbsolutePathsAndTheFolderItselfLeave) {
  const std::optional<std::string> why = leaves("../secret.txt");
  ASSERT_TRUE(why);
  EXPECT_EQ(*why, "must stay inside the site's folder, but \"../secret.txt\" resolves to \"" +
                      (root_ / "secret.txt").string() + "\"");
  EXPECT_TRUE(leaves("models/../../secret.txt"));
  EXPECT_TRUE(leaves((root_ / "secret.txt").string()));
  EXPECT_FALSE(isInsideFolder(folder_, folder_));
  EXPECT_FALSE(isInsideFolder(folder_, root_ / "site-other" / "x"));  // a prefix is not inside
}

TEST_F(ConfinedPath, SymbolicLinksAreFollowed) {
  fs::create_symlink(root_ / "secret.txt", folder_ / "link.txt");
  EXPECT_TRUE(leaves("link.txt"));
  EXPECT_FALSE(isInsideFolder(folder_, folder_ / "link.txt"));
  fs::create_directory_symlink(root_, folder_ / "up");
  EXPECT_TRUE(leaves("up/secret.txt"));
  // A dangling link could be pointed anywhere later.
  fs::create_symlink(root_ / "nothing-yet", folder_ / "dangling.gltf");
  const std::optional<std::string> why = leaves("dangling.gltf");
  ASSERT_TRUE(why);
  EXPECT_EQ(*why,
            "must stay inside the site's folder, but \"dangling.gltf\" goes through a dangling "
            "symbolic link");
}

}  // namespace
}  // namespace vantage
