#include <cmath>

#include "core/util/message_text.h"
#include "ui/panels.h"

namespace vantage::ui {

namespace {

void eulerRow(const char* label, const Mat3& R) {
  const EulerZXY e = toEuler(R);
  ImGui::Text("%-12s roll %7.2f  pitch %7.2f  az %7.2f", label, e.rollDeg, e.pitchDeg,
              e.azimuthDeg);
}

}  // namespace

void CalibrationPanel::draw(AuthoringSession& session, ImVec2 pos, ImVec2 size) {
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

  double thetaVW0 = calibration.thetaVW0Deg();
  ImGui::BeginDisabled(!aligning);
  ImGui::SetNextItemWidth(140);
  if (ImGui::InputDouble("theta_VW^0 (deg)", &thetaVW0, 1.0, 10.0, "%.2f"))
    calibration.setThetaVW0Deg(thetaVW0);
  if (!noModel) ImGui::TextDisabled("click a cue on the image to centre it");
  if (ImGui::Button("Capture R_ST^0  [Space]")) calibration.capture();
  ImGui::EndDisabled();
  if (!aligning) {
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
    ImGui::Text("theta_VW^0 %9.3f deg", cal.thetaVW0Deg);
    ImGui::Text("phi_SV     %9.3f deg   (eq. 8)", cal.phiSVDeg);
    ImGui::Text("psi_SV     %9.3f deg   (eq. 9)", cal.psiSVDeg);
    ImGui::Text("theta_SV   %9.3f deg", cal.thetaSVDeg);
    ImGui::Text("theta_TW   %9.3f deg   (eq. 11)", cal.thetaTWDeg);
    double thetaSV = cal.thetaSVDeg;
    ImGui::SetNextItemWidth(-1);
    // Drag (0.01 deg per px) or Ctrl+click to type; each change is a merged theta_SV step.
    if (ImGui::DragScalar("##thetaSV", ImGuiDataType_Double, &thetaSV, 0.01f, nullptr, nullptr,
                          "theta_SV %.3f deg"))
      calibration.setThetaSV(thetaSV);
    if (ImGui::Button("-0.1")) calibration.nudgeThetaSV(-0.1);
    ImGui::SameLine();
    if (ImGui::Button("-0.01")) calibration.nudgeThetaSV(-0.01);
    ImGui::SameLine();
    if (ImGui::Button("+0.01")) calibration.nudgeThetaSV(0.01);
    ImGui::SameLine();
    if (ImGui::Button("+0.1")) calibration.nudgeThetaSV(0.1);
    ImGui::TextWrapped("method: %s", site.calibrationInfo.method.c_str());
  }

  if (const auto truth = session.source().simulatorTruth()) {
    ImGui::Separator();
    const EulerZXY m = toEuler(truth->R_VS.transpose());
    ImGui::TextDisabled("simulator truth: phi_SV %.3f  psi_SV %.3f", m.rollDeg, m.pitchDeg);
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
