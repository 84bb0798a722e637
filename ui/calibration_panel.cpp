#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "core/util/message_text.h"
#include "ui/actions.h"
#include "ui/panels.h"

namespace vantage::ui {

namespace {

void eulerRow(const char* label, const Mat3& R) {
  const EulerZXY e = toEuler(R);
  ImGui::Text("%-12s roll %7.2f  pitch %7.2f  az %7.2f", label, e.rollDeg, e.pitchDeg,
              e.azimuthDeg);
}

void plot(const char* label, const std::vector<float>& values, const char* overlay, ImVec2 size) {
  if (values.empty()) return;
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  const float pad = std::max(0.05f, 0.1f * (*hi - *lo));
  ImGui::PlotLines(label, values.data(), static_cast<int>(values.size()), 0, overlay, *lo - pad,
                   *hi + pad, size);
}

const char* offerText(ViewOffer offer) {
  switch (offer) {
    case ViewOffer::kKept:
      return "this view was kept";
    case ViewOffer::kReplaced:
      return "this view replaced a crowded one";
    case ViewOffer::kMoving:
      return "head moving: pause to keep a view";
    case ViewOffer::kSeen:
      return "this orientation is kept already: look elsewhere, tilt the head";
    case ViewOffer::kFewEdges:
      return "too few wireframe lines on edges here";
    case ViewOffer::kNoSensor:
      return "no sensor samples around this frame";
  }
  return "";
}

// The alignment score (the wireframe against the frame's edges, no truth needed), its
// history while theta_SV is nudged and the head looks around, the views kept and the
// auto-refine with its result; on the simulator the truth beside it, as a check only.
void drawAlignment(AuthoringSession& session, ViewState& view) {
  const AlignmentScore& alignment = session.alignment();
  const bool tuning = session.calibration().stage() == WorkflowStage::kTuning;
  if (const auto& score = alignment.current()) {
    ImGui::Text("alignment score %.2f px (%d/%d on an edge)", score->meanPx, score->withEdge,
                score->samples);
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip(
          "Mean distance from the drawn wireframe to the strongest image edge across it, each "
          "capped at 4 px (a line with no edge near counts 4). Lower is better.");
  } else {
    ImGui::TextDisabled("alignment score: no frame yet");
  }
  std::vector<float> scores, thetas;
  for (const ScorePoint& p : alignment.history()) {
    scores.push_back(static_cast<float>(p.scorePx));
    thetas.push_back(static_cast<float>(p.thetaSVDeg));
  }
  char overlay[64];
  if (!scores.empty()) {
    std::snprintf(overlay, sizeof overlay, "score %.2f px", scores.back());
    // PlotLines takes no negative width here (ImGui 1.86): the width available, in pixels.
    const float plotW = ImGui::GetContentRegionAvail().x;
    plot("##score", scores, overlay, ImVec2(plotW, 42));
    std::snprintf(overlay, sizeof overlay, "theta_SV %.2f deg", thetas.back());
    plot("##thetaSV", thetas, overlay, ImVec2(plotW, 26));
  }
  if (!tuning) return;

  const EdgeViewSpread spread = alignment.viewSpread();
  ImGui::Text("%d views kept, lean up to %.1f deg", spread.views, spread.largestTiltDeg);
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("pitch spread %.1f deg, roll spread %.1f deg", spread.pitchSpreadDeg,
                      spread.rollSpreadDeg);
  ImGui::SameLine();
  if (ImGui::SmallButton("clear")) session.alignment().clearViews();
  ImGui::PushTextWrapPos(0.0f);
  if (const auto offer = alignment.lastOffer()) ImGui::TextDisabled("%s", offerText(*offer));
  const std::string advice = edgeViewAdvice(spread, session.autoRefine().options().minViews);
  if (!advice.empty()) ImGui::TextColored(ImVec4(1, 0.8f, 0.2f, 1), "%s", advice.c_str());
  ImGui::PopTextWrapPos();

  AutoRefine& refine = session.autoRefine();
  ImGui::BeginDisabled(refine.running());
  if (ImGui::Button(refine.running() ? "fitting..." : "Auto-refine [F]")) autoRefine(session, view);
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::Checkbox("whole mounting", &view.refineWholeMounting);
  if (const auto& last = refine.last()) {
    ImGui::PushTextWrapPos(0.0f);
    if (last->applied)
      ImGui::TextColored(ImVec4(0.4f, 1, 0.4f, 1), "%s", last->message.c_str());
    else
      ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", last->message.c_str());
    ImGui::PopTextWrapPos();
    if (last->applied && last->refinement == CalibrationRefinement::kFull)
      ImGui::Text("phi_SV %.3f +- %.3f  psi_SV %.3f +- %.3f  theta_TW %.3f +- %.3f",
                  last->fit.calibration.phiSVDeg, last->fit.phiSVSigmaDeg,
                  last->fit.calibration.psiSVDeg, last->fit.psiSVSigmaDeg,
                  last->fit.calibration.thetaTWDeg, last->fit.thetaTWSigmaDeg);
    if (const auto truth = session.source().simulatorTruth(); truth && last->fit.ok)
      ImGui::TextDisabled("check: %+.3f deg from the simulator's truth",
                          angleDiffDeg(last->fit.calibration.thetaSVDeg, truth->thetaSVDeg));
  }
}

}  // namespace

void CalibrationPanel::draw(AuthoringSession& session, ViewState& view, ImVec2 pos, ImVec2 size) {
  ImGui::SetNextWindowPos(pos, ImGuiCond_Always);
  ImGui::SetNextWindowSize(size, ImGuiCond_Always);
  ImGui::Begin("Calibration", nullptr,
               ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoCollapse);
  if (!session.isOpen()) {
    ImGui::TextUnformatted("No project open.");
    ImGui::End();
    return;
  }
  const Site& site = session.site();
  CalibrationWorkflow& calibration = session.calibration();
  const bool aligning = calibration.stage() == WorkflowStage::kAligning;
  const bool noModel = session.wireframes().models().empty();
  ImGui::TextColored(aligning ? ImVec4(1, 0.8f, 0.2f, 1) : ImVec4(0.4f, 1, 0.4f, 1), "%s",
                     !aligning ? "2. Tune theta_SV: Left/Right (Shift: fine)"
                     : noModel ? "1. Align: no model; look along theta_VW^0, press Space"
                               : "1. Align: turn until the wireframe matches, press Space");
  if (noModel) {
    // Nothing to match on the image: the operator needs another way to a known direction.
    ImGui::PushTextWrapPos(0.0f);
    ImGui::TextDisabled("%s", calibration.noModelAdvice(session.files().project().source).c_str());
    ImGui::PopTextWrapPos();
  }

  if (aligning) {
    double thetaVW0 = calibration.thetaVW0Deg();
    ImGui::SetNextItemWidth(140);
    if (ImGui::InputDouble("theta_VW^0 (deg)", &thetaVW0, 1.0, 10.0, "%.2f"))
      calibration.setThetaVW0Deg(thetaVW0);
    if (!noModel) ImGui::TextDisabled("click a cue on the image to centre it");
    if (ImGui::Button("Capture R_ST^0  [Space]")) calibration.capture();
  } else {
    ImGui::Text("theta_VW^0 %.3f deg", calibration.thetaVW0Deg());
    ImGui::SameLine();
    if (ImGui::Button("Realign [R]")) calibration.realign();
  }
  if (const auto& c = calibration.lastCapture()) {
    if (*c)
      ImGui::Text("captured %d samples, spread %.4f deg", (*c)->average.count,
                  (*c)->average.spreadDeg);
    else
      ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "capture failed: %s",
                         displaySafe(c->why()).c_str());
  }

