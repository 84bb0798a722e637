#include "ui/panels.h"

namespace vantage::ui {

void StatusBar::draw(const AuthoringSession& session, ImVec2 pos, ImVec2 size) {
  ImGui::SetNextWindowPos(pos, ImGuiCond_Always);
  ImGui::SetNextWindowSize(size, ImGuiCond_Always);
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(8, 4));
  ImGui::Begin("Status", nullptr,
               ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoMove |
                   ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoSavedSettings);
  ImGui::PopStyleVar();
  if (session.isOpen()) {
    ImGui::Text("%s", session.files().dirty() ? "* modified" : "saved");
    ImGui::SameLine(90);
    if (const auto R_ST = session.source().sensorAtFrame()) {
      const EulerZXY s = toEuler(*R_ST);
      ImGui::Text("sensor %.2f %.2f %.2f", s.rollDeg, s.pitchDeg, s.azimuthDeg);
    } else {
      ImGui::TextUnformatted("sensor -");
    }
    ImGui::SameLine(330);
    if (const auto R = session.calibration().calibratedR_VW()) {
      const EulerZXY c = toEuler(*R);
      ImGui::Text("calibrated %.2f %.2f %.2f", c.rollDeg, c.pitchDeg, c.azimuthDeg);
    } else {
      ImGui::TextUnformatted("calibrated -");
    }
    ImGui::SameLine(600);
    ImGui::Text("frame %lld", static_cast<long long>(session.source().frameIndex()));
    ImGui::SameLine(720);
    ImGui::Text("%s", session.calibration().stage() == WorkflowStage::kAligning
                          ? "aligning"
                          : "tuning theta_SV");
  }
  ImGui::SameLine(ImGui::GetWindowWidth() - 90);
  ImGui::Text("%.0f fps", static_cast<double>(ImGui::GetIO().Framerate));
  ImGui::End();
}

}  // namespace vantage::ui
