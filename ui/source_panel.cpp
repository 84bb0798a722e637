#include <algorithm>
#include <cstring>

#include "ui/actions.h"
#include "ui/panels.h"

namespace vantage::ui {

void SourcePanel::draw(AuthoringSession& session, ViewState& view, ImVec2 pos, ImVec2 size) {
  ImGui::SetNextWindowPos(pos, ImGuiCond_Always);
  ImGui::SetNextWindowSize(size, ImGuiCond_Always);
  ImGui::Begin("Source", nullptr,
               ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoCollapse);
  if (!session.isOpen()) {
    ImGui::End();
    return;
  }
  SourceSettings settings = session.files().project().source;
  if (!edited_) {
    std::snprintf(recordingPath_, sizeof recordingPath_, "%s", settings.recordingPath.c_str());
    std::snprintf(camera_, sizeof camera_, "%s", settings.live.camera.c_str());
    udpPort_ = settings.live.udpPort;
  }
  int kind = static_cast<int>(settings.kind);
  const char* kinds[] = {"simulator", "recording", "live camera + UDP sensor"};
  ImGui::SetNextItemWidth(200);
  const bool kindChanged = ImGui::Combo("source", &kind, kinds, 3);
  ImGui::SameLine();
  if (ImGui::Button("Site... [S]")) toggleSitePanel(view);
  if (kind == static_cast<int>(SourceKind::kRecording)) {
    edited_ |= ImGui::InputText("recording folder", recordingPath_, sizeof recordingPath_);
  } else if (kind == static_cast<int>(SourceKind::kLive)) {
    edited_ |= ImGui::InputText("camera", camera_, sizeof camera_);
    edited_ |= ImGui::InputInt("UDP port", &udpPort_);
  }
  if (kindChanged || (edited_ && ImGui::Button("Apply source"))) {
    settings.kind = static_cast<SourceKind>(kind);
    settings.recordingPath = recordingPath_;
    settings.live.camera = camera_;
    settings.live.udpPort = std::clamp(udpPort_, 0, 65535);
    edited_ = false;
    session.setSource(settings);
  }

  {
    SourceFeed& source = session.source();
    const std::string error = source.error();
    if (session.setup().needsSource()) {
      ImGui::PushTextWrapPos(0.0f);
      ImGui::TextColored(ImVec4(1, 0.8f, 0.2f, 1),
                         "This site file records no panorama or recording: choose its panorama "
                         "in the Site panel [S] (it is recorded in the site).");
      ImGui::PopTextWrapPos();
    }
    if (!error.empty())
      ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", error.c_str());
    else if (!source.ready())
      ImGui::TextUnformatted("starting...");
    if (ImGui::Button(source.paused() ? "Play [P]" : "Pause [P]")) source.togglePlay();
    ImGui::SameLine();
    if (ImGui::Button("Step [.]")) source.stepOne();
    ImGui::SameLine();
    float speed = static_cast<float>(source.speed());
    ImGui::SetNextItemWidth(120);
    if (ImGui::SliderFloat("speed", &speed, 0.1f, 8.0f, "%.2fx", ImGuiSliderFlags_Logarithmic))
      source.setSpeed(speed);
    const int64_t count = source.frameCount();
    if (count > 0) {
      int frame = static_cast<int>(std::max<int64_t>(0, source.frameIndex()));
      ImGui::SetNextItemWidth(-1);
      if (ImGui::SliderInt("##seek", &frame, 0, static_cast<int>(count - 1), "frame %d"))
        source.seek(frame);
    } else {
      ImGui::Text("frame %lld (live)", static_cast<long long>(source.frameIndex()));
    }
    ImGui::Text("t %.2f s   sensor samples %lld", static_cast<double>(source.frameTNs()) * 1e-9,
                static_cast<long long>(source.sensorSamplesReceived()));
    if (const std::optional<LiveSourceStatus> l = source.liveStatus())
      ImGui::Text("sensor lines malformed %lld, dropped %lld (%lld ahead of the clock)",
                  static_cast<long long>(l->sensorMalformed),
                  static_cast<long long>(l->sensorOutOfOrder + l->sensorAhead),
                  static_cast<long long>(l->sensorAhead));
  }
  if (settings.kind == SourceKind::kSimulator) {
    bool manual = session.source().manualHead();
    if (ImGui::Checkbox("manual head (I/J/K/L, U/O, right drag)", &manual))
      session.setManualHead(manual);
    if (!manual)
      ImGui::TextDisabled("scripted: hold at %.1f deg for %.1f s, then turns",
                          settings.simulator.initialAzimuthDeg, settings.simulator.holdSec);
  }

  ImGui::Separator();
  ImGui::Checkbox("overlay", &view.overlay.visible);
  ImGui::SameLine();
  ImGui::ColorEdit3("colour", &view.overlay.colour.x, ImGuiColorEditFlags_NoInputs);
  ImGui::SameLine();
  ImGui::Checkbox("loupe [M]", &view.loupe);
  ImGui::SetNextItemWidth(120);
  ImGui::SliderFloat("opacity", &view.overlay.opacity, 0.1f, 1.0f);
  ImGui::SameLine();
  ImGui::SetNextItemWidth(90);
  ImGui::SliderFloat("width", &view.overlay.thicknessPx, 1.0f, 5.0f, "%.1f px");
  for (const std::string& problem : session.wireframes().problems())
    ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", problem.c_str());
  ImGui::End();
}

}  // namespace vantage::ui
