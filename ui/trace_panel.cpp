#include <cstdio>

#include "core/util/message_text.h"
#include "ui/actions.h"
#include "ui/panels.h"

namespace vantage::ui {

namespace {

const ImVec4 kWarn(1.0f, 0.6f, 0.2f, 1.0f);
const ImVec4 kGood(0.4f, 1.0f, 0.5f, 1.0f);

}  // namespace

void TracePanel::save(AuthoringSession& session) {
  if (!session.isOpen()) return;
  const Result<std::string> saved = session.trace().save(name_);
  message_ = saved ? "saved " + terminalSafe(*saved) +
                         ", drawn as a model of the spot (Ctrl+S saves the project with it)"
                   : saved.why();
  savedOk_ = saved.ok();
}

void TracePanel::draw(AuthoringSession& session, ImVec2 pos, ImVec2 size) {
  ImGui::SetNextWindowPos(pos, ImGuiCond_Always);
  ImGui::SetNextWindowSize(size, ImGuiCond_Always);
  ImGui::Begin("Trace", nullptr,
               ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoCollapse);
  if (!session.isOpen()) {
    ImGui::End();
    return;
  }
  if (shownOpen_ != session.openCount()) {
    shownOpen_ = session.openCount();
    message_.clear();
  }
  TraceEditor& trace = session.trace();
  bool mode = trace.mode();
  if (ImGui::Checkbox("Trace mode [T]", &mode)) toggleTraceMode(session);
  const Result<Mat3> R = trace.viewR_VW();
  if (!R) {
    ImGui::PushStyleColor(ImGuiCol_Text, kWarn);
    ImGui::TextWrapped("%s", R.why().c_str());
    ImGui::PopStyleColor();
  } else {
    const EulerZXY e = toEuler(*R);
    const ViewRegistration* reg = trace.registration();
    const char* source = trace.typedOrientation()                 ? "the typed orientation"
                         : session.calibration().calibratedR_VW() ? "the calibrated sensor"
                                                                  : "the manual head";
    ImGui::Text("at %s: azimuth %.2f, pitch %.2f, roll %.2f deg",
                reg && reg->ok ? "the traced edges" : source, e.azimuthDeg, e.pitchDeg, e.rollDeg);
    if (reg && reg->ok) {
      ImGui::TextWrapped(
          "registered to %d segments snapped before: %.2f deg from %s (rms %.3f deg)", reg->circles,
          reg->correctionDeg, source, reg->rmsDeg);
    } else if (reg) {
      ImGui::TextDisabled("%s", reg->why.c_str());
    }
  }
  // A typed orientation: for a frame with no sensor, or before calibrating.
  bool typed = trace.typedOrientation().has_value();
  if (ImGui::Checkbox("typed orientation", &typed)) {
    EulerZXY start;
    if (R) start = toEuler(*R);  // from where the view is now
    session.messages().check(trace.setTypedOrientation(typed ? std::optional(start) : std::nullopt),
                             "typed orientation");
  }
  if (const std::optional<EulerZXY> t = trace.typedOrientation()) {
    double angles[3] = {t->rollDeg, t->pitchDeg, t->azimuthDeg};
    ImGui::SetNextItemWidth(240);
    if (ImGui::InputScalarN("roll pitch azimuth (deg)", ImGuiDataType_Double, angles, 3, nullptr,
                            nullptr, "%.2f"))
      session.messages().check(trace.setTypedOrientation(EulerZXY{angles[0], angles[1], angles[2]}),
                               "typed orientation");
  }
  ImGui::TextWrapped(
      "Click along a building edge; Enter or a double click ends the polyline, Backspace "
      "deletes its last vertex. Drag a vertex to move it; Delete removes the selected one. "
      "Each segment snaps to the image edge under it (green), or says why not (red).");

  double newDistance = trace.newDistanceM();
  ImGui::SetNextItemWidth(120);
  if (ImGui::InputDouble("new polylines at (m)", &newDistance, 10.0, 100.0, "%.1f"))
    session.messages().check(trace.setNewDistanceM(newDistance), "distance");
  GreatCircleFitOptions snap = trace.fitOptions();
  ImGui::SetNextItemWidth(120);
  if (ImGui::InputDouble("snap search (+- px)", &snap.searchPx, 1.0, 5.0, "%.1f"))
    session.messages().check(trace.setFitOptions(snap), "snap");
  ImGui::Separator();

  const TraceState& state = trace.state();
  ImGui::Text("%zu polylines, %zu segments, %zu snapped", state.polylines.size(),
              trace.segmentCount(), trace.fittedCount());
  ImGui::BeginChild("trace-list", ImVec2(0, -ImGui::GetFrameHeightWithSpacing() * 6.0f), false);
  std::optional<int> remove;
  for (size_t p = 0; p < state.polylines.size(); ++p) {
    const TracePolyline& line = state.polylines[p];
    const int pi = static_cast<int>(p);
    ImGui::PushID(pi);
    ImGui::Text("%zu: %zu vertices%s", p + 1, line.verticesW.size(),
                state.open == pi ? " (tracing)" : "");
    ImGui::SameLine();
    // Where the edge lies: at a distance, on the ground below the eye, on a facade.
    int surface = static_cast<int>(line.surface);
    ImGui::SetNextItemWidth(95);
    if (ImGui::Combo("##surface", &surface, "at\0ground, eye\0facade at\0"))
      session.messages().check(trace.setSurface(pi, static_cast<TraceSurface>(surface)), "surface");
    ImGui::SameLine();
    double distance = line.distanceM;
    ImGui::SetNextItemWidth(100);
    if (ImGui::InputDouble(
            line.surface == TraceSurface::kGround ? "m above##distance" : "m##distance", &distance,
            line.surface == TraceSurface::kGround ? 0.1 : 10.0,
            line.surface == TraceSurface::kGround ? 1.0 : 100.0, "%.1f"))
      session.messages().check(trace.setDistanceM(pi, distance), "distance");
    ImGui::SameLine();
    if (ImGui::SmallButton("delete")) remove = pi;
    for (size_t i = 0; i + 1 < line.verticesW.size(); ++i) {
      const GreatCircleFit fit = trace.fitOf(pi, static_cast<int>(i));
      if (fit.ok)
        ImGui::TextColored(kGood, "   segment %zu: snapped, %d/%d edge points, rms %.2f px", i + 1,
                           fit.inliers, fit.tried, fit.rmsPx);
      else {
        ImGui::PushStyleColor(ImGuiCol_Text, kWarn);
        ImGui::TextWrapped("   segment %zu: not snapped: %s", i + 1, fit.why.c_str());
        ImGui::PopStyleColor();
      }
    }
    ImGui::PopID();
  }
  ImGui::EndChild();
  if (remove) session.messages().check(trace.deletePolyline(*remove), "delete");

  const std::optional<TraceVertex> selected = trace.selected();
  ImGui::BeginDisabled(!selected);
  if (ImGui::Button("Delete vertex [Del]") && selected)
    session.messages().check(trace.deleteVertex(*selected), "delete vertex");
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(state.open < 0);
  if (ImGui::Button("End polyline [Enter]")) session.messages().check(trace.endPolyline(), "end");
  ImGui::EndDisabled();
  ImGui::SameLine();
  if (ImGui::Button("Clear")) session.messages().check(trace.clear(), "clear");

  ImGui::SetNextItemWidth(150);
  ImGui::InputText("name", name_, sizeof name_);
  ImGui::SameLine();
  if (ImGui::Button("Save model [W]")) save(session);
  ImGui::SameLine();
  if (ImGui::Button("Load")) {
    const Result<size_t> loaded = trace.load(name_);
    message_ = loaded ? "loaded " + std::to_string(*loaded) + " polylines of " + name_ +
                            ".gltf into the trace"
                      : loaded.why();
    savedOk_ = loaded.ok();
  }
  if (const Result<std::string> path = trace.modelPath(name_))
    ImGui::TextDisabled("%s", terminalSafe(*path).c_str());
  if (!message_.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, savedOk_ ? kGood : kWarn);
    ImGui::TextWrapped("%s", message_.c_str());
    ImGui::PopStyleColor();
  }
  ImGui::End();
}

}  // namespace vantage::ui
