#include "ui/actions.h"

namespace vantage::ui {

void toggleVerification(AuthoringSession& session, ViewState& view) {
  view.showVerification = !view.showVerification;
  if (view.showVerification && session.isOpen() && !session.verification().running())
    startVerification(session);
}

void startVerification(AuthoringSession& session) {
  if (session.isOpen()) session.messages().check(session.verification().start(), "cannot verify");
}

void toggleSitePanel(ViewState& view) {
  view.showSite = !view.showSite;
  view.focusSiteCamera = view.showSite;
}

void injectDrift(AuthoringSession& session, const ViewState& view) {
  if (session.isOpen()) session.verification().injectDrift(view.injectDriftDeg);
}

void autoRefine(AuthoringSession& session, const ViewState& view) {
  if (!session.isOpen()) return;
  const CalibrationRefinement refinement =
      view.refineWholeMounting ? CalibrationRefinement::kFull : CalibrationRefinement::kThetaSV;
  session.messages().check(session.autoRefine().start(refinement), "auto-refine");
}

void toggleLandmarksMode(AuthoringSession& session) {
  if (!session.isOpen()) return;
  session.landmarks().toggleMode();
  if (session.landmarks().mode()) session.trace().setMode(false);
}

void toggleTraceMode(AuthoringSession& session) {
  if (!session.isOpen()) return;
  TraceEditor& trace = session.trace();
  trace.setMode(!trace.mode());
  if (trace.mode()) session.landmarks().setMode(false);
}

void fitImage(ViewState& view) {
  view.zoom = 1.0f;
  view.panPx = ImVec2(0, 0);
}

}  // namespace vantage::ui
