// Every panel of the authoring tool for many frames with no window and no GL: an ImGui
// context with a display size and a built font atlas, NewFrame/Render only. Keys are fed
// as the GLFW backend feeds them, so the shortcuts run the same core commands.
#include <gtest/gtest.h>
#include <imgui.h>

#include "core/site/site_file.h"
#include "core/vision/wireframe.h"
#include "tests/core/demo_project_fixture.h"
#include "tests/ui/headless_imgui.h"
#include "ui/keys.h"
#include "ui/vantage_ui.h"

namespace vantage {
namespace {

using test::click;
using test::HeadlessImGui;
using test::release;

TEST(PanelsHeadless, EveryPanelRunsAndShortcutsDriveTheWorkflow) {
  test::TempDir dir;
  test::useStateDir(dir);
  AuthoringSessionOptions o;
  o.startPaused = true;
  o.recentFilesPath = "";
  AuthoringSession s(o);
  ASSERT_TRUE(s.open(test::copyDemoProject(dir)));
  HeadlessImGui imgui;
  ui::VantageUi ui;
  ui.view().showHelp = true;  // the help window too

  ImDrawData* data = imgui.frame(ui, s);
  ASSERT_NE(data, nullptr);
  EXPECT_GE(data->CmdListsCount, 5);  // image, three panels, status bar, menu, help
  s.source().stepOne();
  ASSERT_TRUE(s.waitForFrame(0.0)) << s.source().error();
  for (int i = 0; i < 30; ++i) imgui.frame(ui, s);
  EXPECT_GT(imgui.frame(ui, s)->TotalVtxCount, 1000);

  // Space captures while aligning; arrows nudge theta_SV; Ctrl+Z undoes the run.
  imgui.frame(ui, s, ui::keys::kSpace);
  ASSERT_TRUE(s.site().calibrationInfo.calibrated);
  EXPECT_EQ(s.calibration().stage(), WorkflowStage::kTuning);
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
  EXPECT_EQ(s.unsavedWork().question(), GuardedAction::kQuit);
  EXPECT_FALSE(s.unsavedWork().quitApproved());
  for (int i = 0; i < 5; ++i) imgui.frame(ui, s);
  s.unsavedWork().answer(UnsavedAnswer::kCancel);

  // Ctrl+S saves; then quitting needs no question.
  imgui.frame(ui, s, ui::keys::letter('S'), false, true);
  release(imgui, ui, s);
  EXPECT_FALSE(s.files().dirty());
  imgui.frame(ui, s, ui::keys::letter('Q'), false, true);
  EXPECT_TRUE(s.unsavedWork().quitApproved());

  // The panels keep running while the source plays and after a realign.
  s.source().play();
  imgui.frame(ui, s, ui::keys::letter('R'));
  EXPECT_EQ(s.calibration().stage(), WorkflowStage::kAligning);
  for (int i = 0; i < 60; ++i) {
    s.update(0.0);
    imgui.frame(ui, s);
  }
}

TEST(PanelsHeadless, LandmarkAndVerificationPanelsDriveTheSession) {
  test::TempDir dir;
  test::useStateDir(dir);
  AuthoringSessionOptions o;
  o.startPaused = true;
  o.recentFilesPath = "";
  AuthoringSession s(o);
  ASSERT_TRUE(s.open(test::copyDemoProject(dir)));
  HeadlessImGui imgui;
  ui::VantageUi ui;
  while (s.source().frameIndex() < 10) {
    s.source().stepOne();
    ASSERT_TRUE(s.waitForFrame(0.0)) << s.source().error();
  }
  imgui.frame(ui, s, ui::keys::kSpace);
  release(imgui, ui, s);
  ASSERT_TRUE(s.site().calibrationInfo.calibrated);

  // A switches to landmarks mode (the landmark panel replaces source and assistant).
  imgui.frame(ui, s, ui::keys::letter('A'));
  release(imgui, ui, s);
  ASSERT_TRUE(s.landmarks().mode());
  // A click on the image at a textured pixel adds a landmark there (snapped).
  const Vec2 pixel(400, 300);
  const ui::ViewState& v = ui.view();
  const auto screenOf = [&](const Vec2& p) {
    return ImVec2(v.imageMinPx.x + (static_cast<float>(p.x()) + 0.5f) * v.imageScale,
                  v.imageMinPx.y + (static_cast<float>(p.y()) + 0.5f) * v.imageScale);
  };
  click(imgui, ui, s, screenOf(s.landmarks().refinePixel(pixel)));
  ASSERT_EQ(s.site().landmarks.size(), 1u);
  const int id = s.site().landmarks[0].id;
  EXPECT_EQ(s.landmarks().selected(), id);
  const Vec2 p0 = *s.landmarks().pixelOf(id);
  EXPECT_LT((p0 - s.landmarks().refinePixel(pixel)).norm(), 0.6);  // within the click's rounding
  // The arrows now nudge the landmark, not theta_SV.
  const double thetaSV = s.site().calibration.thetaSVDeg;
  imgui.frame(ui, s, ui::keys::kRight);
  release(imgui, ui, s);
  imgui.frame(ui, s, ui::keys::kDown, /*shift=*/true);
  release(imgui, ui, s);
  EXPECT_LT((*s.landmarks().pixelOf(id) - (p0 + Vec2(1.0, 0.1))).norm(), 0.02);
  EXPECT_EQ(s.site().calibration.thetaSVDeg, thetaSV);
  // A click on the landmark selects it rather than adding another.
  s.landmarks().select(std::nullopt);
  click(imgui, ui, s, screenOf(*s.landmarks().pixelOf(id)));
  EXPECT_EQ(s.landmarks().selected(), id);
  EXPECT_EQ(s.site().landmarks.size(), 1u);
  const Result<int> suggested = s.landmarks().suggest(4);
  ASSERT_TRUE(suggested) << suggested.why();
  ASSERT_GT(*suggested, 0);
  for (int i = 0; i < 5; ++i) imgui.frame(ui, s);
  while (!s.landmarks().suggestions().empty()) ASSERT_TRUE(s.landmarks().acceptSuggestion(0));

  // V starts the verification view; the matcher's results reach the panel; D injects drift.
  imgui.frame(ui, s, ui::keys::letter('V'));
  release(imgui, ui, s);
  ASSERT_TRUE(ui.view().showVerification);
  ASSERT_TRUE(s.verification().running());
  for (int i = 0; i < 10; ++i) {
    s.source().stepOne();
    ASSERT_TRUE(s.waitForFrame(0.0));
    s.verification().flush();
    s.update(0.0);
    EXPECT_GT(imgui.frame(ui, s)->TotalVtxCount, 1000);
  }
  ASSERT_TRUE(s.verification().live().lastResult());
  const double before = s.verification().live().correction().azimuthDeg;
  imgui.frame(ui, s, ui::keys::letter('D'));
  release(imgui, ui, s);
  EXPECT_NEAR(s.verification().live().correction().azimuthDeg - before, ui.view().injectDriftDeg,
              0.05);

  // Ctrl+E asks for the export dialog, which the next frame opens.
  imgui.frame(ui, s, ui::keys::letter('E'), false, /*ctrl=*/true);
  EXPECT_TRUE(ui.view().exportDialog);
  imgui.frame(ui, s);
  EXPECT_FALSE(ui.view().exportDialog);
}

// S opens the Site panel with the keyboard in its field of view: typed and Enter, the
// camera changes (one undo step), and the frame, restarted through it, is that camera's.
TEST(PanelsHeadless, TheSitePanelTakesATypedFieldOfView) {
  test::TempDir dir;
  test::useStateDir(dir);
  AuthoringSessionOptions o;
  o.startPaused = true;
  o.recentFilesPath = "";
  o.rememberedFoldersPath = "";
  AuthoringSession s(o);
  ASSERT_TRUE(s.open(test::copyDemoProject(dir)));
  HeadlessImGui imgui;
  ui::VantageUi ui;
  s.source().stepOne();
  ASSERT_TRUE(s.waitForFrame(0.0)) << s.source().error();
  imgui.frame(ui, s, ui::keys::letter('S'));
  release(imgui, ui, s);
  ASSERT_TRUE(ui.view().showSite);
  for (int i = 0; i < 3; ++i) imgui.frame(ui, s);
  ASSERT_TRUE(ImGui::GetIO().WantTextInput);  // the field of view has the keyboard
  test::typeText(imgui, ui, s, "60");
  imgui.frame(ui, s, ui::keys::kEnter);
  release(imgui, ui, s);
  EXPECT_NEAR(s.site().camera.hfovDeg(), 60.0, 1e-9);
  EXPECT_EQ(s.files().document().undoDescription(), "Set camera");
  ASSERT_TRUE(s.waitForFrame(0.0)) << s.source().error();
  EXPECT_NEAR(s.source().camera().hfovDeg(), 60.0, 1e-9);
  for (int i = 0; i < 10; ++i) imgui.frame(ui, s);  // every section draws
  imgui.frame(ui, s, ui::keys::letter('Z'), false, /*ctrl=*/true);
  release(imgui, ui, s);
  EXPECT_NEAR(s.site().camera.hfovDeg(), 51.0, 0.05);
  // S again gives the side back to the source and assistant panels.
  imgui.frame(ui, s, ui::keys::letter('S'));
  release(imgui, ui, s);
  EXPECT_FALSE(ui.view().showSite);
}

// A site file that records no source asks for one, once, with the keyboard in the path:
// typed and Enter, the site runs on it and records it.
TEST(PanelsHeadless, ABareSiteWithoutASourceAsksForIt) {
  test::TempDir dir;
  test::useStateDir(dir);
  AuthoringSessionOptions o;
  o.startPaused = true;
  o.recentFilesPath = "";
  o.rememberedFoldersPath = "";
  AuthoringSession s(o);
  Site bare;
  bare.name = "bare";
  saveSite(bare, (dir / "bare.site.json").string());
  ASSERT_TRUE(s.open((dir / "bare.site.json").string()));
  ASSERT_TRUE(s.setup().needsSource());
  HeadlessImGui imgui;
  ui::VantageUi ui;
  for (int i = 0; i < 3; ++i) imgui.frame(ui, s);
  ASSERT_TRUE(ImGui::GetIO().WantTextInput);  // the question's path field
  const std::string courtyard = std::string(VANTAGE_DATA_DIR) + "/courtyard.exr";
  test::typeText(imgui, ui, s, courtyard);
  imgui.frame(ui, s, ui::keys::kEnter);
  release(imgui, ui, s);
  EXPECT_FALSE(s.setup().needsSource());
  ASSERT_TRUE(s.site().authoredWith);
  EXPECT_EQ(s.site().authoredWith->path, courtyard);
  s.source().stepOne();
  EXPECT_TRUE(s.waitForFrame(0.0)) << s.source().error();
  for (int i = 0; i < 3; ++i) imgui.frame(ui, s);
  EXPECT_FALSE(ImGui::GetIO().WantTextInput);  // asked once: the question is gone
}

TEST(PanelsHeadless, AlignmentScoreAndAutoRefineInTheCalibrationPanel) {
  test::TempDir dir;
  test::useStateDir(dir);
  AuthoringSessionOptions o;
  o.startPaused = true;
  o.recentFilesPath = "";
  AuthoringSession s(o);
  ASSERT_TRUE(s.open(test::copyDemoProject(dir)));
  HeadlessImGui imgui;
  ui::VantageUi ui;
  auto step = [&](int frames) {
    for (int i = 0; i < frames; ++i) {
      s.source().stepOne();
      ASSERT_TRUE(s.waitForFrame(0.0)) << s.source().error();
      imgui.frame(ui, s);
    }
  };
  step(3);
  ASSERT_TRUE(s.alignment().current());  // the score while aligning, at R_VW^0
  imgui.frame(ui, s, ui::keys::kSpace);
  release(imgui, ui, s);
  ASSERT_EQ(s.calibration().stage(), WorkflowStage::kTuning);
  // H hands the head to the operator, who pauses at tilted orientations.
  imgui.frame(ui, s, ui::keys::letter('H'));
  release(imgui, ui, s);
  ASSERT_TRUE(s.source().manualHead());
  const double poses[][3] = {{-12, -4, -30}, {12, 8, -15}, {10, -5, 0}, {-10, 10, 15},
                             {0, 12, 30},    {14, 2, 20},  {-8, 6, -5}, {8, 12, -20}};
  double at[3] = {0, 0, 0};
  for (const auto& p : poses) {
    s.source().turnHead(p[2] - at[2], p[1] - at[1], p[0] - at[0]);
    std::copy(p, p + 3, at);
    step(12);
  }
  EXPECT_GE(s.alignment().views().views().size(), 6u);
  imgui.frame(ui, s, ui::keys::letter('F'));
  release(imgui, ui, s);
  ASSERT_TRUE(s.autoRefine().running());
  for (int i = 0; i < 3; ++i) imgui.frame(ui, s);  // the panel while the fit runs
  s.autoRefine().wait();
  for (int i = 0; i < 3; ++i) imgui.frame(ui, s);
  ASSERT_TRUE(s.autoRefine().last());
  EXPECT_TRUE(s.autoRefine().last()->applied) << s.autoRefine().last()->message;
  EXPECT_NEAR(s.site().calibration.thetaSVDeg, s.source().simulatorTruth()->thetaSVDeg, 0.2);
  // The whole mounting, from the panel's check box and F again.
  ui.view().refineWholeMounting = true;
  imgui.frame(ui, s, ui::keys::letter('F'));
  release(imgui, ui, s);
  s.autoRefine().wait();
  imgui.frame(ui, s);
  ASSERT_TRUE(s.autoRefine().last());
  EXPECT_EQ(s.autoRefine().last()->refinement, CalibrationRefinement::kFull);
  EXPECT_TRUE(s.autoRefine().last()->applied) << s.autoRefine().last()->message;
}

// T enters Trace mode (the Trace panel replaces source and assistant); clicks on the image
// trace a polyline, a double click ends it, a drag moves a vertex, Backspace and Ctrl+Z
// undo, W saves the model into the spot and the overlay draws it.
TEST(PanelsHeadless, TraceModeClicksAPolylineAndSavesTheModel) {
  test::TempDir dir;
  test::useStateDir(dir);
  AuthoringSessionOptions o;
  o.startPaused = true;
  o.recentFilesPath = "";
  o.rememberedFoldersPath = "";
  AuthoringSession s(o);
  ASSERT_TRUE(s.open(test::copyDemoProject(dir)));
  HeadlessImGui imgui;
  ui::VantageUi ui;
  s.source().stepOne();
  ASSERT_TRUE(s.waitForFrame(0.0));
  imgui.frame(ui, s, ui::keys::letter('H'));  // the head by hand: its orientation is known
  release(imgui, ui, s);
  s.source().stepOne();
  ASSERT_TRUE(s.waitForFrame(0.0));
  imgui.frame(ui, s, ui::keys::letter('T'));
  release(imgui, ui, s);
  ASSERT_TRUE(s.trace().mode());
  ASSERT_TRUE(s.trace().viewR_VW()) << s.trace().viewR_VW().why();
  const ui::ViewState& v = ui.view();
  const auto screenOf = [&](const Vec2& p) {
    return ImVec2(v.imageMinPx.x + (static_cast<float>(p.x()) + 0.5f) * v.imageScale,
                  v.imageMinPx.y + (static_cast<float>(p.y()) + 0.5f) * v.imageScale);
  };
  const auto seen = [&](const TraceVertex& tv) {
    return *s.trace().vertexPixel(tv, *s.trace().viewR_VW());
  };
  const Vec2 clicks[3] = {Vec2(100, 120), Vec2(320, 100), Vec2(500, 300)};
  for (const Vec2& p : clicks) {
    click(imgui, ui, s, screenOf(p));
    for (int i = 0; i < 30; ++i) imgui.frame(ui, s);  // slower than a double click
  }
  ASSERT_EQ(s.trace().state().polylines.size(), 1u);
  ASSERT_EQ(s.trace().state().polylines[0].verticesW.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_LT((seen({0, i}) - clicks[i]).norm(), 1.0) << i;
  // A double click on the last vertex ends the polyline, adding nothing.
  click(imgui, ui, s, screenOf(clicks[2] + Vec2(30, 30)));
  click(imgui, ui, s, screenOf(clicks[2] + Vec2(30, 30)));
  EXPECT_EQ(s.trace().state().open, -1);
  EXPECT_EQ(s.trace().state().polylines[0].verticesW.size(), 4u);
  for (int i = 0; i < 30; ++i) imgui.frame(ui, s);
  // Backspace takes the last vertex back.
  imgui.frame(ui, s, ui::keys::kBackspace);
  release(imgui, ui, s);
  EXPECT_EQ(s.trace().state().polylines[0].verticesW.size(), 3u);
  // A drag of the middle vertex moves it, one undo step.
  ImGuiIO& io = ImGui::GetIO();
  io.MousePos = screenOf(clicks[1]);
  imgui.frame(ui, s);
  io.MouseDown[0] = true;
  imgui.frame(ui, s);
  for (int k = 1; k <= 10; ++k) {
    io.MousePos = screenOf(clicks[1] + Vec2(2.0 * k, 1.0 * k));
    imgui.frame(ui, s);
  }
  io.MouseDown[0] = false;
  imgui.frame(ui, s);
  EXPECT_EQ(s.trace().selected(), TraceVertex(0, 1));
  EXPECT_LT((seen({0, 1}) - (clicks[1] + Vec2(20, 10))).norm(), 1.5);
  EXPECT_EQ(s.trace().state().polylines[0].verticesW.size(), 3u);
  imgui.frame(ui, s, ui::keys::letter('Z'), false, /*ctrl=*/true);
  release(imgui, ui, s);
  EXPECT_LT((seen({0, 1}) - clicks[1]).norm(), 1.0);
  // W saves the model into the spot: a model of the project, drawn at once.
  const size_t models = s.wireframes().models().size();
  imgui.frame(ui, s, ui::keys::letter('W'));
  release(imgui, ui, s);
  ASSERT_TRUE(std::filesystem::exists(dir / "traced.gltf"));
  EXPECT_EQ(s.wireframes().models().size(), models + 1);
  EXPECT_EQ(s.files().project().models.back().path, "traced.gltf");
  EXPECT_EQ(loadWireframe((dir / "traced.gltf").string()).segments.size(), 2u);
  for (int i = 0; i < 5; ++i) EXPECT_GT(imgui.frame(ui, s)->TotalVtxCount, 1000);
  // A leaves Trace mode for landmarks mode: a click does one thing.
  imgui.frame(ui, s, ui::keys::letter('A'));
  release(imgui, ui, s);
  EXPECT_FALSE(s.trace().mode());
}

}  // namespace
}  // namespace vantage