  ImGui::Separator();
  const SensorCalibration& cal = site.calibration;
  if (!site.calibrationInfo.calibrated) {
    ImGui::TextUnformatted("not calibrated");
  } else {
    ImGui::Text("phi_SV   %8.3f  psi_SV   %8.3f deg  (eq. 8, 9)", cal.phiSVDeg, cal.psiSVDeg);
    ImGui::Text("theta_SV %8.3f  theta_TW %8.3f deg  (eq. 11)", cal.thetaSVDeg, cal.thetaTWDeg);
    double thetaSV = cal.thetaSVDeg;
    ImGui::SetNextItemWidth(150);
    // Drag (0.01 deg per px) or Ctrl+click to type; each change is a merged theta_SV step.
    if (ImGui::DragScalar("##thetaSV", ImGuiDataType_Double, &thetaSV, 0.01f, nullptr, nullptr,
                          "theta_SV %.3f"))
      calibration.setThetaSV(thetaSV);
    for (double step : {-0.1, -0.01, 0.01, 0.1}) {
      ImGui::SameLine();
      char label[16];
      std::snprintf(label, sizeof label, "%+g", step);
      if (ImGui::Button(label)) calibration.nudgeThetaSV(step);
    }
    ImGui::PushTextWrapPos(0.0f);
    ImGui::TextDisabled("method: %s", site.calibrationInfo.method.c_str());
    ImGui::PopTextWrapPos();
  }
  if (!noModel) {
    ImGui::Separator();
    drawAlignment(session, view);
  }

  if (const auto truth = session.source().simulatorTruth()) {
    ImGui::Separator();
    const EulerZXY m = toEuler(truth->R_VS.transpose());
    ImGui::TextDisabled("simulator truth (a check only): phi_SV %.3f  psi_SV %.3f", m.rollDeg,
                        m.pitchDeg);
    ImGui::TextDisabled("                 theta_SV %.3f  theta_TW %.3f", m.azimuthDeg,
                        truth->thetaTWDeg);
    if (const auto error = calibration.errorVsTruthDeg())
      ImGui::TextDisabled("overlay error vs truth %.3f deg", *error);
  }
  ImGui::Separator();
  if (const auto R_ST = session.source().sensorAtFrame()) eulerRow("sensor R_ST", *R_ST);
  eulerRow("overlay R_VW", calibration.overlayR_VW());
  ImGui::End();
}

}  // namespace vantage::ui
