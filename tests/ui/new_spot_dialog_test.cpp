// The new-spot dialog and the file browser without a window: Ctrl+N, the fields filled from
// the keyboard as an operator fills them, Enter creates and opens the spot; a problem is
// shown in the dialog instead; an image opened offers a spot from it; File > Open is the
// browser, which takes a typed path.
#include <gtest/gtest.h>
#include <imgui.h>

#include "core/authoring/project_file.h"
#include "core/site/site_file.h"
#include "tests/core/camera_video_fixture.h"
#include "tests/core/recording_fixture.h"
#include "tests/ui/headless_imgui.h"

namespace vantage {
namespace {

using test::click;
using test::HeadlessImGui;
using test::locate;
using test::release;
using test::typeText;

const std::string kCourtyard = std::string(VANTAGE_DATA_DIR) + "/courtyard.exr";

AuthoringSessionOptions options() {
  AuthoringSessionOptions o;
  o.startPaused = true;
  o.recentFilesPath = "";
  o.rememberedFoldersPath = "";
  return o;
}

void press(HeadlessImGui& imgui, ui::VantageUi& ui, AuthoringSession& s, int key,
           bool ctrl = false) {
  imgui.frame(ui, s, key, false, ctrl);
  release(imgui, ui, s);
}

// Whether the dialogs' popup `name` (opened at the top level) is open, asked in a frame of
// its own: a popup not drawn for a frame closes.
bool popupOpen(ui::VantageUi& ui, AuthoringSession& s, const char* name) {
  ImGui::NewFrame();
  ui.draw(s, nullptr);
  const bool open = ImGui::IsPopupOpen(name);
  ImGui::Render();
  return open;
}

// Ctrl+N, as the operator opens the dialog, and its first frames.
void openNewSpotDialog(HeadlessImGui& imgui, ui::VantageUi& ui, AuthoringSession& s) {
  imgui.frame(ui, s);
  press(imgui, ui, s, ui::keys::letter('N'), /*ctrl=*/true);
  for (int i = 0; i < 3; ++i) imgui.frame(ui, s);
}

TEST(NewSpotDialog, KeyboardFillsTheDialogAndEnterCreatesTheSpot) {
  test::TempDir dir;
  AuthoringSession s(options());
  HeadlessImGui imgui;
  ui::VantageUi ui;
  openNewSpotDialog(imgui, ui, s);
  EXPECT_TRUE(popupOpen(ui, s, "New viewing spot"));

  // Enter with nothing filled in: the problems are shown, nothing is written.
  press(imgui, ui, s, ui::keys::kEnter);
  EXPECT_FALSE(s.isOpen());
  press(imgui, ui, s, ui::keys::kTab);  // Enter left the name field: Tab goes back to it
  typeText(imgui, ui, s, "Courtyard");
  press(imgui, ui, s, ui::keys::kTab);
  const std::string folder = (dir / "courtyard").string();
  typeText(imgui, ui, s, folder);
  press(imgui, ui, s, ui::keys::kTab);
  typeText(imgui, ui, s, kCourtyard);
  for (int i = 0; i < 3; ++i) press(imgui, ui, s, ui::keys::kTab);  // width, height, h fov
  typeText(imgui, ui, s, "600");  // not a field of view: refused in the dialog
  press(imgui, ui, s, ui::keys::kEnter);
  EXPECT_FALSE(s.isOpen());
  EXPECT_FALSE(std::filesystem::exists(dir / "courtyard"));
  // Back into the field (Tab after Enter starts at the first one): 60 deg this time.
  for (int i = 0; i < 6; ++i) press(imgui, ui, s, ui::keys::kTab);  // name ... h fov again
  typeText(imgui, ui, s, "60");
  press(imgui, ui, s, ui::keys::kEnter);
  for (int i = 0; i < 3; ++i) imgui.frame(ui, s);
  ASSERT_TRUE(s.isOpen());
  EXPECT_EQ(s.files().projectPath(), folder + "/project.json");
  EXPECT_EQ(s.site().name, "Courtyard");
  EXPECT_NEAR(s.site().camera.hfovDeg(), 60.0, 1e-9);
  EXPECT_EQ(s.files().project().source.simulator.panorama,
            std::filesystem::path(kCourtyard).lexically_normal().string());
  EXPECT_FALSE(popupOpen(ui, s, "New viewing spot"));
}

// With a live camera as the source, the dialog's button reads the camera's frame size into
// the camera's width and height (a video file stands in for the device); the spot gets it.
TEST(NewSpotDialog, FrameSizeFromTheLiveCamera) {
  test::TempDir dir;
  const std::string video = (dir / "camera.avi").string();
  ASSERT_NO_FATAL_FAILURE(test::writeCameraVideo(video, 352, 288));
  AuthoringSession s(options());
  HeadlessImGui imgui;
  ui::VantageUi ui;
  openNewSpotDialog(imgui, ui, s);
  typeText(imgui, ui, s, "Live");
  press(imgui, ui, s, ui::keys::kTab);
  typeText(imgui, ui, s, (dir / "live").string());
  const char* const dialog = "New viewing spot";
  auto clickOn = [&](const char* label) {
    const std::optional<ImVec2> at = locate(imgui, ui, s, dialog, label);
    ASSERT_TRUE(at) << "no \"" << label << "\" in the dialog";
    click(imgui, ui, s, *at);
  };
  clickOn("live camera + UDP sensor");
  // The camera field holds "0" (device 0): clicked, the cursor is before or after it, so
  // Backspace and Delete take it either way.
  clickOn("camera (0, /dev/video0 or a video file)");
  press(imgui, ui, s, ui::keys::kBackspace);
  press(imgui, ui, s, ui::keys::kDelete);
  typeText(imgui, ui, s, video);
  clickOn("Frame size from the camera");
  press(imgui, ui, s, ui::keys::kEnter);
  for (int i = 0; i < 3; ++i) imgui.frame(ui, s);
  ASSERT_TRUE(s.isOpen());
  EXPECT_EQ(s.files().project().source.kind, SourceKind::kLive);
  EXPECT_EQ(s.files().project().source.live.camera, video);
  EXPECT_EQ(s.site().camera.width, 352);
  EXPECT_EQ(s.site().camera.height, 288);
  EXPECT_NEAR(s.site().camera.hfovDeg(), 51.0, 1e-9);  // the field of view as it was
}

TEST(NewSpotDialog, AnImageOpenedOffersASpotAndOpenIsABrowser) {
  test::TempDir dir;
  AuthoringSession s(options());
  HeadlessImGui imgui;
  ui::VantageUi ui;
  s.unsavedWork().requestOpen(kCourtyard);
  for (int i = 0; i < 3; ++i) imgui.frame(ui, s);
  EXPECT_TRUE(popupOpen(ui, s, "Not a project"));
  EXPECT_FALSE(popupOpen(ui, s, "Message"));  // no parse error shown

  // Ctrl+O: the browser; a typed path and Enter open it (here a project).
  test::writeText(dir / "x.txt", "");
  NewSpot spot = defaultNewSpot();
  spot.name = "typed";
  spot.folder = (dir / "typed").string();
  spot.source.simulator.panorama = kCourtyard;
  ASSERT_TRUE(writeNewSpot(spot, false));
  ui::ViewState& view = ui.view();
  view.openDialog = true;
  for (int i = 0; i < 3; ++i) imgui.frame(ui, s);
  typeText(imgui, ui, s, (dir / "typed" / "project.json").string());
  press(imgui, ui, s, ui::keys::kEnter);
  for (int i = 0; i < 3; ++i) imgui.frame(ui, s);
  ASSERT_TRUE(s.isOpen());
  EXPECT_EQ(s.site().name, "typed");
  // The browser remembers where it chose.
  EXPECT_EQ(s.folders().folderFor("open"), (dir / "typed").string());
}

}  // namespace
}  // namespace vantage
