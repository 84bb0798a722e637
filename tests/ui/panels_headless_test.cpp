// Every panel of the authoring tool for many frames with no window and no GL: an ImGui
// context with a display size and a built font atlas, NewFrame/Render only. Keys are fed
// as the GLFW backend feeds them, so the shortcuts run the same core commands.
#include <gtest/gtest.h>
#include <imgui.h>

#include "demo_project_fixture.h"
#include "ui/keys.h"
#include "ui/vantage_ui.h"

namespace vantage {
namespace {

class HeadlessImGui {
 public:
  HeadlessImGui() {
    ImGui::CreateContext();
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr;
    io.DisplaySize = ImVec2(1280, 800);
    io.DeltaTime = 1.0f / 60.0f;
    unsigned char* pixels = nullptr;
    int w = 0, h = 0;
    io.Fonts->GetTexDataAsRGBA32(&pixels, &w, &h);
  }
  ~HeadlessImGui() { ImGui::DestroyContext(); }

  // One frame; `key` (a GLFW code) is pressed during it when not -1, as the window's key
  // callback reports it.
  ImDrawData* frame(ui::VantageUi& ui, AuthoringSession& session, int key = -1, bool shift = false,
                    bool ctrl = false) {
    ImGuiIO& io = ImGui::GetIO();
    std::vector<ui::KeyEvent> keys;
    if (key >= 0) {
      io.KeysDown[key] = true;
      keys.push_back({key, ctrl, shift, false, false});
    }
    io.KeyShift = shift;
    io.KeyCtrl = ctrl;
    ImGui::NewFrame();
    ui.draw(session, nullptr, keys);
    ImGui::Render();
    if (key >= 0) io.KeysDown[key] = false;
    return ImGui::GetDrawData();
  }
};

// A frame with nothing held, so that the next press is a fresh one.
void release(HeadlessImGui& imgui, ui::VantageUi& ui, AuthoringSession& s) { imgui.frame(ui, s); }

TEST(PanelsHeadless, EveryPanelRunsAndShortcutsDriveTheWorkflow) {
  test::TempDir dir;
  test::useStateDir(dir);
  AuthoringSessionOptions o;
  o.startPaused = true;
  o.recentFilesPath = "";
  AuthoringSession s(o);
  s.open(test::copyDemoProject(dir));
  HeadlessImGui imgui;
  ui::VantageUi ui;
  ui.view().showHelp = true;  // the help window too

  ImDrawData* data = imgui.frame(ui, s);
  ASSERT_NE(data, nullptr);
  EXPECT_GE(data->CmdListsCount, 5);  // image, three panels, status bar, menu, help
  s.runner()->step();
  ASSERT_TRUE(s.waitForFrame(0.0)) << s.sourceError();
  for (int i = 0; i < 30; ++i) imgui.frame(ui, s);
  EXPECT_GT(imgui.frame(ui, s)->TotalVtxCount, 1000);

  // Space captures while aligning; arrows nudge theta_SV; Ctrl+Z undoes the run.
  imgui.frame(ui, s, ui::keys::kSpace);
  ASSERT_TRUE(s.site().calibrationInfo.calibrated);
  EXPECT_EQ(s.stage(), WorkflowStage::kTuning);
  const double thetaSV0 = s.site().calibration.thetaSVDeg;
  imgui.frame(ui, s, ui::keys::kRight);
  release(imgui, ui, s);
  imgui.frame(ui, s, ui::keys::kRight);
  release(imgui, ui, s);
  imgui.frame(ui, s, ui::keys::kLeft, /*shift=*/true);
  release(imgui, ui, s);
  EXPECT_NEAR(s.site().calibration.thetaSVDeg, thetaSV0 + 0.19, 1e-9);
  imgui.frame(ui, s, ui::keys::letter('Z'), false, /*ctrl=*/true);
  release(imgui, ui, s);
  EXPECT_NEAR(s.site().calibration.thetaSVDeg, thetaSV0, 1e-12);
  imgui.frame(ui, s, ui::keys::letter('Z'), /*shift=*/true, /*ctrl=*/true);
  release(imgui, ui, s);
  EXPECT_NEAR(s.site().calibration.thetaSVDeg, thetaSV0 + 0.19, 1e-9);

  // Ctrl+Q with unsaved work raises the question (a modal) instead of quitting.
  imgui.frame(ui, s, ui::keys::letter('Q'), false, true);
  release(imgui, ui, s);
  EXPECT_EQ(s.pendingQuestion(), GuardedAction::kQuit);
  EXPECT_FALSE(s.quitApproved());
  for (int i = 0; i < 5; ++i) imgui.frame(ui, s);
  s.answer(UnsavedAnswer::kCancel);

  // Ctrl+S saves; then quitting needs no question.
  imgui.frame(ui, s, ui::keys::letter('S'), false, true);
  release(imgui, ui, s);
  EXPECT_FALSE(s.dirty());
  imgui.frame(ui, s, ui::keys::letter('Q'), false, true);
  EXPECT_TRUE(s.quitApproved());

  // The panels keep running while the source plays and after a realign.
  s.runner()->play();
  imgui.frame(ui, s, ui::keys::letter('R'));
  EXPECT_EQ(s.stage(), WorkflowStage::kAligning);
  for (int i = 0; i < 60; ++i) {
    s.update(0.0);
    imgui.frame(ui, s);
  }
}

}  // namespace
}  // namespace vantage
