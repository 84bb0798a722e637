#include "ui/panels.h"

namespace vantage::ui {

void AssistantPanel::draw(AuthoringSession& session, ImVec2 pos, ImVec2 size) {
  ImGui::SetNextWindowPos(pos, ImGuiCond_Always);
  ImGui::SetNextWindowSize(size, ImGuiCond_Always);
  ImGui::Begin("Calibration assistant", nullptr,
               ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoCollapse);
  if (!session.isOpen() || session.calibration().stage() != WorkflowStage::kTuning) {
    ImGui::TextWrapped(
        "After the capture: pause at several head orientations (pitch and roll "
        "help) and click where wireframe vertices or landmarks really are.");
    ImGui::End();
    return;
  }
  ImGui::TextWrapped(
      "Click a wireframe vertex, then where it is in the image. Shift+click: "
      "a landmark (same point id over several views).");
  AssistantObservations& assistant = session.assistant();
  ImGui::Text("%zu observations   landmark point %d", assistant.observations().size(),
              assistant.landmarkPointId());
  if (assistant.pickedVertex())
    ImGui::TextColored(ImVec4(0, 1, 1, 1), "vertex %d picked", *assistant.pickedVertex());
  if (ImGui::Button("New landmark point")) assistant.newLandmarkPoint();
  ImGui::SameLine();
  if (ImGui::Button("Remove last")) assistant.removeLastObservation();
  ImGui::SameLine();
  if (ImGui::Button("Clear")) assistant.clearObservations();
  const char* kinds[] = {"theta_SV only", "full mounting + theta_TW"};
  ImGui::SetNextItemWidth(200);
  ImGui::Combo("refine", &refinement_, kinds, 2);
  ImGui::BeginDisabled(assistant.observations().empty());
  if (ImGui::Button("Fit"))  // lastFit() shows why when it fails
    assistant.fit(refinement_ == 0 ? CalibrationRefinement::kThetaSV
                                   : CalibrationRefinement::kFull);
  ImGui::EndDisabled();
  if (const auto& fit = assistant.lastFit()) {
    if (!fit->ok) {
      ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", fit->why.c_str());
    } else {
      ImGui::Text("residual %.2f px / %.3f deg -> %.2f px / %.3f deg (max %.2f px)",
                  fit->rmsBeforePx, fit->rmsBeforeDeg, fit->rmsAfterPx, fit->rmsAfterDeg,
                  fit->maxAfterPx);
      ImGui::Text("theta_SV %.3f +- %.3f deg   theta_TW %.3f", fit->calibration.thetaSVDeg,
                  fit->thetaSVStdDeg, fit->calibration.thetaTWDeg);
      if (ImGui::Button("Apply fit")) assistant.applyFit();
    }
  }
  ImGui::End();
}

}  // namespace vantage::ui
