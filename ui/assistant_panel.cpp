#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "ui/panels.h"

namespace vantage::ui {

namespace {

const ImVec4 kWarn(1.0f, 0.75f, 0.3f, 1.0f);
const ImVec4 kBad(1.0f, 0.4f, 0.4f, 1.0f);

void wrappedColoured(const ImVec4& colour, const std::string& text) {
  ImGui::PushStyleColor(ImGuiCol_Text, colour);
  ImGui::TextWrapped("%s", text.c_str());
  ImGui::PopStyleColor();
}

}  // namespace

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
      "Click a wireframe vertex, then where it is in the image; several per view. "
      "Shift+click: a landmark (same point id over several views).");
  AssistantObservations& assistant = session.assistant();
  // What a fit needs, before Fit is pressed.
  const AssistantReadiness ready = assistant.readiness();
  ImGui::TextWrapped("%d/%d observations in %d views; pitch spread %.1f deg, roll %.1f deg",
                     ready.observations, ready.needed, ready.views, ready.pitchSpreadDeg,
                     ready.rollSpreadDeg);
  if (!ready.advice.empty()) wrappedColoured(kWarn, ready.advice);
  ImGui::Text("landmark point %d", assistant.landmarkPointId());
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
  const std::optional<CalibrationFit>& fit = assistant.lastFit();
  if (fit) {
    if (!fit->ok) {
      wrappedColoured(kBad, fit->why);
    } else {
      ImGui::TextWrapped(
          "residual %.2f px / %.3f deg -> %.2f px / %.3f deg (max %.2f px), "
          "%d rejected",
          fit->rmsBeforePx, fit->rmsBeforeDeg, fit->rmsAfterPx, fit->rmsAfterDeg, fit->maxAfterPx,
          fit->outliers);
      ImGui::Text("theta_SV %.3f +- %.3f deg   theta_TW %.3f", fit->calibration.thetaSVDeg,
                  fit->thetaSVStdDeg, fit->calibration.thetaTWDeg);
      if (ImGui::Button("Apply fit")) assistant.applyFit();
    }
  }
  // The observations, with the last fit's residual of each: sort by it, remove the bad.
  const std::vector<CalibrationObservation>& obs = assistant.observations();
  const bool haveResiduals = fit && fit->residualsPx.size() == obs.size();
  std::vector<size_t> order(obs.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::optional<size_t> removeIndex;
  const ImGuiTableFlags flags = ImGuiTableFlags_Sortable | ImGuiTableFlags_RowBg |
                                ImGuiTableFlags_BordersInnerV | ImGuiTableFlags_ScrollY;
  if (!obs.empty() && ImGui::BeginTable("observations", 4, flags, ImVec2(0, 0))) {
    ImGui::TableSetupScrollFreeze(0, 1);
    ImGui::TableSetupColumn("#", ImGuiTableColumnFlags_DefaultSort, 0, 0);
    ImGui::TableSetupColumn("point", 0, 0, 1);
    ImGui::TableSetupColumn("resid px", ImGuiTableColumnFlags_PreferSortDescending, 0, 2);
    ImGui::TableSetupColumn("", ImGuiTableColumnFlags_NoSort, 0, 3);
    ImGui::TableHeadersRow();
    auto residual = [&](size_t i) {
      const double r = haveResiduals ? fit->residualsPx[i] : 0.0;
      return std::isnan(r) ? -1.0 : r;
    };
    if (ImGuiTableSortSpecs* specs = ImGui::TableGetSortSpecs(); specs && specs->SpecsCount > 0) {
      const ImGuiTableColumnSortSpecs& s = specs->Specs[0];
      const bool ascending = s.SortDirection == ImGuiSortDirection_Ascending;
      auto key = [&](size_t i) {
        return s.ColumnUserID == 1   ? static_cast<double>(obs[i].pointId)
               : s.ColumnUserID == 2 ? residual(i)
                                     : static_cast<double>(i);
      };
      std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
        return ascending ? key(a) < key(b) : key(a) > key(b);
      });
    }
    for (size_t i : order) {
      ImGui::PushID(static_cast<int>(i));
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::Text("%zu", i + 1);
      ImGui::TableNextColumn();
      ImGui::Text(obs[i].directionW ? "vertex %d" : "landmark %d", obs[i].pointId);
      ImGui::TableNextColumn();
      if (haveResiduals) {
        const double r = fit->residualsPx[i];
        if (std::isnan(r))
          ImGui::TextDisabled("unused");
        else if (fit->rejected[i])
          ImGui::TextColored(kBad, "%.2f rejected", r);
        else
          ImGui::Text("%.2f", r);
      }
      ImGui::TableNextColumn();
      if (ImGui::SmallButton("remove")) removeIndex = i;
      ImGui::PopID();
    }
    ImGui::EndTable();
  }
  if (removeIndex) assistant.removeObservation(*removeIndex);
  ImGui::End();
}

}  // namespace vantage::ui
