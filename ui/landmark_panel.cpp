#include <cmath>
#include <cstdio>

#include "core/util/message_text.h"
#include "ui/actions.h"
#include "ui/panels.h"

namespace vantage::ui {

namespace {

const ImVec4 kWarn(1.0f, 0.6f, 0.2f, 1.0f);

}  // namespace

void LandmarkPanel::drawCoverage(const AuthoringSession& session) {
  constexpr int kSectors = 24;
  const std::vector<CoverageSector> sectors = session.landmarks().coverage(kSectors);
  const auto [centreDeg, halfDeg] = session.landmarks().viewAzimuthSpanDeg();
  int covered = 0;
  for (const CoverageSector& s : sectors) covered += s.landmarks > 0;
  ImGui::Text("Coverage: %d of %d sectors of %d deg", covered, kSectors, 360 / kSectors);
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  const float w = ImGui::GetContentRegionAvail().x, h = 18.0f;
  const float cell = w / kSectors;
  // Azimuth grows to the left (counter-clockwise seen from above): draw +180 at the left
  // so that the strip reads like the view, turning right goes right.
  auto xOf = [&](double azDeg) { return p0.x + static_cast<float>((180.0 - azDeg) / 360.0) * w; };
  for (int i = 0; i < kSectors; ++i) {
    const CoverageSector& s = sectors[static_cast<size_t>(i)];
    const float x1 = xOf(s.fromDeg), x0 = xOf(s.toDeg);
    const ImU32 c = s.landmarks == 0   ? IM_COL32(70, 40, 40, 255)
                    : s.landmarks == 1 ? IM_COL32(60, 140, 60, 255)
                                       : IM_COL32(80, 200, 80, 255);
    dl->AddRectFilled(ImVec2(x0 + 1, p0.y), ImVec2(x1 - 1, p0.y + h), c);
    if (s.landmarks > 0) {
      char n[16];
      std::snprintf(n, sizeof n, "%d", s.landmarks);
      dl->AddText(ImVec2(x0 + cell * 0.5f - 3, p0.y + 2), IM_COL32(255, 255, 255, 255), n);
    }
  }
  // The current view's span, wrapped around the strip's ends.
  for (double shift : {-360.0, 0.0, 360.0}) {
    const double a = centreDeg + shift;
    const float xa = xOf(a + halfDeg), xb = xOf(a - halfDeg);
    if (xb < p0.x || xa > p0.x + w) continue;
    dl->AddRect(ImVec2(std::max(xa, p0.x), p0.y - 2), ImVec2(std::min(xb, p0.x + w), p0.y + h + 2),
                IM_COL32(255, 230, 0, 255), 0.0f, 0, 2.0f);
  }
  ImGui::Dummy(ImVec2(w, h + 4));
  ImGui::TextDisabled("azimuth +180 ... -180 deg; yellow: the current view");
  // Where to turn next: the middle of the widest sector without a landmark.
  if (const std::optional<CoverageGap> gap = widestCoverageGap(sectors, centreDeg)) {
    ImGui::PushStyleColor(ImGuiCol_Text, kWarn);
    ImGui::TextWrapped(
        "%.0f deg without a landmark (azimuth %.0f to %.0f): turn %s %.0f deg to "
        "face it",
        gap->widthDeg, gap->fromDeg, gap->toDeg, gap->turnLeftDeg >= 0 ? "left" : "right",
        std::abs(gap->turnLeftDeg));
    ImGui::PopStyleColor();
  }
}

void LandmarkPanel::draw(AuthoringSession& session, ViewState& view, ThumbnailSource* thumbnails,
                         ImVec2 pos, ImVec2 size) {
  ImGui::SetNextWindowPos(pos, ImGuiCond_Always);
  ImGui::SetNextWindowSize(size, ImGuiCond_Always);
  ImGui::Begin("Landmarks", nullptr,
               ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoCollapse);
  if (!session.isOpen()) {
    ImGui::End();
    return;
  }
  LandmarkEditor& editor = session.landmarks();
  bool mode = editor.mode();
  if (ImGui::Checkbox("Landmarks mode [A]", &mode)) toggleLandmarksMode(session);
  ImGui::SameLine();
  if (ImGui::Button(view.showVerification ? "Hide verification [V]" : "Verify [V]"))
    toggleVerification(session, view);
  if (session.calibration().stage() == WorkflowStage::kAligning)
    ImGui::TextColored(kWarn, "Calibrate first (Space): captures need the calibrated pose.");
  else if (mode)
    ImGui::TextWrapped("Click a textured point; arrows nudge the selected one (Shift: 0.1 px).");

  drawCoverage(session);

  // Suggestions of the automatic selector.
  ImGui::SetNextItemWidth(80);
  ImGui::InputInt("##count", &suggestCount_);
  suggestCount_ = std::clamp(suggestCount_, 1, 30);
  ImGui::SameLine();
  if (ImGui::Button("Suggest on this frame")) {
    const Result<int> n = editor.suggest(suggestCount_);
    message_ = n ? "" : n.why();
  }
  if (!editor.suggestions().empty()) {
    ImGui::SameLine();
    if (ImGui::Button("Accept all")) editor.acceptAllSuggestions();  // one undo step
    ImGui::SameLine();
    if (ImGui::Button("Reject all")) editor.clearSuggestions();
    for (size_t i = 0; i < editor.suggestions().size(); ++i) {
      const LandmarkCandidate& c = editor.suggestions()[i];
      ImGui::PushID(static_cast<int>(i) + 100000);
      ImGui::Text("S%zu  px %.0f,%.0f  az %.1f  uniq %.2f", i + 1, c.pixel.x(), c.pixel.y(),
                  directionAzimuthDeg(c.landmark.directionC0), c.landmark.quality.uniqueness);
      ImGui::SameLine();
      if (ImGui::SmallButton("accept")) {
        editor.acceptSuggestion(i);
        ImGui::PopID();
        break;
      }
      ImGui::SameLine();
      if (ImGui::SmallButton("reject")) {
        editor.rejectSuggestion(i);
        ImGui::PopID();
        break;
      }
      ImGui::PopID();
    }
  }
  if (!message_.empty()) ImGui::TextColored(kWarn, "%s", message_.c_str());
  ImGui::Separator();

  const std::vector<Landmark>& landmarks = session.site().landmarks;
  ImGui::Text("%zu landmarks", landmarks.size());
  ImGui::BeginChild("landmark-list", ImVec2(0, 0), false);
  std::optional<int> remove;
  for (const Landmark& lm : landmarks) {
    ImGui::PushID(lm.id);
    const bool selected = editor.selected() == lm.id;
    const ImVec2 rowStart = ImGui::GetCursorScreenPos();
    ImTextureID tex = thumbnails ? thumbnails->thumbnail(lm.id, lm.tmpl) : nullptr;
    constexpr float kThumb = 44.0f;
    if (tex)
      ImGui::Image(tex, ImVec2(kThumb, kThumb));
    else
      ImGui::Dummy(ImVec2(kThumb, kThumb));
    ImGui::SameLine();
    ImGui::BeginGroup();
    // The label is file text: escaped, and its ImGui id is the landmark's ("##" in a label
    // would otherwise change it).
    const std::string shown =
        (lm.label.empty() ? std::string("(no label)") : terminalSafe(lm.label)) + "###landmark" +
        std::to_string(lm.id);
    if (ImGui::Selectable(shown.c_str(), selected, 0, ImVec2(120, 0))) editor.select(lm.id);
    ImGui::SameLine();
    ImGui::TextDisabled("#%d az %.1f el %.1f", lm.id, directionAzimuthDeg(lm.directionC0),
                        directionElevationDeg(lm.directionC0));
    ImGui::Text("texture %.0f  uniqueness %.2f, re-acquisition %.2f", lm.quality.texture,
                lm.quality.uniqueness, lm.quality.reacquisitionUniqueness);
    if (lm.quality.weakTexture || lm.quality.weakUniqueness) {
      ImGui::SameLine();
      ImGui::TextColored(kWarn, "%s%s", lm.quality.weakTexture ? "weak texture " : "",
                         lm.quality.weakUniqueness ? "weak uniqueness" : "");
    }
    bool enabled = lm.enabled;
    if (ImGui::Checkbox("on", &enabled)) editor.setEnabled(lm.id, enabled);
    ImGui::SameLine();
    if (ImGui::SmallButton("recapture")) {
      const Status recaptured = editor.recapture(lm.id);
      if (!recaptured) message_ = "recapture: " + recaptured.why();
    }
    ImGui::SameLine();
    if (ImGui::SmallButton("delete")) remove = lm.id;
    ImGui::EndGroup();
    if (selected) {
      if (labelFor_ != lm.id) {
        std::snprintf(label_, sizeof label_, "%s", lm.label.c_str());
        labelFor_ = lm.id;
      }
      ImGui::SetNextItemWidth(200);
      if (ImGui::InputText("label", label_, sizeof label_, ImGuiInputTextFlags_EnterReturnsTrue))
        editor.rename(lm.id, label_);
      ImGui::GetWindowDrawList()->AddRect(
          ImVec2(rowStart.x - 2, rowStart.y - 2),
          ImVec2(rowStart.x + ImGui::GetContentRegionAvail().x, ImGui::GetCursorScreenPos().y),
          IM_COL32(255, 230, 0, 200));
    }
    ImGui::Separator();
    ImGui::PopID();
  }
  if (remove) editor.remove(*remove);
  ImGui::EndChild();
  ImGui::End();
}

}  // namespace vantage::ui
