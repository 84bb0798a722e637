#include "ui/panels.h"

namespace vantage::ui {

void StatusBar::draw(const AuthoringSession& session, const ViewState& view, ImVec2 pos,
                     ImVec2 size) {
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
    // How the head moves, so that a key that does nothing is explained.
    ImGui::SameLine(860);
    const SourceFeed& source = session.source();
    if (!view.headHint.empty() && ImGui::GetTime() < view.headHintUntilSec) {
      ImGui::TextColored(ImVec4(1.0f, 0.75f, 0.3f, 1.0f), "%s", view.headHint.c_str());
    } else if (source.paused()) {
      ImGui::TextUnformatted("paused [P]");
    } else if (source.manualHead()) {
      ImGui::TextUnformatted("head: manual (I/J/K/L, U/O, right drag)");
    } else if (source.settings().kind == SourceKind::kSimulator) {
      ImGui::TextDisabled("head: scripted (manual head in the Source panel)");
    }
  }
  ImGui::SameLine(ImGui::GetWindowWidth() - 90);
  ImGui::Text("%.0f fps", static_cast<double>(ImGui::GetIO().Framerate));
  ImGui::End();
}

}  // namespace vantage::ui
